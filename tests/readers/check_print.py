"""PrusaSlicer's command line as the oracle of printed controllers.

Designs controllers in printed and laser-cut materials with the heft binary,
slices their 3MF and STL with Debian's prusa-slicer, and reads the G-code:
the print pauses once, before the first layer over the cavities (the rule of
heft's materials: cavity floor, top and plate top on the first layer boundary
at or above shell, floor + ball + headroom, top + shell; the pause before the
layer above the top, which closes onto the balls when there is no headroom), the filament volume is the plate's (no ball printed;
within 1 %), and only the plate is printed. trimesh checks the printed
plate's mass properties with the balls at their height in the cavities, and
pdftotext that the sheet names the pause. The bed check is run against
printer presets. Prints one line per check and "print: N passed, N failed";
exits 1 on any failure.

Usage: python check_print.py HEFT_BINARY WORK_DIR
"""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).parent))
from readers_common import check, finish, heft, plate_volume_mm3, weight_height_mm, weight_inertia  # noqa: E402

def boundary_at_or_above(z, first, lh):
    """The first layer boundary first + k·lh at or above z."""
    if z <= first + 1e-6:
        return first
    return first + math.ceil((z - first - 1e-6) / lh) * lh


def cavity(material, ball_mm):
    """(floor, top, plate, pause_z, pause_layer) by the documented rule."""
    p = material["print"]
    first, lh, shell = p["first_layer_height_mm"], p["layer_height_mm"], p["shell_mm"]
    floor = boundary_at_or_above(shell, first, lh)
    top = boundary_at_or_above(floor + ball_mm + p.get("headroom_mm", material["socket_clearance_mm"]), first, lh)
    plate = boundary_at_or_above(max(top + shell, 0.0), first, lh)
    pause = top + lh
    return floor, top, plate, pause, round((pause - first) / lh) + 1


def slice_file(path, out, d, bed=(250, 210), profile=()):
    """Slices with PrusaSlicer's built-in defaults, the bed shape and `profile`
    (extra options): a printed plate's 3MF carries its own settings and
    placement, so it is sliced with no others."""
    w, h = bed
    r = subprocess.run(["prusa-slicer", "--export-gcode", "--gcode-label-objects",
                        "--bed-shape", f"0x0,{w}x0,{w}x{h},0x{h}", *profile,
                        "-o", str(out), str(path)], capture_output=True, text=True)
    check(f"{path.name}: prusa-slicer slices it{' with ' + ' '.join(profile) if profile else ' from its defaults and the bed alone'}",
          r.returncode == 0 and out.exists(), "" if r.returncode == 0 else (r.stdout + r.stderr)[-300:])
    return out.read_text() if out.exists() else ""


def solid_profile(d, bed=(250, 210)):
    """The options a file without settings (an STL) is sliced with: 100 %
    rectilinear in the material's layers, centred on the bed."""
    p = d["controller"]["material"].get("print", {"layer_height_mm": 0.2, "first_layer_height_mm": 0.2})
    return ("--layer-height", str(p["layer_height_mm"]), "--first-layer-height", str(p["first_layer_height_mm"]),
            "--fill-density", "100%", "--fill-pattern", "rectilinear", "--center", f"{bed[0] / 2},{bed[1] / 2}")


def extrusion_box(text):
    """[x0, y0, x1, y1] of every extruding move of the G-code, mm."""
    box = [math.inf, math.inf, -math.inf, -math.inf]
    x = y = None
    for line in text.splitlines():
        if not (line.startswith("G1 ") or line.startswith("G0 ")):
            continue
        words = dict((k, float(v)) for k, v in re.findall(r"([XYE])(-?[\d.]+)", line.split(";")[0]))
        nx, ny = words.get("X", x), words.get("Y", y)
        if words.get("E", 0) > 0 and x is not None and nx is not None and (nx, ny) != (x, y):
            box = [min(box[0], x, nx), min(box[1], y, ny), max(box[2], x, nx), max(box[3], y, ny)]
        x, y = nx, ny
    return box


def gcode_facts(text):
    """Layer heights in order, the layers before each pause, filament cm³, objects printed."""
    layers, pauses = [], []
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(";Z:"):
            layers.append(float(line[3:]))
        elif line.startswith(";PAUSE_PRINT"):
            pauses.append(len(layers))
    vol = re.search(r"^; filament used \[cm3\] = ([\d.]+)", text, re.M)
    objects = set(re.findall(r"^; printing object (\S+)", text, re.M))
    return layers, pauses, float(vol.group(1)) if vol else None, objects


def sheet_text(pdf):
    """The sheet's text as pdftotext lays it out."""
    return subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True).stdout


def plate_volume_cm3(d):
    """The plate's material, cm³."""
    return plate_volume_mm3(d) / 1000


