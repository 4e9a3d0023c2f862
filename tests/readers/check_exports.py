"""Independent readers as oracles for heft's exports.

Runs the heft binary on a few designs, then reads every file it wrote with
software heft does not share code with: ezdxf (DXF, with its audit), trimesh
(STL watertightness, volume and mass properties), lib3mf (3MF objects and
units), pdftotext/pdfinfo from poppler (the assembly sheet's text and page
size), and Python's XML parser (SVG). Prints one line per check and closes
with "N passed, N failed"; exits 1 on any failure.

Usage: python check_exports.py HEFT_BINARY WORK_DIR
"""

import json
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import lib3mf
import numpy as np
import trimesh

RESULTS = []


def check(name, ok, detail=""):
    RESULTS.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))


def heft(binary, *args):
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
    return r


def net_area(d):
    pts = d["controller"]["outline"]
    a = 0.0
    for i in range(len(pts)):
        x0, y0 = pts[i]
        x1, y1 = pts[(i + 1) % len(pts)]
        a += x0 * y1 - x1 * y0
    a = abs(a) / 2
    a -= sum(h["side_mm"] ** 2 for h in d["cut"]["holes"])
    a -= sum(math.pi * s["diameter_mm"] ** 2 / 4 for s in d["cut"]["sockets"])
    return a


def check_dxf(path, d, version="AC1015", kerf=0.0):
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    check(f"{path.name}: ezdxf audit clean", not auditor.has_errors and not auditor.has_fixes,
          f"{len(auditor.errors)} errors, {len(auditor.fixes)} fixes")
    check(f"{path.name}: version {version}", doc.dxfversion == version, doc.dxfversion)
    if version != "AC1009":  # R12 has no $INSUNITS; its numbers are mm all the same
        check(f"{path.name}: $INSUNITS = mm", doc.header.get("$INSUNITS") == 4, str(doc.header.get("$INSUNITS")))
    names = {l.dxf.name: l.dxf.color for l in doc.layers}
    want = ["CUT_INNER", "CUT_OUTER", "MARK"]
    check(f"{path.name}: layers {want}", all(n in names for n in want), str(sorted(names)))
    check(f"{path.name}: layer colours distinct", len({names.get(n) for n in want}) == 3, str(names))
    msp = doc.modelspace()
    poly = "LWPOLYLINE" if version != "AC1009" else "POLYLINE"
    squares = msp.query(f'{poly}[layer=="CUT_INNER"]')
    circles = msp.query('CIRCLE[layer=="CUT_INNER"]')
    outer = msp.query(f'{poly}[layer=="CUT_OUTER"]')
    check(f"{path.name}: {len(d['cut']['holes'])} squares on CUT_INNER", len(squares) == len(d["cut"]["holes"]), str(len(squares)))
    check(f"{path.name}: {len(d['cut']['sockets'])} circles on CUT_INNER", len(circles) == len(d["cut"]["sockets"]), str(len(circles)))
    check(f"{path.name}: one closed outline on CUT_OUTER", len(outer) == 1 and outer[0].is_closed, str(len(outer)))
    texts = msp.query('TEXT[layer=="MARK"]')
    check(f"{path.name}: ball numbers and scale label on MARK", len(texts) == len(d["cut"]["balls"]) + 1, str(len(texts)))
    if version != "AC1009":
        xs = [p[0] for p in outer[0].get_points("xy")]
        want_x = max(p[0] for p in d["controller"]["outline"]) + kerf / 2
        check(f"{path.name}: outline x_max {want_x:.3f} (kerf {kerf})", abs(max(xs) - want_x) < 1e-3, f"{max(xs):.4f}")
        if circles:
            r = circles[0].dxf.radius
            want_r = d["cut"]["sockets"][0]["diameter_mm"] / 2 - kerf / 2
            check(f"{path.name}: socket radius {want_r:.3f}", abs(r - want_r) < 1e-9, f"{r}")


def about_origin(mesh):
    """Inertia tensor about the origin from trimesh's tensor about the centre of mass."""
    c = mesh.center_mass
    return mesh.moment_inertia + mesh.mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))


