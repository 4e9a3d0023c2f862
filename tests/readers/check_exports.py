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
import shapely
import trimesh
from ezdxf import bbox as dxf_bbox
from ezdxf.addons.drawing import Frontend, RenderContext, layout as dxf_layout, svg as dxf_svg
from ezdxf.addons.drawing.config import BackgroundPolicy, Configuration
from PIL import Image

sys.path.insert(0, str(Path(__file__).parent))
from readers_common import hexagon, socket_area_mm2, weight_inertia  # noqa: E402

# The laser layers, their colours and DXF colour indices, in job order.
LASER_LAYERS = {"MARK": ("#000000", 7), "MARK_SCALE": ("#000000", 7),
                "CUT_INNER": ("#0000ff", 5), "CUT_OUTER": ("#ff0000", 1)}
# Least distance from a ball number to a cut, mm (heft's rule, less 1 µm of rounding).
LABEL_CLEARANCE_MM = 0.5 - 1e-3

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
    a -= sum(socket_area_mm2(s) for s in d["cut"]["sockets"])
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
    check(f"{path.name}: layers {list(LASER_LAYERS)} with colours {[v[1] for v in LASER_LAYERS.values()]}",
          all(names.get(n) == v[1] for n, v in LASER_LAYERS.items()), str(names))
    msp = doc.modelspace()
    poly = "LWPOLYLINE" if version != "AC1009" else "POLYLINE"
    inner = list(msp.query(f'{poly}[layer=="CUT_INNER"]'))
    corners = [len(list(e.vertices() if poly == "LWPOLYLINE" else e.points())) for e in inner]
    squares = [e for e, n in zip(inner, corners) if n == 4]
    hexagons = [e for e, n in zip(inner, corners) if n == 6]
    circles = msp.query('CIRCLE[layer=="CUT_INNER"]')
    outer = msp.query(f'{poly}[layer=="CUT_OUTER"]')
    round_sockets = [s for s in d["cut"]["sockets"] if s.get("shape", "circle") == "circle"]
    hex_sockets = [s for s in d["cut"]["sockets"] if s.get("shape") == "hexagon"]
    check(f"{path.name}: {len(d['cut']['holes'])} squares on CUT_INNER", len(squares) == len(d["cut"]["holes"]), str(len(squares)))
    check(f"{path.name}: {len(round_sockets)} circles and {len(hex_sockets)} closed hexagons on CUT_INNER",
          len(circles) == len(round_sockets) and len(hexagons) == len(hex_sockets)
          and all(e.is_closed for e in hexagons) and len(inner) == len(squares) + len(hexagons),
          f"{len(circles)} circles, {len(hexagons)} hexagons, {len(inner)} polylines")
    check(f"{path.name}: one closed outline on CUT_OUTER", len(outer) == 1 and outer[0].is_closed, str(len(outer)))
    strokes = msp.query(f'{poly}[layer=="MARK"]')
    check(f"{path.name}: ball numbers as strokes on MARK", len(strokes) >= len(d["cut"]["balls"]), str(len(strokes)))
    bar = msp.query(f'{poly}[layer=="MARK_SCALE"]')
    check(f"{path.name}: scale bar on MARK_SCALE", len(bar) >= 4, str(len(bar)))
    if version != "AC1009":
        xs = [p[0] for p in outer[0].get_points("xy")]
        want_x = max(p[0] for p in d["controller"]["outline"]) + kerf / 2
        check(f"{path.name}: outline x_max {want_x:.3f} (kerf {kerf})", abs(max(xs) - want_x) < 1e-3, f"{max(xs):.4f}")
        if circles:
            r = circles[0].dxf.radius
            want_r = round_sockets[0]["diameter_mm"] / 2 - kerf / 2
            # The DXF rounds every number to 0.001 mm.
            check(f"{path.name}: socket radius {want_r:.4f} to the file's 0.001 mm", abs(r - want_r) <= 5e-4 + 1e-9, f"{r}")
        if hexagons:
            # Across flats (along y) and corners (along x) of every hexagon,
            # less the kerf across its flats.
            s = hex_sockets[0]
            flats = s["diameter_mm"] * math.sqrt(3) / 2 - kerf
            worst = 0.0
            for e in hexagons:
                pts = list(e.get_points("xy"))
                xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                worst = max(worst, abs(max(ys) - min(ys) - flats), abs(max(xs) - min(xs) - flats * 2 / math.sqrt(3)))
            check(f"{path.name}: every hexagon {flats:.3f} mm across flats (y), {flats * 2 / math.sqrt(3):.3f} across corners (x)",
                  worst <= 2e-3, f"worst {worst:.4f} mm")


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
    mass, ix, iy, my = mesh.mass, I[0, 0], I[1, 1], mesh.mass * mesh.center_mass[1]
    # The tensor's off-diagonal entry is minus the product of inertia.
    mx, ixy = mesh.mass * mesh.center_mass[0], -I[0, 1]
    m, own_x, own_y = weight_inertia(d["controller"]["weight"])
    for b in d["cut"]["balls"]:
        x, y = b["center_mm"]
        mass += m
        ix += m * y * y + own_x
        iy += m * x * x + own_y
        my += m * y
        mx += m * x
        ixy += m * x * y
    mp = d["mass_properties"]
    quantities = [("mass_g", mass, mp["mass_g"]), ("ix_g_mm2", ix, mp["ix_g_mm2"]),
                  ("iy_g_mm2", iy, mp["iy_g_mm2"]), ("my_g_mm", my, mp["my_g_mm"])]
    if d["request"]["options"]["grid"].get("symmetry") == "none":
        quantities += [("mx_g_mm", mx, mp["mx_g_mm"]), ("ixy_g_mm2", ixy, mp["ixy_g_mm2"])]
    else:
        # Mirror-symmetric: no lateral moment, no product of inertia.
        check(f"{path.name}: M_x and I_xy vanish (mirror-symmetric)",
              abs(mx) < 1e-6 * my and abs(ixy) < 1e-6 * ix, f"{mx:.3g}, {ixy:.3g}")
    for name, got, want in quantities:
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
    check(f"{path.name}: the plate is its one object (no printed balls)", names == ["plate"], str(names))
    items = model.GetBuildItems()
    n = 0
    while items.MoveNext():
        n += 1
    check(f"{path.name}: one build item", n == 1, str(n))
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
    for m in re.finditer(r"(?:ball|nut)\s+(\d+)\s+x\s+(-?[\d.]+)\s+y\s+(-?[\d.]+)\s+\|\s+x\s+(-?[\d.]+)\s+y\s+(-?[\d.]+)", text):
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