def about_origin(mesh):
    c = mesh.center_mass
    return mesh.moment_inertia + mesh.mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))


def check_bambu_object_settings(name, path, profile):
    """Bambu Studio's and OrcaSlicer's per-object settings, read as their
    loader reads them (bbs_3mf.cpp): `Metadata/model_settings.config`'s
    object whose id is an object of `3D/3dmodel.model`, its metadata
    (other than the name) the object's settings."""
    import xml.etree.ElementTree as ET
    import zipfile
    with zipfile.ZipFile(path) as z:
        config = ET.fromstring(z.read("Metadata/model_settings.config"))
        model = ET.fromstring(z.read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    ids = {o.get("id") for o in model.findall("m:resources/m:object", ns)}
    objects = config.findall("object")
    got = {m.get("key"): m.get("value") for m in objects[0].findall("metadata")} if objects else {}
    want = {"name": "plate", "sparse_infill_density": "100%", "sparse_infill_pattern": "zig-zag",
            "layer_height": f"{profile['layer_height_mm']:g}"}
    check(f"{name}: model_settings.config sets the model's object {objects[0].get('id') if objects else '?'} "
          f"to 100 % zig-zag in {want['layer_height']} mm layers for Bambu Studio and OrcaSlicer",
          len(objects) == 1 and objects[0].get("id") in ids and got == want, f"{got}, model objects {sorted(ids)}")


def check_printed(binary, work, name, args, bed=(250, 210), filament_tolerance=0.01, why="", other_weights=False):
    """A printed design sliced from its 3MF and STL. The filament is the
    plate's within `filament_tolerance` (`why` says what a wider one is for),
    and the printed mass, the filament's and the weights', the design's
    within 1 %. For `other_weights` (another weight in a material already
    sliced both ways) the 3MF alone, without the 15 % profile."""
    out = work / name
    r = heft(binary, "design", *args, "--model", "true-size", "--out", str(out), "--formats", "stl,3mf,pdf")
    check(f"{name}: heft design {' '.join(args)}", r.returncode == 0, "" if r.returncode == 0 else (r.stdout + r.stderr)[-400:])
    if r.returncode != 0:
        return
    d = json.loads((out / "design.json").read_text())
    mat = d["controller"]["material"]
    balls = d["cut"]["balls"]
    w = d["controller"]["weight"]
    noun = "nut" if "hex_nut" in w else "shot fill" if "shot_fill" in w else "ball"
    ball_mm = weight_height_mm(w)
    floor, top, plate, pause_z, pause_layer = cavity(mat, ball_mm)
    check(f"{name}: plate {mat['thickness_mm']} mm by the rule (cavity {floor:.1f}-{top:.1f} mm)",
          abs(mat["thickness_mm"] - plate) < 1e-6, f"{mat['thickness_mm']} vs {plate}")

    mesh = trimesh.load(out / "controller.stl")
    check(f"{name}: STL watertight with {len(balls)} sealed cavities", mesh.is_watertight and mesh.body_count == 1 + len(balls),
          f"watertight {mesh.is_watertight}, {mesh.body_count} shells")
    check(f"{name}: STL volume is the plate's within 0.1 %", abs(mesh.volume / 1000 / plate_volume_cm3(d) - 1) < 1e-3,
          f"{mesh.volume / 1000:.3f} vs {plate_volume_cm3(d):.3f} cm3")
    mesh.density = mat["density_g_per_cm3"] * 1e-3
    inertia = about_origin(mesh)
    mb, own_x, own_y = weight_inertia(w)
    zb = floor + ball_mm / 2 - plate / 2
    mass, ix, iy, my = mesh.mass, inertia[0, 0], inertia[1, 1], mesh.mass * mesh.center_mass[1]
    for b in balls:
        x, y = b["center_mm"]
        mass += mb
        ix += mb * (y * y + zb * zb) + own_x
        iy += mb * (x * x + zb * zb) + own_y
        my += mb * y
    mp = d["mass_properties"]
    for key, got in [("mass_g", mass), ("ix_g_mm2", ix), ("iy_g_mm2", iy), ("my_g_mm", my)]:
        check(f"{name}: {key} of the mesh and balls at z {zb:+.2f} mm within 0.5 % of design.json",
              abs(got / mp[key] - 1) < 5e-3, f"{got:.6g} vs {mp[key]:.6g}")

    check_bambu_object_settings(name, out / "controller.3mf", mat["print"])
    text = slice_file(out / "controller.3mf", out / "plate-3mf.gcode", d, bed)
    layers, pauses, vol, objects = gcode_facts(text)
    box = extrusion_box(text)
    check(f"{name}: every extrusion, skirt included, on the {bed[0]} x {bed[1]} bed "
          f"(x {box[0]:.1f}..{box[2]:.1f}, y {box[1]:.1f}..{box[3]:.1f})",
          text and 0 <= box[0] and box[2] <= bed[0] and 0 <= box[1] and box[3] <= bed[1])
    p = mat["print"]
    first = layers[0] if layers else None
    step = layers[1] - layers[0] if len(layers) > 1 else None
    check(f"{name}: sliced in the file's layers ({p['first_layer_height_mm']} first, then {p['layer_height_mm']} mm)",
          first is not None and step is not None and abs(first - p["first_layer_height_mm"]) < 1e-6 and abs(step - p["layer_height_mm"]) < 1e-6,
          f"{layers[:3]}")
    if not other_weights:
        fifteen = slice_file(out / "controller.3mf", out / "plate-15.gcode", d, bed,
                             ("--fill-density", "15%", "--fill-pattern", "gyroid"))
        _, _, vol15, _ = gcode_facts(fifteen)
        check(f"{name}: under a 15 % gyroid profile the plate's own settings still print it solid ({vol15} cm3)",
              vol15 is not None and vol is not None and abs(vol15 / vol - 1) < 1e-3, f"{vol15} vs {vol}")
    if balls:
        at = layers[pauses[0] - 1] if pauses and pauses[0] >= 1 else None
        check(f"{name}: 3MF G-code pauses once, before layer {pause_layer} at {pause_z:.2f} mm",
              len(pauses) == 1 and pauses[0] == pause_layer and at is not None and abs(at - pause_z) < 1e-6,
              f"pauses before layers {pauses}, at {at}")
        below = layers[pauses[0] - 2] if pauses and pauses[0] >= 2 else None
        check(f"{name}: the layer before the pause ends at the cavity top {top:.2f} mm (open, full depth)",
              below is not None and abs(below - top) < 1e-6, str(below))
        check(f"{name}: the pause G-code is M601 with the message", "\nM601\n" in text and ("M117 heft: fill" if "shot_fill" in w else "M117 heft: drop") in text)
        gap = top - floor - ball_mm
        check(f"{name}: the first layer after the pause closes onto the {noun}s: {gap:.2f} mm above their tops, "
              f"under one {mat['print']['layer_height_mm']} mm layer, and the {noun} under the nozzle",
              0 <= gap < mat["print"]["layer_height_mm"] - 1e-9 and at is not None and at > floor + ball_mm)
        sheet = sheet_text(out / "assembly.pdf")
        held = "closes onto the shot" if "shot_fill" in w else f"closes onto the {noun}s"
        check(f"{name}: the sheet says the layer over the cavities holds the {noun}s", held in sheet)
    else:
        check(f"{name}: no balls, no pause", not pauses, str(pauses))
    check(f"{name}: 3MF filament {vol} cm3 within {filament_tolerance:.0%} of the plate's {plate_volume_cm3(d):.2f} cm3{why}",
          vol is not None and abs(vol / plate_volume_cm3(d) - 1) < filament_tolerance)
    if vol is not None:
        printed_g = vol * mat["density_g_per_cm3"] + mb * len(balls)
        check(f"{name}: printed, the filament's {vol * mat['density_g_per_cm3']:.1f} g and {len(balls)} {noun}s' "
              f"{mb * len(balls):.1f} g weigh {printed_g:.1f} g, within 1 % of the design's {mp['mass_g']:.1f} g",
              abs(printed_g / mp["mass_g"] - 1) < 0.01)
    check(f"{name}: one object printed, the plate", len(objects) == 1, str(objects))

    if not other_weights:
        text = slice_file(out / "controller.stl", out / "plate-stl.gcode", d, bed, solid_profile(d, bed))
        _, stl_pauses, stl_vol, _ = gcode_facts(text)
        check(f"{name}: STL filament {stl_vol} cm3 within {filament_tolerance:.0%} of the plate's (cavities kept empty)",
              stl_vol is not None and abs(stl_vol / plate_volume_cm3(d) - 1) < filament_tolerance)
        check(f"{name}: the STL carries no pause (the sheet says where to add one)", not stl_pauses)

    sheet = sheet_text(out / "assembly.pdf")
    if balls:
        check(f"{name}: the sheet names the pause height and layer",
              f"pause at {pause_z:.2f} mm, before layer {pause_layer}" in sheet)
        check(f"{name}: the sheet lists the {noun}s in order", all(re.search(rf"{noun}\s+{b['number']}\s", sheet) for b in balls))
    check(f"{name}: the sheet says print, not cut", "Print controller.3mf" in sheet and "Cut the plate" not in sheet)


def check_cut_3mf(binary, work):
    out = work / "mdf"
    r = heft(binary, "design", "--template", "test-320x180", "--max-size", "150x240", "--model", "true-size", "--out", str(out), "--formats", "3mf,pdf")
    check("mdf: heft design", r.returncode == 0, "" if r.returncode == 0 else (r.stdout + r.stderr)[-300:])
    if r.returncode != 0:
        return
    d = json.loads((out / "design.json").read_text())
    text = slice_file(out / "controller.3mf", out / "plate.gcode", d, profile=solid_profile(d))
    layers, pauses, vol, objects = gcode_facts(text)
    # A 5.5 mm sheet sliced in 0.2 mm layers prints to the last whole layer.
    want = plate_volume_cm3(d) * layers[-1] / d["controller"]["material"]["thickness_mm"] if layers else 0
    check(f"mdf: {len(d['cut']['balls'])} balls, none printed: filament {vol} cm3 within 1 % of the plate's {want:.2f} "
          f"(at the sliced height {layers[-1] if layers else '?'} mm)",
          d["cut"]["balls"] and vol is not None and abs(vol / want - 1) < 0.01)
    check("mdf: one object printed, the plate", len(objects) == 1, str(objects))
    check("mdf: a laser-cut design's 3MF has no pause", not pauses)
    sheet = sheet_text(out / "assembly.pdf")
    check("mdf: the sheet says cut and glue, not press", "Cut the plate" in sheet and "glue" in sheet and "press each" not in sheet)


def check_fit(binary, work):
    out = work / "press"
    r = heft(binary, "design", "--template", "test-320x180", "--max-size", "150x240", "--model", "true-size", "--fit", "press",
             "--out", str(out), "--formats", "pdf")
    check("press: heft design --fit press", r.returncode == 0, "" if r.returncode == 0 else (r.stdout + r.stderr)[-300:])
    if r.returncode == 0:
        d = json.loads((out / "design.json").read_text())
        ball = d["controller"]["weight"]["diameter_mm"]
        sockets = {s["diameter_mm"] for s in d["cut"]["sockets"]}
        check(f"press: sockets {sockets} mm are narrower than the {ball} mm balls", sockets and max(sockets) < ball)
        sheet = sheet_text(out / "assembly.pdf")
        check("press: the sheet says press, not glue", "press each" in sheet and "glue each" not in sheet)
    for material in ["acrylic-5", "pla-100"]:
        r = heft(binary, "design", "--template", "test-320x180", "--max-size", "150x240", "--model", "true-size", "--fit", "press",
                 "--material", material, "--out", str(work / f"press-{material}"))
        check(f"--fit press on {material} is refused naming --fit, exit 2", r.returncode == 2 and "--fit" in r.stderr, r.stderr[-200:])


def check_beds(binary, work):
    design = work / "pla" / "design.json"
    for printer, ok in [("prusa-mk4", True), ("prusa-xl", True), ("prusa-mini", False)]:
        r = heft(binary, "check", str(design), "--printer", printer)
        row = next((l for l in r.stdout.splitlines() if l.startswith("bed")), "")
        check(f"bed check on {printer}: {'fits' if ok else 'refused, naming the printer and the overshoot'}",
              (r.returncode == 0) == ok and printer in r.stdout and (ok or "mm over" in r.stdout), row)
    r = heft(binary, "check", str(design), "--printer", "prusa-mk9")
    check("an unknown printer is refused with the known ones, exit 2", r.returncode == 2 and "prusa-xl" in r.stderr, r.stderr[-200:])


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    base = ["--template", "test-320x180", "--max-size", "150x240", "--max-mass", "300"]
    check_printed(binary, work, "pla", [*base, "--material", "pla-100"])
    check_printed(binary, work, "petg", [*base, "--material", "petg-100", "--printer", "prusa-xl"], bed=(360, 360))
    # 57 nuts, one in every cell: PrusaSlicer bridges each cavity with round
    # threads (the layer over them +20 % of its plastic) and overlaps the
    # perimeters in the 1.1 mm webs between the hexagons' corners (+1.6 % in
    # the cavities' layers): +1.8 % of filament, +0.9 % of the printed mass.
    # Lead-free shot poured level into 60 round cavities, 10 x 6 mm, 1 mm
    # apart: the same, +1.1 % of filament.
    wide = " (its bridges and narrow webs: the mass check below holds to 1 %)"
    check_printed(binary, work, "pla-nut-m6", [*base, "--material", "pla-100", "--weight", "nut-m6"],
                  filament_tolerance=0.02, why=wide, other_weights=True)
    check_printed(binary, work, "pla-shot-bismuth", [*base, "--material", "pla-100", "--weight", "shot-bismuth"],
                  filament_tolerance=0.02, why=wide, other_weights=True)
    check_cut_3mf(binary, work)
    check_fit(binary, work)
    check_beds(binary, work)
    finish("print")


if __name__ == "__main__":
    main()
