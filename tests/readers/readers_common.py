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


def weight_mass_g(w):
    """One weight of design.json's `controller.weight`: a ball's density times
    its volume, or a hex nut's own mass."""
    if "hex_nut" in w:
        return w["hex_nut"]["mass_g"]
    if "shot_fill" in w:
        f = w["shot_fill"]
        return f.get("mass_g") or (f["packing_fraction"] * f["shot_density_g_per_cm3"] * 1e-3
                                   * math.pi * f["pocket_diameter_mm"] ** 2 / 4 * f["fill_height_mm"])
    return w["density_g_per_cm3"] * 1e-3 * 4 / 3 * math.pi * (w["diameter_mm"] / 2) ** 3


def weight_height_mm(w):
    """A weight's height through the plate: a ball's diameter, a nut's thickness."""
    if "hex_nut" in w:
        return w["hex_nut"]["thickness_mm"]
    if "shot_fill" in w:
        return w["shot_fill"]["fill_height_mm"]
    return w["diameter_mm"]


def hexagon(center, diameter_mm):
    """The regular hexagon of corners on the circle of `diameter_mm` about
    `center`, two corners on the line parallel to x (flats parallel to x),
    as (x, y) corners counter-clockwise."""
    r = diameter_mm / 2
    return [(center[0] + r * math.cos(math.radians(60 * k)), center[1] + r * math.sin(math.radians(60 * k)))
            for k in range(6)]


def socket_area_mm2(s):
    """A socket's area: a circle's, or its hexagon's by the shoelace formula."""
    if s.get("shape") == "hexagon":
        pts = hexagon(s["center_mm"], s["diameter_mm"])
        return abs(sum(pts[i][0] * pts[i - 1][1] - pts[i - 1][0] * pts[i][1] for i in range(6))) / 2
    return math.pi * s["diameter_mm"] ** 2 / 4


def weight_inertia(w):
    """(mass g, ∫(y² + z²) dm about its centre g·mm², the same with x): a
    ball's 2mr²/5; a hex nut meshed by trimesh (a hexagonal prism across its
    flats, less its hole, extruded by shapely and trimesh) and a shot fill (a
    cylinder of its cavity) at their own mass."""
    m = weight_mass_g(w)
    import shapely
    import trimesh
    if "shot_fill" in w:
        # A uniform cylinder of the fill, meshed finely by trimesh.
        f = w["shot_fill"]
        mesh = trimesh.creation.cylinder(radius=f["pocket_diameter_mm"] / 2, height=f["fill_height_mm"], sections=512)
        mesh.density = m / mesh.volume
        inertia = mesh.moment_inertia
        return m, inertia[0, 0], inertia[1, 1]
    if "hex_nut" not in w:
        r = w["diameter_mm"] / 2
        return m, 0.4 * m * r * r, 0.4 * m * r * r
    n = w["hex_nut"]
    body = shapely.Polygon(hexagon((0.0, 0.0), n["across_flats_mm"] * 2 / math.sqrt(3)))
    body = body.difference(shapely.Point(0, 0).buffer(n["hole_mm"] / 2, 512))
    mesh = trimesh.creation.extrude_polygon(body, n["thickness_mm"])
    mesh.apply_translation([0, 0, -n["thickness_mm"] / 2])
    mesh.density = m / mesh.volume
    inertia = mesh.moment_inertia
    return m, inertia[0, 0], inertia[1, 1]


def plate_volume_mm3(d):
    """The plate's material: the design's mass less its weights, over the density, mm³."""
    w = d["controller"]["weight"]
    m = d["mass_properties"]["mass_g"] - weight_mass_g(w) * len(d["cut"]["balls"])
    return m / (d["controller"]["material"]["density_g_per_cm3"] * 1e-3)
