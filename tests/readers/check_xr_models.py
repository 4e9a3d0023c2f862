"""Every controller model of the WebXR input profiles (the 82 GLBs of
`@webxr-input-profiles/assets` 1.0.20, fetched once with npm into
target/xr-profiles) through `heft serve` as a user drops it on the page:
the handle heft guesses, the target it projects, and the design.

Two checks per model:
- the target against the golden table `fixtures/golden/xr-targets.json`
  within 0.05 mm (the targets heft gave when the table was written;
  `UPDATE_GOLDEN=1` writes it again), and the same guess and outcome;
- the target against an independent road: trimesh reads the GLB's scene
  (its node transforms applied), the vertices are taken to the handle frame
  the server answers with and projected on its plate; the target is the
  extent of that projection mirrored about the handle axis (length: the
  farthest point along +y from the handle centre; width: twice the farthest
  from the axis). heft keeps the piece of the projection with the handle and
  simplifies its outline by 0.05 mm (closing 0.01 mm), so the two agree
  within 0.1 mm; where heft says it dropped pieces, the oracle keeps the
  same piece (shapely's union of the projected triangles, the piece holding
  the handle centre).

Usage: check_xr_models.py HEFT_BINARY OUT_DIR
"""

import json
import os
import pathlib
import re
import subprocess
import sys
import tarfile
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import shapely
import trimesh

from readers_common import check, finish

XR_ASSETS = "@webxr-input-profiles/assets@1.0.20"
# The targets' agreement with the golden table and with the oracle, mm.
GOLDEN_MM = 0.05
ORACLE_MM = 0.1
ROOT = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "fixtures" / "golden" / "xr-targets.json"


def xr_package(cache):
    """The npm package's tarball, packed once into `cache` (94 MB)."""
    cache.mkdir(parents=True, exist_ok=True)
    tgz = cache / "webxr-input-profiles-assets-1.0.20.tgz"
    if not tgz.exists():
        subprocess.run(["npm", "pack", XR_ASSETS, "--silent"], cwd=cache, check=True,
                       stdout=subprocess.DEVNULL, timeout=600)
    return tgz


def all_models(cache):
    """Every profile's GLB, `(name, bytes)`, in the tarball's order."""
    out = []
    with tarfile.open(xr_package(cache)) as t:
        for m in t.getmembers():
            p = re.fullmatch(r"package/dist/profiles/([^/]+)/([^/]+)\.glb", m.name)
            if p:
                out.append((f"{p.group(1)}/{p.group(2)}", t.extractfile(m).read()))
    return sorted(out)


def call(url, method="GET", body=None, content_type="application/json"):
    """A request to the server: (status, JSON answer)."""
    data = body if isinstance(body, (bytes, type(None))) else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method,
                                 headers={"Content-Type": content_type})
    try:
        with urllib.request.urlopen(req, timeout=300) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


def guess_kind(guess):
    """How the handle was guessed: the part's name, the grip convention, or none."""
    if guess is None:
        return "none"
    return f"part {guess['part']}" if "part" in guess else "grip convention"


def design(api, session, name, data, out):
    """Uploads one model and designs it with the guessed handle (its
    design.json written under `out`, for the schema check): the record the
    table holds and the server's frame (or None)."""
    status, up = call(f"{api}/sessions/{session}/uploads?name={name.replace('/', '-')}.glb",
                      "POST", data, "model/gltf-binary")
    if status != 200:
        return {"upload_error": up.get("error", str(status))}, None, []
    guess = up.get("handle_guess")
    target = {"id": up["id"]}
    if guess and "part" in guess:
        target["handle_node"] = guess["part"]
    elif guess:
        target["handle"] = {"point": guess["point_mm"], "axis": guess["axis"],
                            "normal": guess["normal"]}
    record = {"guess": guess_kind(guess)}
    if guess is None:
        return record, None, []
    status, d = call(f"{api}/sessions/{session}/design", "POST", {"target": {"upload": target}})
    if status != 200:
        record["error"] = d.get("error", str(status))
        return record, None, []
    folder = out / name.replace("/", "-")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "design.json").write_text(json.dumps(d["design"], indent=1))
    t = d["summary"]["target_mm"]
    record["target_mm"] = [round(t["length_mm"], 3), round(t["width_mm"], 3)]
    record["reachable"] = d["summary"]["reachable"]
    return record, d.get("frame"), d.get("warnings", [])