def cuts_of(d):
    """The squares, sockets and outline of design.json as shapely geometry."""
    squares = [shapely.box(h["center_mm"][0] - h["side_mm"] / 2, h["center_mm"][1] - h["side_mm"] / 2,
                           h["center_mm"][0] + h["side_mm"] / 2, h["center_mm"][1] + h["side_mm"] / 2)
               for h in d["cut"]["holes"]]
    sockets = [shapely.Polygon(hexagon(s["center_mm"], s["diameter_mm"])) if s.get("shape") == "hexagon"
               else shapely.Point(s["center_mm"]).buffer(s["diameter_mm"] / 2, 256) for s in d["cut"]["sockets"]]
    return squares + sockets, shapely.Polygon(d["controller"]["outline"])


def check_labels_clear(name, strokes, d):
    """Every stroke of a ball number keeps the clearance from every cut and lies inside the outline."""
    cuts, outline = cuts_of(d)
    tree = shapely.STRtree(cuts)
    bad = []
    for line in strokes:
        g = shapely.LineString(line)
        near = tree.query(g.buffer(LABEL_CLEARANCE_MM), predicate="intersects")
        if len(near) or not outline.buffer(-LABEL_CLEARANCE_MM).contains(g):
            bad.append(line[0])
    check(f"{name}: {len(strokes)} label strokes clear of every cut by 0.5 mm, inside the outline", strokes and not bad,
          f"{len(bad)} too close, first at {bad[:1]}")


