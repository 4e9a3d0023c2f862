"""HiGHS as the oracle for heft's rounding: the exact discrete optimum of heft's cost.

heft designs a target and writes `design.json`; this script rebuilds the same
design space from that file alone (the outline, the grid's cells and mirrored
pairs, the material, the ball, the options and the power model's parameters)
and finds the best design in it with a mixed-integer program solved by HiGHS:

- a binary ball per pair (never two balls whose sockets are closer than
  socket diameter + minimum web), a binary "carved" per pair and a continuous
  carving ratio `beta` in {0} U [beta_min, cap] (beta_min from the minimum
  feature; cap 0.81, less next to a ball by the web rule), all as linear rows;
- the mass properties are linear in (ball, beta) apart from a square's own
  inertia `rho t c^4 beta^2 / 12` (under 1e-6 of `I_x`), linearized by its
  secant over [0, cap], exact at 0 and at the cap;
- the power model fixes, for a given `I_x`, the `I_y` and `M_y` at which the
  prediction is exactly the target (two linear equations in log space). So for
  every `I_x` on a scan the lightest design predicted exactly at the target is
  one MILP (minimize mass subject to three equality rows), solved to a relative
  gap of 1e-6; a golden-section search over `ln I_x` refines the best of the scan.

An asymmetric target (`OUTLINE:LxW@OFFSET`, designed with `--symmetry none
--target-offset OFFSET`: every cell its own variable) adds the model's lateral
offset, `O = (M_x / M_y) exp(c0) I_x^a I_y^b M_y^c`: with `(I_x, I_y, M_y)`
fixed, the offset at the target fixes `M_x` too, a fourth equality row.

Every reference design is then evaluated exactly here (area moments of the
outline by the shoelace formula, squares, discs and balls in closed form) and
its cost `E = w_S (E_L + E_W) + w_m m` computed with the model. heft's own
design is evaluated the same way first, to 1e-9 of the mass properties it
reports. heft's default rounding must come within MASS_TOLERANCE_G of the
reference's mass and within E_TOLERANCE of its cost; a target heft calls
unreachable must have no reference design within 1 mm.

Closes with "optimum: N passed, N failed"; exits 1 on any failure. With --table it
prints the benchmark table (target, reference, default, threshold, times)
instead of the short check.

With --grid STEP it checks every target at STEP mm steps inside the printed
reachable ranges of the outlines paper-frame and paper-sample (the benchmark
table of `scripts/bench-optimum`).

Usage: python check_optimum.py HEFT_BINARY WORK_DIR [--table] [--grid STEP] [[OUTLINE:]LxW[@OFFSET] ...]
"""

import json
import math
import multiprocessing
import subprocess
import sys
import time
from pathlib import Path

import highspy
import numpy as np

MASS_TOLERANCE_G = 0.5
E_TOLERANCE = 0.005
REACH_TOLERANCE_MM = 1.0
MASS_MARGIN_G = 1e-6
# Targets checked by default: reachable and unreachable, small and large.
DEFAULT_TARGETS = ["300x160", "240x170", "220x200", "255x220", "260x190", "330x200", "side-frame:260x180@25",
                   "paper-sample:250x230", "paper-sample:280x200"]
RESULTS = []


def check(name, ok, detail=""):
    RESULTS.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))


# ---------------------------------------------------------------- geometry


def ring_moments(ring):
    """Area, Sx = int x dA, Sy = int y dA, Jxx = int x^2 dA, Jyy = int y^2 dA (shoelace)."""
    a = sx = sy = jxx = jyy = 0.0
    n = len(ring)
    for i in range(n):
        x0, y0 = ring[i]
        x1, y1 = ring[(i + 1) % n]
        cr = x0 * y1 - x1 * y0
        a += cr / 2
        sx += (x0 + x1) * cr / 6
        sy += (y0 + y1) * cr / 6
        jxx += (x0 * x0 + x0 * x1 + x1 * x1) * cr / 12
        jyy += (y0 * y0 + y0 * y1 + y1 * y1) * cr / 12
    if a < 0:
        a, sx, sy, jxx, jyy = -a, -sx, -sy, -jxx, -jyy
    return np.array([a, sx, sy, jxx, jyy])


