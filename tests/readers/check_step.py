"""OpenCASCADE (PyPI's cadquery-ocp) as the oracle of heft's STEP files.

Designs a laser-cut and a printed controller with the heft binary, writes
their STEP, and reads each back with OpenCASCADE's STEP reader: the file
transfers, holds one valid solid whose volume is the plate's within 0.1 %,
its face with the most wires has one per square and socket plus the outline
(laser cut), or its shell count is one plus a void per sealed cavity
(printed); every socket's edges are circles and its walls cylinders (no
spline), and FILE_SCHEMA names the protocol the file declares. Prints one line per check and "step: N passed, N failed"; exits
1 on any failure.

Usage: python check_step.py HEFT_BINARY WORK_DIR
"""

import json
import sys
from pathlib import Path

from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.GeomAbs import GeomAbs_Circle, GeomAbs_Cylinder, GeomAbs_Line, GeomAbs_Plane
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps
from OCP.IFSelect import IFSelect_RetDone
from OCP.STEPControl import STEPControl_Reader
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID, TopAbs_WIRE
from OCP.TopoDS import TopoDS
from OCP.TopExp import TopExp_Explorer

sys.path.insert(0, str(Path(__file__).parent))
from readers_common import check, finish, heft, plate_volume_mm3  # noqa: E402

def count(shape, kind):
    e, n = TopExp_Explorer(shape, kind), 0
    while e.More():
        n += 1
        e.Next()
    return n


def kinds(shape, what):
    """How many edges (what = "edges") or faces ("faces") of each geometric
    type, as the explorer meets them: an edge once per face it bounds."""
    seen = {}
    e = TopExp_Explorer(shape, TopAbs_EDGE if what == "edges" else TopAbs_FACE)
    while e.More():
        if what == "edges":
            kind = BRepAdaptor_Curve(TopoDS.Edge(e.Current())).GetType()
        else:
            kind = BRepAdaptor_Surface(TopoDS.Face(e.Current())).GetType()
        seen[kind] = seen.get(kind, 0) + 1
        e.Next()
    return seen


def check_step(binary, work, name, args):
    out = work / name
    r = heft(binary, "design", *args, "--model", "true-size", "--out", str(out), "--formats", "step")
    check(f"{name}: heft design --formats step", r.returncode == 0 and (out / "controller.step").exists(),
          "" if r.returncode == 0 else (r.stdout + r.stderr)[-300:])
    if r.returncode != 0:
        return
    d = json.loads((out / "design.json").read_text())
    text = (out / "controller.step").read_text()
    check(f"{name}: FILE_SCHEMA names the protocol the file declares (AP214 automotive_design)",
          "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));" in text
          and "APPLICATION_PROTOCOL_DEFINITION('international standard', 'automotive_design'" in text)
    reader = STEPControl_Reader()
    status = reader.ReadFile(str(out / "controller.step"))
    check(f"{name}: OpenCASCADE reads the STEP", status == IFSelect_RetDone, str(status))
    if status != IFSelect_RetDone:
        return
    reader.TransferRoots()
    shape = reader.OneShape()
    check(f"{name}: one solid", count(shape, TopAbs_SOLID) == 1, str(count(shape, TopAbs_SOLID)))
    check(f"{name}: the shape is valid (BRepCheck)", BRepCheck_Analyzer(shape).IsValid())
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    want = plate_volume_mm3(d)
    check(f"{name}: volume {props.Mass():.1f} mm3 within 0.1 % of the plate's {want:.1f}", abs(props.Mass() / want - 1) < 1e-3)
    holes, sockets = len(d["cut"]["holes"]), len(d["cut"]["sockets"])
    most = 0
    faces = TopExp_Explorer(shape, TopAbs_FACE)
    while faces.More():
        most = max(most, count(faces.Current(), TopAbs_WIRE))
        faces.Next()
    printed = "print" in d["controller"]["material"]
    inner = holes + (0 if printed else sockets)
    check(f"{name}: {inner} inner wires on the plate's face ({holes} squares{'' if printed else f', {sockets} sockets'})",
          most == 1 + inner, str(most - 1))
    if printed:
        check(f"{name}: {sockets} sealed cavities as voids", count(shape, TopAbs_SHELL) == 1 + sockets, str(count(shape, TopAbs_SHELL)))
    # Each round socket or cavity: two half circles at each end, two half
    # cylinders; each circle edge bounds two faces (the wall and an end). A
    # nut's hexagonal one: six planar walls.
    edges, faces = kinds(shape, "edges"), kinds(shape, "faces")
    hexes = sum(1 for s in d["cut"]["sockets"] if s.get("shape") == "hexagon")
    rounds = sockets - hexes
    want_circles = 4 * rounds
    edges = {k: v // 2 for k, v in edges.items()}
    check(f"{name}: OpenCASCADE sees {want_circles} circle edges and {2 * rounds} cylinders for {rounds} round sockets"
          f"{f', at least {6 * hexes + 4 * holes + 2} planes for {hexes} hexagonal ones' if hexes else ''}, "
          f"every other edge a line and face a plane",
          edges.get(GeomAbs_Circle, 0) == want_circles and faces.get(GeomAbs_Cylinder, 0) == 2 * rounds
          and faces.get(GeomAbs_Plane, 0) >= 6 * hexes + 4 * holes + 2
          and set(edges) <= {GeomAbs_Circle, GeomAbs_Line} and set(faces) <= {GeomAbs_Cylinder, GeomAbs_Plane},
          f"edges {edges}, faces {faces}")


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    check_step(binary, work, "mdf", ["--target-size", "300x160", "--outline", "paper-frame"])
    check_step(binary, work, "pla", ["--template", "test-320x180", "--max-size", "150x240", "--max-mass", "300", "--material", "pla-100"])
    check_step(binary, work, "steel-3-8in", ["--target-size", "300x160", "--outline", "paper-frame", "--weight", "steel-3/8in"])
    check_step(binary, work, "nut-m6", ["--target-size", "300x160", "--outline", "paper-frame", "--weight", "nut-m6"])
    check_step(binary, work, "pla-nut-m6", ["--template", "test-320x180", "--max-size", "150x240", "--max-mass", "300",
                                            "--material", "pla-100", "--weight", "nut-m6"])
    finish("step")


if __name__ == "__main__":
    main()