def svg_polylines(d_attr):
    """The polylines of an SVG path of M/L/Z commands, as (x, y) lists."""
    out = []
    for cmd, x, y in re.findall(r"([ML])\s*(-?[\d.]+)[ ,](-?[\d.]+)", d_attr):
        if cmd == "M":
            out.append([])
        out[-1].append((float(x), float(y)))
    return out


def dominant(pixels):
    """The colour class of the darkest pixel among `pixels` (RGB rows)."""
    p = pixels[np.argmin(pixels.sum(axis=1))].astype(int)
    r, g, b = p
    if r > 245 and g > 245 and b > 245:
        return "white"
    if r - max(g, b) > 12:
        return "#ff0000"
    if b - max(r, g) > 12:
        return "#0000ff"
    if max(r, g, b) - min(r, g, b) <= 12:
        return "#000000"
    return f"other {r},{g},{b}"


def check_seen_at_96_dpi(svg_path, d, work):
    """The SVG as a viewer shows it, rsvg-convert at 96 dpi: a drawn pixel
    (darker than light grey) within a pixel of every point sampled every
    2 mm along the outline and of every hole's and socket's edge."""
    png = work / (svg_path.stem + "-96dpi.png")
    r = subprocess.run(["rsvg-convert", "--dpi-x", "96", "--dpi-y", "96", "--background-color", "white",
                        str(svg_path), "-o", str(png)], capture_output=True, text=True)
    check(f"{svg_path.name}: rsvg-convert renders it at 96 dpi", r.returncode == 0, r.stderr[-200:])
    if r.returncode != 0:
        return
    grey = np.asarray(Image.open(png).convert("L")).astype(int)
    vb = [float(v) for v in ET.parse(svg_path).getroot().get("viewBox").split()]
    sx, sy = grey.shape[1] / vb[2], grey.shape[0] / vb[3]

    def drawn(x, y):
        i, j = int(round((-y - vb[1]) * sy)), int(round((x - vb[0]) * sx))
        return grey[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2].min() < 200

    ring = shapely.LinearRing(d["controller"]["outline"])
    points = [ring.interpolate(s) for s in np.arange(0, ring.length, 2.0)]
    points = [(p.x, p.y) for p in points]
    for h in d["cut"]["holes"]:
        (cx, cy), a = h["center_mm"], h["side_mm"] / 2
        points += [(cx - a, cy), (cx + a, cy), (cx, cy - a), (cx, cy + a)]
    for so in d["cut"]["sockets"]:
        (cx, cy), a = so["center_mm"], so["diameter_mm"] / 2
        if so.get("shape") == "hexagon":
            points += hexagon(so["center_mm"], so["diameter_mm"])
        else:
            points += [(cx - a, cy), (cx + a, cy), (cx, cy - a), (cx, cy + a)]
    missing = [p for p in points if not drawn(*p)]
    check(f"{svg_path.name}: at 96 dpi every cut shows ({len(points)} points along the outline and the holes' edges)",
          not missing, f"{len(missing)} blank, e.g. {missing[:3]}")