def square_moments(c, side):
    a = side * side
    return np.array([a, a * c[0], a * c[1], a * (c[0] ** 2 + side * side / 12), a * (c[1] ** 2 + side * side / 12)])


def disc_moments(c, r):
    a = math.pi * r * r
    return np.array([a, a * c[0], a * c[1], a * (c[0] ** 2 + r * r / 4), a * (c[1] ** 2 + r * r / 4)])


class Space:
    """heft's design space, rebuilt from a design.json."""

    def __init__(self, design, model, family, offset_model=None):
        ctl = design["controller"]
        self.family = family
        # The lateral offset of an asymmetric design's target, and the
        # model's offset output that predicts it.
        self.offset_target = design["request"].get("target_offset_mm")
        self.offset_model = offset_model
        opts = design["request"]["options"]
        mat, wt = ctl["material"], ctl["weight"]
        self.t = mat["thickness_mm"]
        self.rho = mat["density_g_per_cm3"] / 1000.0
        self.ball_d = wt["diameter_mm"]
        self.ball_m = wt["density_g_per_cm3"] / 1000.0 * math.pi / 6 * self.ball_d ** 3
        self.socket_d = self.ball_d + mat["socket_clearance_mm"]
        self.outline = ctl["outline"]
        self.cells = ctl["cells"]
        self.c = opts["grid"]["cell_size_mm"]
        self.w_shape, self.w_mass = opts["w_shape"], opts["w_mass"]
        self.max_mass = opts["max_mass_g"]
        self.web = opts["min_web_mm"]
        self.cap_max = min(opts["max_carve_ratio"], ((self.c - self.web) / self.c) ** 2)
        self.beta_min = min((opts["min_feature_mm"] / self.c) ** 2, opts["max_carve_ratio"])
        t = design["request"]["target"]
        self.target = (t["length_mm"], t["width_mm"])
        self.model = model
        npair = max(c["pair"] for c in self.cells) + 1
        self.pairs = [[] for _ in range(npair)]
        for c in self.cells:
            self.pairs[c["pair"]].append(c["center_mm"])

    def props(self, area):
        """[mass, Ix, Iy, My, Mx] of a prism of plane moments `area`."""
        a, sx, sy, jxx, jyy = area
        z2 = a * self.t ** 3 / 12
        return np.array([self.rho * self.t * a, self.rho * (self.t * jyy + z2), self.rho * (self.t * jxx + z2),
                         self.rho * self.t * sy, self.rho * self.t * sx])

    def ball(self, c):
        k = 0.4 * (self.ball_d / 2) ** 2
        m = self.ball_m
        return np.array([m, m * (c[1] ** 2 + k), m * (c[0] ** 2 + k), m * c[1], m * c[0]])

    def targets(self):
        """The target's outputs: (L, W), and the offset of an asymmetric design."""
        return self.target + (() if self.offset_target is None else (self.offset_target,))

    def distance(self, ix, iy, my):
        """The offset model's distance of the centre of mass along the axis, mm."""
        p = self.offset_model
        return math.exp(p["ln_intercept"] + p["ix_exponent"] * math.log(ix)
                        + p["iy_exponent"] * math.log(iy) + p["my_exponent"] * math.log(my))

    def plate(self):
        return self.props(ring_moments(self.outline))

    def of_cut(self, holes, sockets, balls):
        area = ring_moments(self.outline)
        for c, s in holes:
            area = area - square_moments(c, s)
        for c, d in sockets:
            area = area - disc_moments(c, d / 2)
        return self.props(area) + sum((self.ball(c) for c in balls), np.zeros(5))

    def of_design(self, design):
        cut = design["cut"]
        return self.of_cut([(h["center_mm"], h["side_mm"]) for h in cut["holes"]],
                           [(s["center_mm"], s["diameter_mm"]) for s in cut["sockets"]],
                           [b["center_mm"] for b in cut["balls"]])

    def predict(self, f):
        ix, iy, my = f[1], f[2], f[3]
        offset = []
        if self.offset_target is not None:
            if min(ix, iy, my) <= 0:
                return None
            offset = [f[4] / my * self.distance(ix, iy, my)]
        if self.family == "linear":
            return [self.model[o]["intercept_mm"] + self.model[o]["ix_mm_per_g_mm2"] * ix
                    + self.model[o]["iy_mm_per_g_mm2"] * iy + self.model[o]["my_mm_per_g_mm"] * my
                    for o in ("length", "width")] + offset
        if min(ix, iy, my) <= 0:
            return None
        out = []
        for o in ("length", "width"):
            p = self.model[o]
            out.append(math.exp(p["ln_intercept"] + p["ix_exponent"] * math.log(ix)
                                + p["iy_exponent"] * math.log(iy) + p["my_exponent"] * math.log(my)))
        return out + offset

    def cost(self, f):
        pred = self.predict(f)
        if pred is None:
            return math.inf, None
        e = sum((p - t) ** 2 for p, t in zip(pred, self.targets()))
        return self.w_shape * e + self.w_mass * f[0], pred


