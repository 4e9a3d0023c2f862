"""The Python peer of scripts/bench (scripts/peer.py) designs the part heft
designs, under heft's default model and under the true-size prior: the same
grid and the same reachable region (so the timing
compares like with like), a design that meets the target, and files that
open — the DXF in ezdxf, the STL and 3MF in trimesh (closed, the plate's
volume), the PDF in poppler.

    python check_peer.py HEFT_BINARY OUT_DIR
"""

import json
import math
import pathlib
import subprocess
import sys

import ezdxf
import trimesh

from readers_common import check, finish, heft

binary, out = sys.argv[1], pathlib.Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
root = pathlib.Path(__file__).resolve().parents[2]
def check_model(model):
    """heft and the peer design the same part under `model`."""
    here = out / model
    r = heft(binary, "design", "--target-size", "300x160", "--outline", "paper-frame", "--model", model,
             "--out", str(here / "heft"))
    check(f"heft designs paper-frame for 300 x 160 mm ({model})", r.returncode == 0, r.stderr[-300:])
    p = subprocess.run([sys.executable, str(root / "scripts" / "peer.py"), "--target-size", "300x160",
                        "--outline", "paper-frame", "--model", model, "--out", str(here / "peer"), "--json"],
                       capture_output=True, text=True)
    check(f"the peer runs ({model})", p.returncode == 0, p.stderr[-500:])
    h = json.loads((here / "heft" / "design.json").read_text())
    peer = json.loads(p.stdout)
    check(f"the same grid ({model})", peer["cells"] == len(h["controller"]["cells"]),
          f"{peer['cells']} cells against heft's {len(h['controller']['cells'])}")
    gap = max(abs(a - b) for u, v in zip(h["result"]["reachable"]["region_mm"], peer["region_mm"])
              for a, b in zip(u, v))
    check(f"the same reachable region (support points within 0.01 mm; {model})", gap <= 0.01, f"{gap:.5f} mm")
    err = max(abs(a - b) for a, b in zip(peer["predicted_mm"], peer["target_mm"]))
    check(f"the peer's design is within 1 mm of the target ({model})", err <= 1.0, f"{err:.3f} mm")
    check(f"the peer's design is within the mass limit ({model})", peer["mass_g"] <= 150.0,
          f"{peer['mass_g']:.1f} g")
    # Both optimize the same cost: their masses are within a few grams.
    gap_g = abs(peer["mass_g"] - h["mass_properties"]["mass_g"])
    check(f"the two designs' masses within 3 g ({model})", gap_g <= 3.0, f"{gap_g:.2f} g")
    doc = ezdxf.readfile(here / "peer" / "controller.dxf")
    layers = {e.dxf.layer for e in doc.modelspace()}
    # MARK holds the sockets' centres: empty without balls.
    expected = {"CUT_INNER", "CUT_OUTER"} | ({"MARK"} if peer["balls"] else set())
    check(f"its DXF has the layers of its cuts ({model})", expected <= layers, str(sorted(layers)))
    for name in ("controller.stl", "controller.3mf"):
        mesh = trimesh.load(here / "peer" / name, force="mesh")
        check(f"its {name} is closed ({model})", mesh.is_watertight)
        # The plate's material: the peer's mass less its balls, over the density.
        w, rho = h["controller"]["weight"], h["controller"]["material"]["density_g_per_cm3"] * 1e-3
        ball_g = w["density_g_per_cm3"] * 1e-3 * 4 / 3 * math.pi * (w["diameter_mm"] / 2) ** 3
        expected = (peer["mass_g"] - ball_g * peer["balls"]) / rho
        check(f"its {name} holds the plate's volume (within 1 %; {model})",
              abs(mesh.volume - expected) <= 0.01 * expected, f"{mesh.volume:.0f} against {expected:.0f} mm3")
    pdf = subprocess.run(["pdftotext", str(here / "peer" / "assembly.pdf"), "-"], capture_output=True, text=True)
    check(f"its PDF reads ({model})", pdf.returncode == 0 and "Assembly" in pdf.stdout, pdf.stderr[-200:])


for model in ("paper-consistent", "true-size"):
    check_model(model)
finish("peer")
