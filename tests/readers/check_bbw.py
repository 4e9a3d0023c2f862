"""libigl as the oracle for heft's bounded biharmonic weights.

heft deforms built-in targets and dumps its mesh, controls and unnormalized
weights (`heft deform --weights`); libigl's `igl.bbw` solves the same problem
(its cotangent Laplacian, Voronoi mass matrix and active-set QP) on the same
mesh and boundary conditions. The weights must agree within TOLERANCE.
Closes with "N passed, N failed"; exits 1 on any failure.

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
    passed = sum(RESULTS)
    print(f"bbwref: {passed} passed, {len(RESULTS) - passed} failed")
    sys.exit(0 if passed == len(RESULTS) else 1)


if __name__ == "__main__":
    main()