def check_stl(path, d):
    mesh = trimesh.load(path)
    check(f"{path.name}: watertight", mesh.is_watertight)
    check(f"{path.name}: winding consistent", mesh.is_winding_consistent)
    t = d["controller"]["material"]["thickness_mm"]
    exact = net_area(d) * t
    check(f"{path.name}: volume = area x thickness within 0.1 %", abs(mesh.volume / exact - 1) < 1e-3, f"{mesh.volume:.1f} vs {exact:.1f} mm3")
    mesh.density = d["controller"]["material"]["density_g_per_cm3"] * 1e-3
    I = about_origin(mesh)
    rho_b = d["controller"]["weight"]["density_g_per_cm3"] * 1e-3
    mass, ix, iy, my = mesh.mass, I[0, 0], I[1, 1], mesh.mass * mesh.center_mass[1]
    for b in d["cut"]["balls"]:
        r = b["diameter_mm"] / 2
        m = rho_b * 4 / 3 * math.pi * r ** 3
        x, y = b["center_mm"]
        mass += m
        ix += m * (y * y + 0.4 * r * r)
        iy += m * (x * x + 0.4 * r * r)
        my += m * y
    mp = d["mass_properties"]
    for name, got, want in [("mass_g", mass, mp["mass_g"]), ("ix_g_mm2", ix, mp["ix_g_mm2"]),
                            ("iy_g_mm2", iy, mp["iy_g_mm2"]), ("my_g_mm", my, mp["my_g_mm"])]:
        check(f"{path.name}: {name} with balls within 0.5 % of design.json", abs(got / want - 1) < 5e-3, f"{got:.6g} vs {want:.6g}")


def check_3mf(path, d):
    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    model.QueryReader("3mf").ReadFromFile(str(path))
    check(f"{path.name}: lib3mf reads it, unit millimetre", model.GetUnit() == lib3mf.ModelUnit.MilliMeter, str(model.GetUnit()))
    it = model.GetMeshObjects()
    names = []
    while it.MoveNext():
        names.append(it.GetCurrentMeshObject().GetName())
    check(f"{path.name}: plate + {len(d['cut']['balls'])} ball objects", len(names) == 1 + len(d["cut"]["balls"]) and names[0] == "plate", f"{len(names)} objects")
    items = model.GetBuildItems()
    n = 0
    while items.MoveNext():
        n += 1
    check(f"{path.name}: a build item per object", n == len(names), str(n))
    scene = trimesh.load(path)
    plate = [g for k, g in scene.geometry.items() if "plate" in k]
    check(f"{path.name}: trimesh sees a watertight plate", len(plate) == 1 and plate[0].is_watertight)


def check_pdf(path, d, paper="A4"):
    info = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True).stdout
    size = re.search(r"Page size:\s+([\d.]+) x ([\d.]+) pts", info)
    want = {"A4": (595.276, 841.89), "Letter": (612.0, 792.0)}[paper]
    ok = size and abs(float(size.group(1)) - want[0]) < 0.5 and abs(float(size.group(2)) - want[1]) < 0.5
    check(f"{path.name}: page size {paper}", ok, size.group(0) if size else info)
    text = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True).stdout
    check(f"{path.name}: text is extractable", "heft assembly sheet" in text and "PRIOR" in text)
    x0 = min(p[0] for p in d["controller"]["outline"])
    y0 = min(p[1] for p in d["controller"]["outline"])
    rows = {}
    for m in re.finditer(r"ball\s+(\d+)\s+x\s+(-?[\d.]+)\s+y\s+(-?[\d.]+)\s+\|\s+x\s+(-?[\d.]+)\s+y\s+(-?[\d.]+)", text):
        rows[int(m.group(1))] = [float(v) for v in m.groups()[1:]]
    bad = []
    for b in d["cut"]["balls"]:
        x, y = b["center_mm"]
        got = rows.get(b["number"])
        if got is None or max(abs(g - w) for g, w in zip(got, [x, y, x - x0, y - y0])) > 0.051:
            bad.append(b["number"])
    check(f"{path.name}: lists all {len(d['cut']['balls'])} balls with coordinates", not bad and len(rows) == len(d["cut"]["balls"]), f"missing or wrong: {bad}")
    pages = int(re.search(r"Pages:\s+(\d+)", info).group(1))
    missing = [k for k in range(1, pages + 1)
               if "it must measure 50 mm" not in subprocess.run(["pdftotext", "-f", str(k), "-l", str(k), str(path), "-"],
                                                                capture_output=True, text=True).stdout]
    check(f"{path.name}: a 50 mm scale bar on every page", pages >= 2 and not missing, f"{pages} pages, missing on {missing}")