# ---------------------------------------------------------------- the MILP


class Reference:
    """The lightest design predicted exactly at the target, for a given I_x, by HiGHS."""

    def __init__(self, space):
        s = self.s = space
        n = len(s.pairs)
        self.n = n
        plate = s.plate()
        c = s.c
        # Per pair: a ball (minus its socket) and a carving per unit of beta.
        ball_col = np.zeros((n, 5))
        carve_col = np.zeros((n, 5))
        for p, cells in enumerate(s.pairs):
            for ctr in cells:
                ball_col[p] += s.ball(ctr) - s.props(disc_moments(ctr, s.socket_d / 2))
                lin = s.props(square_moments(ctr, c) )  # the whole cell: side c, beta = 1
                own = s.rho * s.t * c ** 4 / 12 * np.array([0, 1, 1, 0, 0])
                # beta * lin - beta * own  is the linear part; the own inertia
                # (beta^2) by its secant over [0, cap]: beta * cap * own.
                carve_col[p] += lin - own + s.cap_max * own
        # Cells that conflict, and the cap of a square next to a ball.
        r = s.socket_d / 2
        conflicts, self_conflict, cap_rows = set(), set(), {}
        cells = s.cells
        for a in cells:
            for b in cells:
                if a["id"] == b["id"]:
                    continue
                dx = b["center_mm"][0] - a["center_mm"][0]
                dy = b["center_mm"][1] - a["center_mm"][1]
                if abs(dx) > c + 1e-6 or abs(dy) > c + 1e-6:
                    continue
                pa, pb = a["pair"], b["pair"]
                if math.hypot(dx, dy) < s.socket_d + s.web - 1e-9:
                    if pa == pb:
                        self_conflict.add(pa)
                    else:
                        conflicts.add((min(pa, pb), max(pa, pb)))
                # Largest square side at cell a next to a socket at cell b.
                side = square_side_next_to(abs(dx), abs(dy), r + s.web)
                cap = min((side / c) ** 2, s.cap_max)
                if cap < s.cap_max:
                    key = (pa, pb)
                    cap_rows[key] = min(cap_rows.get(key, s.cap_max), cap)
        h = self.h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("mip_rel_gap", 1e-6)
        h.setOptionValue("time_limit", 60.0)
        inf = highspy.kHighsInf
        # Variables: b (0..n), z (n..2n), beta (2n..3n).
        lower = np.zeros(3 * n)
        upper = np.concatenate([np.array([0.0 if p in self_conflict else 1.0 for p in range(n)]), np.ones(n), np.full(n, s.cap_max)])
        cost = np.zeros(3 * n)
        cost[:n] = ball_col[:, 0]
        cost[2 * n:] = -carve_col[:, 0]
        h.addVars(3 * n, lower, upper)
        h.changeColsCost(3 * n, np.arange(3 * n, dtype=np.int32), cost)
        h.changeColsIntegrality(2 * n, np.arange(2 * n, dtype=np.int32),
                                np.array([highspy.HighsVarType.kInteger] * (2 * n)))
        rows = []  # (lower, upper, [(col, value)])
        for p, q in conflicts:
            rows.append((-inf, 1.0, [(p, 1.0), (q, 1.0)]))
        for p in range(n):
            rows.append((-inf, 1.0, [(p, 1.0), (n + p, 1.0)]))
            rows.append((-inf, 0.0, [(2 * n + p, 1.0), (n + p, -s.cap_max)]))
            rows.append((0.0, inf, [(2 * n + p, 1.0), (n + p, -s.beta_min)]))
        for (p, q), cap in cap_rows.items():
            rows.append((-inf, s.cap_max, [(2 * n + p, 1.0), (q, s.cap_max - cap)]))
        feature = lambda k: [(p, ball_col[p, k]) for p in range(n)] + [(2 * n + p, -carve_col[p, k]) for p in range(n)]
        rows.append((-inf, s.max_mass - MASS_MARGIN_G - plate[0], feature(0)))
        self.feature_rows = []
        self.features = (1, 2, 3) if s.offset_target is None else (1, 2, 3, 4)
        for k in self.features:
            self.feature_rows.append(len(rows))
            rows.append((0.0, 0.0, feature(k)))
        for lo, hi, entries in rows:
            idx = np.array([e[0] for e in entries], dtype=np.int32)
            val = np.array([e[1] for e in entries])
            h.addRow(lo, hi, len(idx), idx, val)
        self.plate = plate

    def lightest_at(self, ln_ix):
        """The lightest exact-target design with ln I_x = ln_ix: (mass, design) or None."""
        s = self.s
        m = s.model
        if s.family == "linear":
            # L and W are affine: for this I_x, (I_y, M_y) solve a 2 x 2 system.
            ix = math.exp(ln_ix)
            a = np.array([[m[o]["iy_mm_per_g_mm2"], m[o]["my_mm_per_g_mm"]] for o in ("length", "width")])
            b = [s.target[k] - m[o]["intercept_mm"] - m[o]["ix_mm_per_g_mm2"] * ix
                 for k, o in enumerate(("length", "width"))]
            iy, my = np.linalg.solve(a, b)
            return self.solve_at(self.with_offset([ix, iy, my]))
        bl = math.log(s.target[0]) - m["length"]["ln_intercept"] - m["length"]["ix_exponent"] * ln_ix
        bw = math.log(s.target[1]) - m["width"]["ln_intercept"] - m["width"]["ix_exponent"] * ln_ix
        a = np.array([[m["length"]["iy_exponent"], m["length"]["my_exponent"]],
                      [m["width"]["iy_exponent"], m["width"]["my_exponent"]]])
        ln_iy, ln_my = np.linalg.solve(a, [bl, bw])
        return self.solve_at(self.with_offset([math.exp(ln_ix), math.exp(ln_iy), math.exp(ln_my)]))

    def with_offset(self, want):
        """(I_x, I_y, M_y), and for an asymmetric target the M_x at which the
        offset is the target's; None where the offset is undefined."""
        s = self.s
        if s.offset_target is None:
            return want
        ix, iy, my = want
        if min(ix, iy, my) <= 0:
            return None
        return want + [s.offset_target * my / s.distance(ix, iy, my)]

    def solve_at(self, want):
        """The lightest design with (I_x, I_y, M_y[, M_x]) = want: (mass, design) or None."""
        s = self.s
        if want is None:
            return None
        for row, k, v in zip(self.feature_rows, self.features, want):
            rhs = v - self.plate[k]
            self.h.changeRowBounds(row, rhs, rhs)
        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        x = np.array(self.h.getSolution().col_value)
        n = self.n
        balls = [p for p in range(n) if x[p] > 0.5]
        beta = [0.0 if x[n + p] < 0.5 else min(max(x[2 * n + p], s.beta_min), s.cap_max) for p in range(n)]
        return self.evaluate(balls, beta)

    def evaluate(self, balls, beta):
        s = self.s
        holes, sockets, centers = [], [], []
        for p, cells in enumerate(s.pairs):
            for ctr in cells:
                if p in balls:
                    sockets.append((ctr, s.socket_d))
                    centers.append(ctr)
                elif beta[p] > 0:
                    holes.append((ctr, s.c * math.sqrt(beta[p])))
        f = s.of_cut(holes, sockets, centers)
        e, pred = s.cost(f)
        return {"mass_g": f[0], "E": e, "predicted": pred, "balls": sum(len(s.pairs[p]) for p in balls),
                "ball_pairs": balls, "beta": beta}

    def best(self, centers, span=0.5, scan=21, golden=14):
        """The best exact-target design: a scan of ln I_x over `span` around each
        of `centers`, then a golden-section search in the best bracket."""
        if self.s.offset_target is not None:
            # Each MILP of an asymmetric design has a variable per cell, not
            # per pair: a coarser scan, the golden section finishing it.
            scan = min(scan, 9)
        grid = np.unique(np.round(np.concatenate([np.linspace(c - span, c + span, scan) for c in centers]), 6))
        found, vals = [], []
        for u in grid:
            r = self.lightest_at(u)
            vals.append(r["E"] if r else math.inf)
            if r:
                found.append(r)
        if not found:
            return None
        i = int(np.argmin(vals))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        g = (math.sqrt(5) - 1) / 2
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        ra, rb = self.lightest_at(a), self.lightest_at(b)
        for _ in range(golden):
            found += [r for r in (ra, rb) if r]
            fa = ra["E"] if ra else math.inf
            fb = rb["E"] if rb else math.inf
            if fa <= fb:
                hi, b, rb = b, a, ra
                a = hi - g * (hi - lo)
                ra = self.lightest_at(a)
            else:
                lo, a, ra = a, b, rb
                b = lo + g * (hi - lo)
                rb = self.lightest_at(b)
        found += [r for r in (ra, rb) if r]
        return min(found, key=lambda r: r["E"])

    def best_near(self, centers):
        """The best design predicted exactly at the target or, when none is
        within the mass limit, at a target moved by up to REACH_TOLERANCE_MM
        (eight directions, four distances; the best cost of all)."""
        best = self.best(centers)
        if best is not None:
            return best
        t0 = self.s.target
        for radius in (0.25, 0.5, 0.75, REACH_TOLERANCE_MM):
            for k in range(8):
                ang = k * math.pi / 4
                self.s.target = (t0[0] + radius * math.cos(ang), t0[1] + radius * math.sin(ang))
                r = self.best(centers, scan=9)
                self.s.target = t0
                if r is not None:
                    # Costs against the user's target, not the moved one.
                    r = self.evaluate_again(r)
                    if best is None or r["E"] < best["E"]:
                        best = r
            if best is not None:
                return best
        return None

    def evaluate_again(self, r):
        return self.evaluate(r["ball_pairs"], r["beta"])


