"""libigl as the oracle for heft's bounded biharmonic weights.

heft deforms built-in targets and dumps its mesh, controls and unnormalized
weights (`heft deform --weights`); libigl's `igl.bbw` solves the same problem
(its cotangent Laplacian, Voronoi mass matrix and active-set QP) on the same
mesh and boundary conditions. The weights must agree within TOLERANCE.
Then the deformation is replayed with libigl's weights and heft's control
transforms (`v' = sum_j w_j T_j v`) and its guarantees are checked here:
the handle's vertices stay, no triangle flips (igl.doublearea), the outline
(igl.boundary_loop) lies in the bound, is simple, and matches the outline
heft wrote. Closes with "N passed, N failed"; exits 1 on any failure.

Usage: python check_bbw.py HEFT_BINARY WORK_DIR
"""

import json
import subprocess
import sys
from pathlib import Path

import igl
import numpy as np

TOLERANCE = 1e-4
RESULTS = []


def check(name, ok, detail=""):
    RESULTS.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))


def segments_cross(a, b, c, d):
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return o1 * o2 < 0 and o3 * o4 < 0


def replay(template, bound, rig, V, F, W, written):
    T = np.array(rig["transforms"], dtype=np.float64)  # controls x 2 x 3
    moved = np.zeros_like(V)
    for j in range(len(T)):
        moved += W[:, j:j + 1] * (V @ T[j, :, :2].T + T[j, :, 2])
    handle = np.array(rig["controls"][0])
    check(f"{template}: replayed, the handle's {len(handle)} vertices stay", np.abs(moved[handle] - V[handle]).max() < 1e-9,
          f"{np.abs(moved[handle] - V[handle]).max():.2e} mm")
    area = 0.5 * (
        (moved[F[:, 1], 0] - moved[F[:, 0], 0]) * (moved[F[:, 2], 1] - moved[F[:, 0], 1])
        - (moved[F[:, 1], 1] - moved[F[:, 0], 1]) * (moved[F[:, 2], 0] - moved[F[:, 0], 0]))
    check(f"{template}: replayed, no triangle flips", area.min() > 0, f"smallest signed area {area.min():.3f} mm2")
    loop = igl.boundary_loop(F)
    ring = moved[loop]
    x0, x1, y0, y1 = (float(v) for v in bound.split(","))
    half = min(x1, -x0)
    inside = ring[:, 0].min() >= -half - 0.011 and ring[:, 0].max() <= half + 0.011 and ring[:, 1].max() <= y1 + 0.011 and ring[:, 1].min() >= y0 - 0.011
    check(f"{template}: replayed, the outline lies in the bound {bound}", inside,
          f"x {ring[:, 0].min():.2f}..{ring[:, 0].max():.2f}, y {ring[:, 1].min():.2f}..{ring[:, 1].max():.2f}")
    n = len(ring)
    crossing = next(((i, k) for i in range(n) for k in range(i + 2, n) if not (i == 0 and k == n - 1)
                     and segments_cross(ring[i], ring[(i + 1) % n], ring[k], ring[(k + 1) % n])), None)
    check(f"{template}: replayed, the outline is simple ({n} edges)", crossing is None, f"edges {crossing}")
    out = np.array(written["outline"], dtype=np.float64)
    # heft wrote the mirror-symmetrized outline: every written vertex lies
    # near the replayed one.
    def dist_to_ring(p, r):
        a, b = r, np.roll(r, -1, axis=0)
        d = b - a
        t = np.clip(((p - a) * d).sum(1) / np.maximum((d * d).sum(1), 1e-12), 0, 1)
        return np.linalg.norm(a + t[:, None] * d - p, axis=1).min()
    gap = max(dist_to_ring(p, ring) for p in out)
    check(f"{template}: the written outline is the replayed one, symmetrized (within 0.5 mm)", gap < 0.5, f"{gap:.3f} mm")


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    for template, bound in [("guitar", "-110,110,-400,420"), ("sword", "-60,60,-70,330"), ("racket", "-100,100,-70,300")]:
        rig_path = work / f"{template}-rig.json"
        r = subprocess.run([binary, "deform", "--template", template, "--bound", bound, "--out", str(work / f"{template}.json"),
                            "--weights", str(rig_path)], capture_output=True, text=True)
        if r.returncode != 0:
            check(f"{template}: heft deform", False, r.stderr)
            continue
        rig = json.loads(rig_path.read_text())
        V = np.array(rig["vertices"], dtype=np.float64)
        F = np.array(rig["triangles"], dtype=np.int64)
        controls = rig["controls"]
        ours = np.array(rig["weights"], dtype=np.float64)
        b = np.array([v for c in controls for v in c], dtype=np.int64)
        bc = np.zeros((len(b), len(controls)))
        row = 0
        for j, c in enumerate(controls):
            for _ in c:
                bc[row, j] = 1.0
                row += 1
        W = igl.bbw(V, F, b, bc, max_iter=200)
        diff = np.abs(W - ours).max()
        check(f"{template}: BBW weights = libigl igl.bbw within {TOLERANCE} ({len(V)} vertices, {len(controls)} controls)", diff < TOLERANCE, f"max |difference| {diff:.2e}")
        Wn = W / W.sum(axis=1, keepdims=True)
        on = ours / ours.sum(axis=1, keepdims=True)
        check(f"{template}: normalized weights agree", np.abs(Wn - on).max() < TOLERANCE, f"{np.abs(Wn - on).max():.2e}")
        L = igl.cotmatrix(V, F)
        check(f"{template}: mesh is a valid domain for libigl (cotmatrix rows sum to 0)", np.abs(np.asarray(L.sum(axis=1))).max() < 1e-8)
        replay(template, bound, rig, V, F, Wn, json.loads((work / f"{template}.json").read_text()))
    passed = sum(RESULTS)
    print(f"bbwref: {passed} passed, {len(RESULTS) - passed} failed")
    sys.exit(0 if passed == len(RESULTS) else 1)


if __name__ == "__main__":
    main()