def check_svg(path, d):
    root = ET.parse(path).getroot()
    ns = {"s": "http://www.w3.org/2000/svg"}
    w, h = root.get("width"), root.get("height")
    check(f"{path.name}: width/height in mm", w.endswith("mm") and h.endswith("mm"), f"{w} {h}")
    vb = [float(v) for v in root.get("viewBox").split()]
    check(f"{path.name}: viewBox in mm (matches width)", abs(vb[2] - float(w[:-2])) < 1e-3 and abs(vb[3] - float(h[:-2])) < 1e-3)
    groups = {g.get("id"): g for g in root.findall("s:g", ns)}
    check(f"{path.name}: layer groups", set(groups) >= {"CUT_INNER", "CUT_OUTER", "MARK"}, str(sorted(groups)))
    inner = groups["CUT_INNER"]
    check(f"{path.name}: {len(d['cut']['holes'])} squares, {len(d['cut']['sockets'])} circles",
          len(inner.findall("s:rect", ns)) == len(d["cut"]["holes"]) and len(inner.findall("s:circle", ns)) == len(d["cut"]["sockets"]))
    check(f"{path.name}: red cuts, blue marks, no fills",
          inner.get("stroke") == "#ff0000" and groups["CUT_OUTER"].get("stroke") == "#ff0000" and groups["MARK"].get("stroke") == "#0000ff"
          and all(g.get("fill") == "none" for g in groups.values()))


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    out = work / "paper-frame"
    r = heft(binary, "design", "--target-size", "300x160", "--outline", "paper-frame", "--out", str(out), "--formats", "dxf,svg,stl,3mf,pdf")
    check("heft design --formats all writes five files", r.returncode == 0 and all((out / f).exists() for f in
          ["controller.dxf", "controller.svg", "controller.stl", "controller.3mf", "assembly.pdf", "design.json"]))
    d = json.loads((out / "design.json").read_text())
    check_dxf(out / "controller.dxf", d)
    check_svg(out / "controller.svg", d)
    check_stl(out / "controller.stl", d)
    check_3mf(out / "controller.3mf", d)
    check_pdf(out / "assembly.pdf", d)

    cut = work / "kerf"
    r = heft(binary, "export", str(out / "design.json"), "--formats", "dxf", "--kerf", "0.15", "--out", str(cut))
    check("heft export --kerf 0.15", r.returncode == 0)
    check_dxf(cut / "controller.dxf", d, kerf=0.15)

    old = work / "r12"
    r = heft(binary, "export", str(out / "design.json"), "--formats", "dxf,pdf", "--dxf-version", "r12", "--paper", "letter", "--out", str(old))
    check("heft export --dxf-version r12 --paper letter", r.returncode == 0)
    check_dxf(old / "controller.dxf", d, version="AC1009")
    check_pdf(old / "assembly.pdf", d, paper="Letter")

    wide = work / "paper-sample"
    r = heft(binary, "design", "--target-size", "330x230", "--outline", "paper-sample", "--out", str(wide), "--formats", "stl,3mf,pdf")
    d2 = json.loads((wide / "design.json").read_text())
    check_stl(wide / "controller.stl", d2)
    check_3mf(wide / "controller.3mf", d2)
    check_pdf(wide / "assembly.pdf", d2)

    passed = sum(RESULTS)
    failed = len(RESULTS) - passed
    print(f"readers: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