def check_laser_render(svg_path, dxf_path, d, work):
    """The laser files rendered by independent renderers: the colour at each cut and mark is its operation's."""
    png = work / (svg_path.stem + "-render.png")
    px_per_mm = 10
    r = subprocess.run(["rsvg-convert", "--zoom", str(px_per_mm * 25.4 / 96), "--background-color", "white",
                        str(svg_path), "-o", str(png)], capture_output=True, text=True)
    check(f"{svg_path.name}: rsvg-convert renders it", r.returncode == 0, r.stderr[-200:])
    if r.returncode != 0:
        return
    img = np.asarray(Image.open(png).convert("RGB"))
    root = ET.parse(svg_path).getroot()
    vb = [float(v) for v in root.get("viewBox").split()]
    sx, sy = img.shape[1] / vb[2], img.shape[0] / vb[3]

    def colour_at(x, y):
        """Colour class near the handle-frame point (x, y)."""
        i, j = int(round((-y - vb[1]) * sy)), int(round((x - vb[0]) * sx))
        win = img[max(i - 2, 0):i + 3, max(j - 2, 0):j + 3].reshape(-1, 3)
        return dominant(win)

    outline = d["controller"]["outline"]
    a, b = outline[0], outline[1]
    samples = [("CUT_OUTER", ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2))]
    samples += [("CUT_INNER", (s["center_mm"][0] + s["diameter_mm"] / 2, s["center_mm"][1])) for s in d["cut"]["sockets"][:5]]
    samples += [("CUT_INNER", (h["center_mm"][0] - h["side_mm"] / 2, h["center_mm"][1])) for h in d["cut"]["holes"][:5]]
    ns = {"s": "http://www.w3.org/2000/svg"}
    for gid in ["MARK", "MARK_SCALE"]:
        for path in root.findall(f"s:g[@id='{gid}']/s:path", ns)[:5]:
            x, y = svg_polylines(path.get("d"))[0][0]
            samples.append((gid, (x, -y)))
    wrong = [(layer, at, got) for layer, at in samples if (got := colour_at(*at)) != LASER_LAYERS[layer][0]]
    check(f"{svg_path.name}: rendered, {len(samples)} cuts and marks drawn in their operation's colour", not wrong, str(wrong[:3]))

    check_seen_at_96_dpi(svg_path, d, work)

    doc = ezdxf.readfile(dxf_path)
    msp = doc.modelspace()
    ctx = RenderContext(doc)
    ctx.set_current_layout(msp)
    ctx.current_layout_properties.set_colors("#ffffff")
    drawn = {}
    for e in msp:
        drawn.setdefault(e.dxf.layer, set()).add(ctx.resolve_all(e).color)
    want = {k: {v[0]} for k, v in LASER_LAYERS.items()}
    check(f"{dxf_path.name}: ezdxf's drawing add-on draws each layer in its operation's colour (as the SVG)", drawn == want, str(drawn))
    backend = dxf_svg.SVGBackend()
    Frontend(ctx, backend, config=Configuration(background_policy=BackgroundPolicy.WHITE)).draw_layout(msp)
    page = backend.get_string(dxf_layout.Page(0, 0, dxf_layout.Units.mm))
    colours = set(re.findall(r"#[0-9a-f]{6}", page.lower()))
    check(f"{dxf_path.name}: rendered by ezdxf's SVG backend in red, blue and black",
          {"#ff0000", "#0000ff", "#000000"} <= colours, str(sorted(colours)))
    ext = dxf_bbox.extents(msp)
    lo, hi = doc.header["$EXTMIN"], doc.header["$EXTMAX"]
    check(f"{dxf_path.name}: $EXTMIN/$EXTMAX are the drawing's extents",
          max(abs(lo[0] - ext.extmin[0]), abs(lo[1] - ext.extmin[1]), abs(hi[0] - ext.extmax[0]), abs(hi[1] - ext.extmax[1])) < 1e-3,
          f"{lo} {hi} vs {ext.extmin} {ext.extmax}")
    poly = "LWPOLYLINE"
    strokes = [[tuple(p) for p in e.get_points("xy")] for e in msp.query(f'{poly}[layer=="MARK"]')]
    check_labels_clear(dxf_path.name, strokes, d)
    svg_strokes = [[(x, -y) for x, y in line] for p in root.findall("s:g[@id='MARK']/s:path", ns)
                   for line in svg_polylines(p.get("d"))]
    check_labels_clear(svg_path.name, svg_strokes, d)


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
    hexes = [s for s in d["cut"]["sockets"] if s.get("shape") == "hexagon"]
    check(f"{path.name}: {len(d['cut']['holes'])} squares, {len(d['cut']['sockets']) - len(hexes)} circles, {len(hexes)} hexagons",
          len(inner.findall("s:rect", ns)) == len(d["cut"]["holes"])
          and len(inner.findall("s:circle", ns)) == len(d["cut"]["sockets"]) - len(hexes)
          and len(inner.findall("s:path", ns)) == len(hexes))
    order = [g.get("id") for g in root.findall("s:g", ns)]
    check(f"{path.name}: one colour per operation, in job order, no fills",
          order == list(LASER_LAYERS) and all(groups[k].get("stroke") == v[0] for k, v in LASER_LAYERS.items())
          and all(g.get("fill") == "none" for g in groups.values()), str([(k, groups[k].get("stroke")) for k in order]))
    text = path.read_text()
    noisy = [n for n in re.findall(r"-?\d+\.\d+", text) if len(n.split(".")[1]) > 3]
    check(f"{path.name}: numbers rounded to 0.001 mm", not noisy, str(noisy[:3]))
    bb = shapely.Polygon(d["controller"]["outline"]).bounds
    check(f"{path.name}: sized to the part plus 5 mm margins (no scrap for a scale bar)",
          abs(float(w[:-2]) - (bb[2] - bb[0] + 10)) < 2e-3 and abs(float(h[:-2]) - (bb[3] - bb[1] + 10)) < 2e-3, f"{w} x {h}")