def square_side_next_to(dx, dy, need):
    """Largest square side at offset (dx, dy) from a socket centre leaving `need` mm to it."""
    # Distance from the socket centre to the square: sqrt(max(dx - s/2, 0)^2 + max(dy - s/2, 0)^2).
    lo, hi = 0.0, 2 * max(dx, dy)
    dist = lambda s: math.hypot(max(dx - s / 2, 0), max(dy - s / 2, 0))
    if dist(0) < need:
        return 0.0
    for _ in range(80):
        mid = (lo + hi) / 2
        if dist(mid) >= need:
            lo = mid
        else:
            hi = mid
    return lo


# ---------------------------------------------------------------- runs


def run_heft(binary, work, target, outline, extra):
    if "@" in target:
        target, offset = target.split("@")
        extra = ["--symmetry", "none", "--target-offset", offset, *extra]
    out = work / f"{outline}-{target}-{'-'.join(extra) or 'default'}"
    t = time.perf_counter()
    # The optimizer against the exact optimum of the same design space: the
    # structural limit (which caps the carving, a space of its own) is off.
    r = subprocess.run([binary, "design", "--target-size", target, "--outline", outline, "--out", str(out),
                        "--min-safety", "0", *extra],
                       capture_output=True, text=True)
    elapsed = time.perf_counter() - t
    if r.returncode != 0:
        sys.exit(f"heft design {target} {extra} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return json.loads((out / "design.json").read_text()), elapsed, r.stdout


def table_row(outline, target, ref, d, th, t_ref, reach):
    r = f"{ref['mass_g']:.2f} | {ref['E']:.4f} | {ref['balls']}" if ref else "none | - | -"
    return (f"| {outline} | {target} | {r} | {d[0]:.2f} | {d[1]:.4f} | {d[2]} | {d[3] * 1e3:.0f} | "
            f"{th[0]:.2f} | {th[1]:.4f} | {th[2]} | {th[3] * 1e3:.0f} | {t_ref:.1f} |")


def load_model(name):
    """A built-in model's family, parameters and offset output's parameters,
    read from its file in templates/models."""
    path = Path(__file__).resolve().parents[2] / "templates" / "models" / f"{name}-prior.json"
    m = json.loads(path.read_text())
    assert m["family"] in ("power", "linear"), m["family"]
    assert m["offset"]["family"] == "com-ratio", m["offset"]
    return m["family"], (m["parameters"], m["offset"]["parameters"])


def check_target(job):
    """Designs one target with heft (default and threshold rounding) and
    finds the reference optimum: the table's row and the checks, as
    (name, ok, detail), in order."""
    binary, work, target, model_name, family, model = job
    try:
        return target_checks(binary, work, target, model_name, family, model)
    except SystemExit as e:
        # A failed heft run: the pool passes an exception on, not an exit.
        raise RuntimeError(str(e)) from None


def target_checks(binary, work, target, model_name, family, model):
    """The body of check_target."""
    checks = []
    outline = "paper-frame"
    if ":" in target:
        outline, target = target.split(":")
    m = ["--model", model_name]
    default, t_default, _ = run_heft(binary, work, target, outline, m)
    threshold, t_threshold, _ = run_heft(binary, work, target, outline, m + ["--rounding", "threshold"])
    space = Space(default, model[0], family, model[1])
    f = space.of_design(default)
    mp = default["mass_properties"]
    heft_f = np.array([mp["mass_g"], mp["ix_g_mm2"], mp["iy_g_mm2"], mp["my_g_mm"], mp["mx_g_mm"]])
    # M_x of a symmetric design is float noise: it is compared to the scale of M_y.
    scale = np.abs(heft_f) if space.offset_target is not None else np.abs(heft_f[:4])
    f_cmp = f if space.offset_target is not None else f[:4]
    h_cmp = heft_f if space.offset_target is not None else heft_f[:4]
    rel = np.max(np.abs(f_cmp - h_cmp) / scale)
    checks.append((f"{outline} {target}: the mass properties rebuilt here match heft's", rel < 1e-9, f"{rel:.1e}"))
    e_default, _ = space.cost(f)
    e_threshold, _ = space.cost(space.of_design(threshold))
    t = time.perf_counter()
    centers = [math.log(f[1]), math.log(space.of_design(threshold)[1])]
    ref = Reference(space).best_near(centers)
    t_ref = time.perf_counter() - t
    reach = default["result"]["reachable"]["reachable"]
    row = (outline, target, ref, (f[0], e_default, len(default["cut"]["balls"]), t_default),
           (threshold["mass_properties"]["mass_g"], e_threshold, len(threshold["cut"]["balls"]), t_threshold), t_ref, reach)
    off = None if ref is None else max(abs(p - t) for p, t in zip(ref["predicted"], space.targets()))
    if ref is None or off > REACH_TOLERANCE_MM:
        checks.append((f"{outline} {target}: no design within {REACH_TOLERANCE_MM} mm found, heft says unreachable", not reach,
                       "the reference found none" if ref is None else f"reference off by {off:.2f} mm"))
        return row, checks
    checks.append((f"{outline} {target}: heft says reachable, as the reference", reach,
                   f"reference {ref['mass_g']:.2f} g off by {ref['predicted'][0] - space.target[0]:+.3f} / {ref['predicted'][1] - space.target[1]:+.3f} mm"))
    checks.append((f"{outline} {target}: the default rounding is within {MASS_TOLERANCE_G} g of the optimum's mass",
                   f[0] <= ref["mass_g"] + MASS_TOLERANCE_G, f"heft {f[0]:.2f} g, reference {ref['mass_g']:.2f} g"))
    checks.append((f"{outline} {target}: the default rounding is within {E_TOLERANCE:.1%} of the optimum's E",
                   e_default <= ref["E"] * (1 + E_TOLERANCE), f"heft {e_default:.4f}, reference {ref['E']:.4f}"))
    return row, checks


def main():
    args = sys.argv[1:]
    table = "--table" in args
    args = [a for a in args if a != "--table"]
    step = None
    if "--grid" in args:
        i = args.index("--grid")
        step = float(args[i + 1])
        args = args[:i] + args[i + 2:]
    model_name = "true-size"
    if "--model" in args:
        i = args.index("--model")
        model_name = args[i + 1]
        args = args[:i] + args[i + 2:]
    binary, work = args[0], Path(args[1])
    work = work / model_name
    work.mkdir(parents=True, exist_ok=True)
    targets = args[2:] or DEFAULT_TARGETS
    if step:
        targets = []
        for outline in ("paper-frame", "paper-sample"):
            probe, _, _ = run_heft(binary, work, "300x160", outline, ["--model", model_name])
            r = probe["result"]["reachable"]
            for length in np.arange(math.ceil(r["length_mm"][0] / step) * step, r["length_mm"][1], step):
                for width in np.arange(math.ceil(r["width_mm"][0] / step) * step, r["width_mm"][1], step):
                    targets.append(f"{outline}:{length:g}x{width:g}")
    family, model = load_model(model_name)
    jobs = [(binary, work, target, model_name, family, model) for target in targets]
    if table:
        # The benchmark table times each design: one target at a time.
        done = []
        for job in jobs:
            done.append(check_target(job))
            print("row " + table_row(*done[-1][0]), flush=True)
    else:
        # Each target's designs and MILPs are independent: two at a time
        # (the machine's two cores), their checks printed in target order.
        with multiprocessing.Pool(2) as pool:
            done = pool.map(check_target, jobs)
    rows = []
    for row, checks in done:
        rows.append(row)
        for c in checks:
            check(*c)
    if table:
        print()
        print("| outline | target | reference m (g) | E | balls | default m (g) | E | balls | ms | threshold m (g) | E | balls | ms | reference s |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for row in rows:
            print(table_row(*row))
    passed = sum(RESULTS)
    print(f"optimum: {passed} passed, {len(RESULTS) - passed} failed")
    sys.exit(0 if passed == len(RESULTS) else 1)


if __name__ == "__main__":
    main()
