#!/usr/bin/env python3
"""Writes a dense test model for `heft-bench deform`: a sword of three closed,
welded boxes (objects Grip, Guard, Blade; mm; the handle frame's y along
the model's y, its thin direction along z), each face subdivided into a
grid so the whole has about TRIANGLES triangles.

Usage: python3 scripts/dense-model.py OUT.obj [TRIANGLES]   (default 100000)
Then:  heft-bench deform --target OUT.obj --handle-node Grip --bound -60,60,-50,330
"""

import math
import sys

BOXES = [
    ("Grip", (-15.0, -50.0, -12.5), (15.0, 50.0, 12.5)),
    ("Guard", (-80.0, 50.0, -10.0), (80.0, 66.0, 10.0)),
    ("Blade", (-25.0, 66.0, -3.0), (25.0, 666.0, 3.0)),
]


def box(lo, hi, step):
    """Vertices and triangles of a closed box with faces gridded at ~step mm."""
    n = [max(1, math.ceil((hi[a] - lo[a]) / step)) for a in range(3)]
    index, verts, tris = {}, [], []

    def vid(p):
        key = tuple(round(c, 6) for c in p)
        if key not in index:
            index[key] = len(verts)
            verts.append(key)
        return index[key]

    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        for side, value in ((0, lo[axis]), (1, hi[axis])):
            for i in range(n[u]):
                for j in range(n[v]):
                    corners = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis] = value
                        p[u] = lo[u] + (hi[u] - lo[u]) * (i + di) / n[u]
                        p[v] = lo[v] + (hi[v] - lo[v]) * (j + dj) / n[v]
                        corners.append(vid(p))
                    a, b, c, d = corners
                    # Outward orientation: flip on one side and for the
                    # axis whose (u, v) order is left-handed.
                    if (side == 0) != (axis == 1):
                        tris += [(a, c, b), (a, d, c)]
                    else:
                        tris += [(a, b, c), (a, c, d)]
    return verts, tris


def area(lo, hi):
    dx, dy, dz = (hi[a] - lo[a] for a in range(3))
    return 2 * (dx * dy + dy * dz + dz * dx)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    out = sys.argv[1]
    want = int(sys.argv[2]) if len(sys.argv) == 3 else 100_000
    if not 12 <= want <= 10_000_000:
        sys.exit("TRIANGLES: expected 12 to 10000000")
    total_area = sum(area(lo, hi) for _, lo, hi in BOXES)
    step = math.sqrt(2 * total_area / want)
    lines, offset, count = [], 1, 0
    for name, lo, hi in BOXES:
        verts, tris = box(lo, hi, step)
        lines.append(f"o {name}")
        lines += [f"v {x} {y} {z}" for x, y, z in verts]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in tris]
        offset += len(verts)
        count += len(tris)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    import os
    os.replace(tmp, out)
    print(f"wrote {out}: {count} triangles")


if __name__ == "__main__":
    main()