def check_five_files_and_heft_check(binary, out, d):
    """Every file of a five-format design in `out` by its reader, and `heft check` of it."""
    check_dxf(out / "controller.dxf", d)
    check_svg(out / "controller.svg", d)
    check_stl(out / "controller.stl", d)
    check_3mf(out / "controller.3mf", d)
    check_pdf(out / "assembly.pdf", d)
    r = heft(binary, "check", str(out / "design.json"))
    check(f"{out.name}: heft check passes", r.returncode == 0, r.stdout[-300:])


def design_with_weight(binary, work, weight, folder):
    """The paper frame designed to 300 x 160 mm with `weight` into WORK/folder
    in five formats: the folder and its design.json (None when it failed)."""
    out = work / folder
    r = heft(binary, "design", "--target-size", "300x160", "--outline", "paper-frame", "--model", "true-size",
             "--weight", weight, "--out", str(out), "--formats", "dxf,svg,stl,3mf,pdf")
    check(f"heft design --weight {weight} writes five files", r.returncode == 0, (r.stdout + r.stderr)[-300:])
    return out, json.loads((out / "design.json").read_text()) if r.returncode == 0 else None


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    out = work / "paper-frame"
    r = heft(binary, "design", "--target-size", "300x160", "--outline", "paper-frame", "--model", "true-size", "--out", str(out), "--formats", "dxf,svg,stl,3mf,pdf")
    check("heft design --formats all writes five files", r.returncode == 0 and all((out / f).exists() for f in
          ["controller.dxf", "controller.svg", "controller.stl", "controller.3mf", "assembly.pdf", "design.json"]))
    d = json.loads((out / "design.json").read_text())
    check_dxf(out / "controller.dxf", d)
    check_svg(out / "controller.svg", d)
    check_laser_render(out / "controller.svg", out / "controller.dxf", d, work)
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
    r = heft(binary, "design", "--target-size", "330x230", "--outline", "paper-sample", "--model", "true-size", "--out", str(wide), "--formats", "stl,3mf,pdf")
    d2 = json.loads((wide / "design.json").read_text())
    check_stl(wide / "controller.stl", d2)
    check_3mf(wide / "controller.3mf", d2)
    check_pdf(wide / "assembly.pdf", d2)

    # Balls a maker can buy: 3/8 inch steel on the weight's 11 mm grid.
    steel, d3 = design_with_weight(binary, work, "steel-3/8in", "steel-3-8in")
    if d3:
        grid = d3["request"]["options"]["grid"]
        check(f"steel-3/8in: {grid['cell_size_mm']} mm cells and a {grid['margin_mm']} mm margin (the weight's, half of it)",
              grid["cell_size_mm"] == 11.0 and grid["margin_mm"] == 5.5 and d3["controller"]["weight"]["diameter_mm"] == 9.525)
        check_five_files_and_heft_check(binary, steel, d3)

    # Hex nuts (M6, ISO 4032) in hexagonal sockets on the nut's 13 mm grid:
    # the DXF's and SVG's hexagons, the mesh's mass properties with each
    # nut's own inertia from a trimesh prism of it, the sheet's nut table.
    nuts, d5 = design_with_weight(binary, work, "nut-m6", "nut-m6")
    if d5:
        grid = d5["request"]["options"]["grid"]
        check(f"nut-m6: {len(d5['cut']['balls'])} nuts in hexagonal sockets on {grid['cell_size_mm']} mm cells",
              grid["cell_size_mm"] == 13.0 and d5["cut"]["balls"]
              and all(s.get("shape") == "hexagon" for s in d5["cut"]["sockets"]))
        check_five_files_and_heft_check(binary, nuts, d5)
        check_laser_render(nuts / "controller.svg", nuts / "controller.dxf", d5, work)
        cut = work / "nut-kerf"
        r = heft(binary, "export", str(nuts / "design.json"), "--formats", "dxf", "--kerf", "0.15", "--out", str(cut))
        check("nut-m6: heft export --kerf 0.15", r.returncode == 0)
        check_dxf(cut / "controller.dxf", d5, kerf=0.15)
        sheet = subprocess.run(["pdftotext", "-layout", str(nuts / "assembly.pdf"), "-"], capture_output=True, text=True).stdout
        check("nut-m6: the sheet's steps glue nuts into sockets across flats",
              f"glue each of the {len(d5['cut']['balls'])} nuts" in sheet and "10.10 mm across flats" in sheet)

    # An asymmetric design: its centre of mass beside the handle axis, every
    # cell a variable of its own; trimesh recomputes M_x and I_xy from the STL.
    side = work / "side-frame"
    r = heft(binary, "design", "--target-size", "260x180", "--target-offset", "25", "--symmetry", "none",
             "--outline", "side-frame", "--model", "true-size", "--out", str(side), "--formats", "dxf,svg,stl,3mf,pdf")
    check("heft design --symmetry none --target-offset 25 writes five files", r.returncode == 0, (r.stdout + r.stderr)[-300:])
    if r.returncode == 0:
        d4 = json.loads((side / "design.json").read_text())
        o = d4["result"]["predicted_offset_mm"]
        check(f"side-frame: predicted offset {o:.3f} mm within 1 mm of the 25 mm target", abs(o - 25) <= 1.0)
        check("side-frame: the design is not mirror-symmetric (M_x / m > 5 mm)",
              d4["mass_properties"]["mx_g_mm"] / d4["mass_properties"]["mass_g"] > 5.0)
        check_five_files_and_heft_check(binary, side, d4)

    # The asymmetric templates, deformed into a bound as they are. The axe's
    # thin haft under its heavy bit fails the strength check in MDF: the STL
    # is exported anyway (--force), its mass properties are what is checked.
    for template in ("axe", "hammer"):
        out = work / template
        r = heft(binary, "design", "--template", template, "--max-size", "200x400", "--symmetry", "none",
                 "--out", str(out))
        if r.returncode == 0:
            r = heft(binary, "export", str(out / "design.json"), "--formats", "stl", "--force", "--out", str(out))
        check(f"heft design --template {template} --symmetry none, exported", r.returncode == 0, (r.stdout + r.stderr)[-300:])
        if r.returncode == 0:
            d5 = json.loads((out / "design.json").read_text())
            check(f"{template}: a target offset of {d5['request']['target_offset_mm']:.1f} mm, its outline's centre of area",
                  d5["request"]["target_offset_mm"] > 5.0)
            check_stl(out / "controller.stl", d5)

    passed = sum(RESULTS)
    failed = len(RESULTS) - passed
    print(f"readers: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
