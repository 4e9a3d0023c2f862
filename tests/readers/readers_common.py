"""What the reader scripts share: one line per check, the heft binary, the
closing count, and the plate's material as design.json states it."""

import math
import subprocess
import sys

RESULTS = []


def check(name, ok, detail=""):
    """Records and prints one check."""
    RESULTS.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))


def heft(binary, *args):
    """Runs the heft binary, output captured."""
    return subprocess.run([binary, *args], capture_output=True, text=True)


def finish(label):
    """Prints "LABEL: N passed, N failed" and exits 1 on any failure."""
    passed = sum(RESULTS)
    failed = len(RESULTS) - passed
    print(f"{label}: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


def plate_volume_mm3(d):
    """The plate's material: the design's mass less its balls, over the density, mm³."""
    w = d["controller"]["weight"]
    ball = w["density_g_per_cm3"] * 1e-3 * 4 / 3 * math.pi * (w["diameter_mm"] / 2) ** 3
    m = d["mass_properties"]["mass_g"] - ball * len(d["cut"]["balls"])
    return m / (d["controller"]["material"]["density_g_per_cm3"] * 1e-3)