def oracle_target(data, frame, dropped):
    """The target of the model's projection in `frame`, mirrored: (length, width), mm."""
    scene = trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb", force="scene")
    mesh = scene.to_geometry()
    # glTF is in metres; the frame is in the model's millimetres.
    p = np.asarray(mesh.vertices, dtype=float) * 1000.0
    axes = np.asarray(frame["axes"], dtype=float)
    local = (p - np.asarray(frame["origin_mm"], dtype=float)) @ axes.T
    xy = local[:, :2]
    if dropped:
        tris = shapely.polygons(xy[np.asarray(mesh.faces)])
        tris = tris[shapely.area(tris) > 0]
        union = shapely.union_all(shapely.buffer(tris, 0.01, join_style="mitre"))
        pieces = getattr(union, "geoms", [union])
        keep = [g for g in pieces if g.covers(shapely.Point(0, 0))] or [
            min(pieces, key=lambda g: g.distance(shapely.Point(0, 0)))]
        xs, ys = (np.asarray(keep[0].exterior.coords)[:, k] for k in (0, 1))
        # The buffer's 0.01 mm back off.
        return float(ys.max()) - 0.01, 2.0 * (float(np.abs(xs).max()) - 0.01)
    return float(xy[:, 1].max()), 2.0 * float(np.abs(xy[:, 0]).max())


def one(api, session, name, data, out):
    """Designs one model and checks its target against the oracle's."""
    record, frame, warnings = design(api, session, name, data, out)
    if frame is not None:
        dropped = any("pieces apart" in w for w in warnings)
        want = oracle_target(data, frame, dropped)
        got = record["target_mm"]
        check(f"{name}: target {got[0]:.2f} x {got[1]:.2f} mm, the projection's "
              f"{want[0]:.2f} x {want[1]:.2f}" + (" (pieces dropped)" if dropped else ""),
              all(abs(a - b) <= ORACLE_MM for a, b in zip(got, want)))
    return name, record


def main():
    binary, out = sys.argv[1], pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    models = all_models(ROOT / "target" / "xr-profiles")
    check("the package holds the 82 controller models", len(models) == 82, f"{len(models)}")
    server = subprocess.Popen([binary, "serve", "--addr", "127.0.0.1:0"], stdout=subprocess.PIPE,
                              text=True)
    try:
        url = re.search(r"http://\S+", server.stdout.readline()).group(0).rstrip("/")
        api = f"{url}/api"
        # Two sessions side by side, one per core, as two users would.
        sessions = [call(f"{api}/sessions", "POST", {})[1]["session"] for _ in range(2)]
        with ThreadPoolExecutor(max_workers=2) as pool:
            table = dict(pool.map(lambda k: one(api, sessions[k % 2], *models[k], out),
                                  range(len(models))))
    finally:
        server.terminate()
        server.wait(timeout=30)
    (out / "xr-targets.json").write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
    designed = sum("target_mm" in r for r in table.values())
    print(f"{designed} of {len(table)} models designed; guesses: "
          + ", ".join(f"{k} {v}" for k, v in sorted(
              {g: sum(r.get('guess', '').startswith(g) for r in table.values())
               for g in ("part", "grip convention", "none")}.items())))
    if os.environ.get("UPDATE_GOLDEN"):
        GOLDEN.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
        print(f"wrote {GOLDEN}")
    golden = json.loads(GOLDEN.read_text())
    check("the same models as the golden table", sorted(golden) == sorted(table))
    for name in sorted(set(golden) & set(table)):
        g, t = golden[name], table[name]
        same = ({k: v for k, v in g.items() if k != "target_mm"}
                == {k: v for k, v in t.items() if k != "target_mm"})
        if "target_mm" in g and "target_mm" in t:
            same = same and all(abs(a - b) <= GOLDEN_MM for a, b in zip(g["target_mm"], t["target_mm"]))
        check(f"{name}: as in the golden table", same, f"{t} against {g}")
    finish("xr models")


if __name__ == "__main__":
    main()
