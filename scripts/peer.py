#!/usr/bin/env python3
"""heft's pipeline written with the Python stack a maker would reach for, as
the peer `scripts/bench` times heft against: a controller for a target
perceived size on a built-in outline, designed and written as DXF, SVG, STL,
3MF and PDF.

The same stages as `heft design --formats dxf,svg,stl,3mf,pdf` (Fujinawa et
al. 2017, Sec. 5.5; the method of ../shared/paper.md):

- the grid: 10 mm cells inside the outline inset by the margin (shapely,
  round joins), none over the handle, mirrored pairs, the phase of the grid
  that fits most cells;
- weight placement: per pair a density ratio between fully carved and a
  ball, the design cost of the power prior under the mass limit and the
  rows that keep neighbouring sockets apart: the mass properties are four
  linear functions of the ratios, so Levenberg-Marquardt on the residuals'
  Gauss-Newton model, one sparse convex QP per step by HiGHS (highspy);
  rounded at 0.5 and improved by single flips;
- inner carving: per pair the carved fraction of its cells, capped beside
  sockets by the minimum web (L-BFGS-B on the bounds; SLSQP with the mass
  row when that optimum is over the limit);
- flip refinement: the twelve flips the linearized cost ranks best, each
  carved again from the current carving, the best kept;
- the reachable region: the perceived (length, width) support points along
  eight directions over the convex relaxation (per pair carved, ball or
  solid) by the conditional gradient, every LP one HiGHS model whose costs
  change, each solve starting from the last basis;
- the files: DXF by ezdxf (R2000, one layer per operation), SVG as text, STL
  and 3MF by trimesh (the outline minus the squares and 48-segment sockets,
  extruded), the assembly sheet by reportlab (an overview and 1:1 tiles).

Reads heft's own inputs (templates/outlines, templates/materials.toml and weights.toml,
templates/models/*-prior.json), so both tools design the same part: under
heft's default model (paper-consistent, linear) unless --model true-size
(the power prior) is given.

    python3 scripts/peer.py --target-size 300x160 --outline paper-frame --out DIR [--model NAME] [--json]

With --json it prints its stage times (ms) and the design's numbers as one
JSON object.
"""

import argparse
import json
import math
import os
import pathlib
import sys
import time
import tomllib

T0 = time.perf_counter()

import numpy as np  # noqa: E402
import shapely  # noqa: E402
from shapely.geometry import Polygon, box  # noqa: E402
import scipy.sparse  # noqa: E402
from scipy.optimize import minimize, minimize_scalar  # noqa: E402
import highspy  # noqa: E402
import ezdxf  # noqa: E402
import trimesh  # noqa: E402
from reportlab.lib.pagesizes import A4  # noqa: E402
from reportlab.lib.units import mm as MM  # noqa: E402
from reportlab.pdfgen import canvas  # noqa: E402

IMPORTED = time.perf_counter()
ROOT = pathlib.Path(__file__).resolve().parent.parent

CELL, MARGIN, MAX_CARVE, MIN_WEB, MIN_FEATURE = 10.0, 5.0, 0.81, 1.0, 2.0
MAX_MASS, W_SHAPE, W_MASS = 150.0, 1.0, 0.02
# SLSQP stops when the cost changes by less than this (scipy: 1e-6).
FTOL = 1e-8
SOCKET_SEGMENTS = 48


MODELS = ("paper-consistent", "true-size")


def load(outline_name, model_name="paper-consistent", material_name="mdf-5.5", weight_name="lead-9"):
    o = json.loads((ROOT / "templates" / "outlines" / f"{outline_name}.json").read_text())
    cat = tomllib.loads((ROOT / "templates" / "materials.toml").read_text())
    cat["weight"] = tomllib.loads((ROOT / "templates" / "weights.toml").read_text())["weight"]
    mat = next(m for m in cat["material"] if m["name"] == material_name)
    wt = next(w for w in cat["weight"] if w["name"] == weight_name)
    model = json.loads((ROOT / "templates" / "models" / f"{model_name}-prior.json").read_text())
    return o, mat, wt, model


class Linear:
    """The linear model: f = intercept + a Ix + b Iy + c My, per output."""

    def __init__(self, p):
        self.k = [np.array([p[o]["intercept_mm"], p[o]["ix_mm_per_g_mm2"], p[o]["iy_mm_per_g_mm2"],
                            p[o]["my_mm_per_g_mm"]]) for o in ("length", "width")]

    def predict(self, P):
        """(L, W) and their gradients with respect to P = [m, Ix, Iy, My]."""
        out, grads = [], []
        for k in self.k:
            out.append(float(k[0] + k[1:] @ P[1:4]))
            grads.append(np.concatenate([[0.0], k[1:]]))
        return out, grads


class Power:
    """The power prior: ln f = c + a ln Ix + b ln Iy + c ln My, per output."""

    def __init__(self, p):
        self.k = [np.array([p[o]["ln_intercept"], p[o]["ix_exponent"], p[o]["iy_exponent"],
                            p[o]["my_exponent"]]) for o in ("length", "width")]

    def predict(self, P):
        """(L, W) and their gradients with respect to P = [m, Ix, Iy, My]."""
        lf = np.log(P[1:4])
        out, grads = [], []
        for k in self.k:
            f = math.exp(k[0] + k[1:] @ lf)
            out.append(f)
            grads.append(np.concatenate([[0.0], f * k[1:] / P[1:4]]))
        return out, grads


def cost_and_grad(model, P, target):
    (L, W), (gL, gW) = model.predict(P)
    e = W_SHAPE * ((L - target[0]) ** 2 + (W - target[1]) ** 2) + W_MASS * P[0]
    g = 2 * W_SHAPE * ((L - target[0]) * gL + (W - target[1]) * gW)
    g[0] += W_MASS
    return e, g, (L, W)


def polygon_moments(ring):
    """[A, ∫y, ∫x², ∫y²] of a simple polygon (shoelace)."""
    x, y = np.asarray(ring, float).T
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    a = c.sum() / 2
    sy = ((y + y1) * c).sum() / 6
    sxx = ((x * x + x * x1 + x1 * x1) * c).sum() / 12
    syy = ((y * y + y * y1 + y1 * y1) * c).sum() / 12
    s = 1.0 if a > 0 else -1.0
    return np.array([a, sy, sxx, syy]) * s


def prism(mom, t, rho):
    """Mass properties [m, Ix, Iy, My] of area moments [A, ∫y, ∫x², ∫y²] as a prism."""
    a, sy, sxx, syy = mom
    k = rho * t
    return np.array([k * a, k * (syy + a * t * t / 12), k * (sxx + a * t * t / 12), k * sy])


def square_moments(cx, cy, s):
    a = s * s
    return np.array([a, a * cy, a * (cx * cx + s * s / 12), a * (cy * cy + s * s / 12)])


def disk_moments(cx, cy, r):
    a = math.pi * r * r
    return np.array([a, a * cy, a * (cx * cx + r * r / 4), a * (cy * cy + r * r / 4)])


def grid(outline):
    ring = outline["outline"]
    hw, hl = outline["handle"]["width_mm"] / 2, outline["handle"]["length_mm"] / 2
    region = Polygon(ring).buffer(-MARGIN, join_style="round")
    region = region.difference(box(-hw - MARGIN, -hl - MARGIN, hw + MARGIN, hl + MARGIN))
    shapely.prepare(region)
    x0, y0, x1, y1 = region.bounds
    best = None
    for px in (0.0, CELL / 2):
        for py in np.arange(0.0, CELL, 1.0):
            nx = int(math.ceil(max(abs(x0), abs(x1)) / CELL)) + 1
            xs = np.arange(-nx, nx + 1) * CELL + px
            ys = np.arange(math.floor((y0 - py) / CELL), math.ceil((y1 - py) / CELL) + 1) * CELL + py
            cx, cy = (a.ravel() for a in np.meshgrid(xs, ys))
            cells = shapely.box(cx - CELL / 2, cy - CELL / 2, cx + CELL / 2, cy + CELL / 2)
            keep = shapely.contains(region, cells)
            if best is None or keep.sum() > best[0]:
                best = (int(keep.sum()), cx[keep], cy[keep])
    _, cx, cy = best
    # Mirrored pairs: a cell at x > 0 with its mirror, a cell on the axis alone.
    index = {(round(x, 6), round(y, 6)): i for i, (x, y) in enumerate(zip(cx, cy))}
    pairs = []
    for i, (x, y) in enumerate(zip(cx, cy)):
        if x > 1e-9:
            pairs.append([i, index[(round(-x, 6), round(y, 6))]])
        elif abs(x) <= 1e-9:
            pairs.append([i])
    return np.column_stack([cx, cy]), pairs


def neighbours(centers, pairs):
    """Pairs of pairs whose cells are orthogonal neighbours (their sockets
    would leave a web under the minimum) and each pair's neighbouring pairs."""
    pair_of = {}
    for p, cells in enumerate(pairs):
        for c in cells:
            pair_of[c] = p
    index = {(round(x, 6), round(y, 6)): i for i, (x, y) in enumerate(centers)}
    near = [set() for _ in pairs]
    for i, (x, y) in enumerate(centers):
        for dx, dy in ((CELL, 0), (-CELL, 0), (0, CELL), (0, -CELL)):
            j = index.get((round(x + dx, 6), round(y + dy, 6)))
            if j is not None and pair_of[j] != pair_of[i]:
                near[pair_of[i]].add(pair_of[j])
    edges = sorted({(min(p, q), max(p, q)) for p in range(len(pairs)) for q in near[p]})
    return edges, near


def quiet_highs():
    """A HiGHS instance that prints nothing (its banner, printed on stdout
    when one is made, kept off the JSON)."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)
    return h


def placement(model, base, cols, edges, target):
    """The relaxed weight placement: min w_S |(L, W) - target|^2 + w_m m over
    a in [0, 1]^n, the mass row and the neighbour rows, where the mass
    properties are P = base + cols^T a (4 numbers). Levenberg-Marquardt on
    the Gauss-Newton model of the residuals, each step one convex QP by
    HiGHS over (a, u) with u = G (a - a_k) the residuals' change, so the
    Hessian is diagonal and the rows stay sparse."""
    n = cols.shape[0]
    m_edges = len(edges)
    # Rows: the neighbour pairs, the mass, then the two rows of u.
    a_rows = np.concatenate([np.repeat(np.arange(m_edges), 2), np.full(n, m_edges)])
    a_cols = np.concatenate([np.array(edges, int).ravel(), np.arange(n)])
    a_vals = np.concatenate([np.ones(2 * m_edges), cols[:, 0]])
    n_rows = m_edges + 3
    h = quiet_highs()
    inf = highspy.kHighsInf

    def solve(a_k, r, G, mu):
        # Column-wise matrix: a's columns hold their edge, mass and u rows.
        rr = np.concatenate([a_rows, np.full(n, m_edges + 1), np.full(n, m_edges + 2), [m_edges + 1, m_edges + 2]])
        cc = np.concatenate([a_cols, np.arange(n), np.arange(n), [n, n + 1]])
        vv = np.concatenate([a_vals, -G[0], -G[1], [1.0, 1.0]])
        order = np.lexsort((rr, cc))
        rr, cc, vv = rr[order], cc[order], vv[order]
        # HiGHS takes each column's start, not the end's.
        start = np.searchsorted(cc, np.arange(n + 2)).astype(np.int32)
        cost = np.concatenate([W_MASS * cols[:, 0] - mu * a_k, 2 * W_SHAPE * r])
        lower = np.concatenate([np.zeros(n), [-inf, -inf]])
        upper = np.concatenate([np.ones(n), [inf, inf]])
        rhs = -G @ a_k
        row_lo = np.concatenate([np.full(m_edges, -inf), [-inf], rhs])
        row_hi = np.concatenate([np.ones(m_edges), [MAX_MASS - base[0]], rhs])
        q_start = np.arange(n + 2, dtype=np.int32)
        q_index = np.arange(n + 2, dtype=np.int32)
        q_value = np.concatenate([np.full(n, mu), [2 * W_SHAPE, 2 * W_SHAPE]])
        h.clearModel()
        status = h.passModel(n + 2, n_rows, len(vv), n + 2, 1, 1, 1, 0.0, cost, lower, upper, row_lo, row_hi,
                    start, rr.astype(np.int32), vv, q_start, q_index, q_value, np.zeros(n + 2, np.int32))
        if status != highspy.HighsStatus.kOk or h.run() != highspy.HighsStatus.kOk:
            raise SystemExit(f"peer: HiGHS refused the placement QP ({h.getModelStatus()})")
        return np.asarray(h.getSolution().col_value)[:n]

    def residuals(a):
        (L, W), (gL, gW) = model.predict(base + a @ cols)
        r = np.array([L - target[0], W - target[1]])
        f = W_SHAPE * (r @ r) + W_MASS * (base + a @ cols)[0]
        return f, r, np.vstack([cols @ gL, cols @ gW])

    a = np.zeros(n)
    f, r, G = residuals(a)
    mu = 1e-3 * W_SHAPE * float((G * G).sum(axis=0).max())
    for _ in range(100):
        cand = np.clip(solve(a, r, G, mu), 0.0, 1.0)
        d = cand - a
        predicted = W_SHAPE * (2 * r @ (G @ d) + (G @ d) @ (G @ d)) + W_MASS * cols[:, 0] @ d
        f2, r2, G2 = residuals(cand)
        if f2 < f and predicted < 0 and (f2 - f) / predicted > 0.25:
            done = f - f2 <= 1e-10 * (1 + f)
            a, f, r, G = cand, f2, r2, G2
            mu /= 3
            if done:
                break
        else:
            mu *= 4
            if np.abs(d).max() < 1e-9:
                break
    return a


def design(target, outline, mat, wt, model_file):
    times = {}
    t = time.perf_counter()
    families = {"linear": Linear, "power": Power}
    model = families[model_file["family"]](model_file["parameters"])
    th, rho = mat["thickness_mm"], mat["density_g_per_cm3"] / 1000.0
    r_ball = wt["diameter_mm"] / 2
    m_ball = wt["density_g_per_cm3"] / 1000.0 * 4 / 3 * math.pi * r_ball ** 3
    r_socket = (wt["diameter_mm"] + mat["socket_clearance_mm"]) / 2
    centers, pairs = grid(outline)
    edges, near = neighbours(centers, pairs)
    n = len(pairs)
    plate = prism(polygon_moments(outline["outline"]), th, rho)
    full_side = CELL * math.sqrt(MAX_CARVE)
    # A carving beside a socket keeps the minimum web to it.
    capped_side = min(full_side, 2 * (CELL - r_socket - MIN_WEB))
    capped_ratio = (capped_side / CELL) ** 2

    # Per pair, the mass properties a carving of ratio β removes:
    # β R1 + β² R2 (the square's area c² β and its own s⁴/12 term).
    def removal(p):
        r1, r2 = np.zeros(4), np.zeros(4)
        for c in pairs[p]:
            x, y = centers[c]
            a = CELL * CELL
            r1 += prism(np.array([a, a * y, a * x * x, a * y * y]), th, rho)
            r2 += prism(np.array([0.0, 0.0, a * a / 12, a * a / 12]), th, rho)
        return r1, r2

    def ball(p):
        out = np.zeros(4)
        for c in pairs[p]:
            x, y = centers[c]
            out += -prism(disk_moments(x, y, r_socket), th, rho)
            out += m_ball * np.array([1.0, y * y + 0.4 * r_ball ** 2, x * x + 0.4 * r_ball ** 2, y])
        return out

    R = [removal(p) for p in range(n)]
    R1 = np.array([r[0] for r in R])
    R2 = np.array([r[1] for r in R])
    balls = np.array([ball(p) for p in range(n)])
    carved_full = -(MAX_CARVE * R1 + MAX_CARVE ** 2 * R2)
    times["grid + cell states"] = time.perf_counter() - t

    # Weight placement: P(α) = plate + Σ carved + Σ α (ball − carved).
    t = time.perf_counter()
    base = plate + carved_full.sum(0)
    cols = balls - carved_full
    A = np.zeros((len(edges), n))
    for r, (p, q) in enumerate(edges):
        A[r, p] = A[r, q] = 1.0

    alpha = placement(model, base, cols, edges, target)
    times["weight placement"] = time.perf_counter() - t

    def layout_props(has_ball, beta):
        b = np.where(has_ball, 0.0, beta)
        return plate + has_ball @ balls - (b @ R1 + (b * b) @ R2)

    near_matrix = np.zeros((n, n), bool)
    for p, q in edges:
        near_matrix[p, q] = near_matrix[q, p] = True

    def caps(has_ball):
        beside = near_matrix[:, has_ball].any(axis=1)
        return np.where(has_ball, 0.0, np.where(beside, capped_ratio, MAX_CARVE))

    def cost_of(has_ball):
        return cost_and_grad(model, layout_props(has_ball, caps(has_ball)), target)[0]

    edge_p = np.array([p for p, _ in edges], int)
    edge_q = np.array([q for _, q in edges], int)

    def conflict_free(has_ball):
        return not (has_ball[edge_p] & has_ball[edge_q]).any()

    def feasible(has_ball):
        return conflict_free(has_ball) and layout_props(has_ball, caps(has_ball))[0] <= MAX_MASS

    # Rounding at 0.5, conflicts and the mass limit kept, then single flips.
    has = alpha >= 0.5
    for p, q in edges:
        if has[p] and has[q]:
            has[p if alpha[p] < alpha[q] else q] = False
    while not feasible(has) and has.any():
        has[np.argmin(np.where(has, alpha, np.inf))] = False
    cur = cost_of(has)
    for _ in range(3):
        improved = False
        for p in range(n):
            trial = has.copy()
            trial[p] = not trial[p]
            if feasible(trial):
                c = cost_of(trial)
                if c < cur:
                    has, cur, improved = trial, c, True
        if not improved:
            break

    # Inner carving of the pairs without balls.
    def carve(has_ball, start=None):
        """The carving of the pairs without balls, from `start` (each pair's
        fraction; default every one at its cap)."""
        cap = caps(has_ball)
        solid = plate + has_ball @ balls
        free = np.flatnonzero(cap > 0)
        r1, r2 = R1[free], R2[free]

        def props(b):
            return solid - (b @ r1 + (b * b) @ r2), -(r1 + 2 * b[:, None] * r2)

        def f(b):
            P, J = props(b)
            e, g, _ = cost_and_grad(model, P, target)
            return e, J @ g

        # From every free pair carved to its cap, by L-BFGS-B on the bounds
        # alone; SLSQP with the mass row when that optimum is over the limit.
        x0 = cap[free] if start is None else np.clip(start, 0.0, cap)[free]
        bounds = list(zip(np.zeros(len(free)), cap[free]))
        r = minimize(f, x0, jac=True, method="L-BFGS-B", bounds=bounds,
                     options={"maxiter": 500, "ftol": FTOL * 1e-2, "gtol": 1e-9})
        if props(r.x)[0][0] > MAX_MASS:
            c2 = [{"type": "ineq", "fun": lambda b: MAX_MASS - props(b)[0][0],
                   "jac": lambda b: -props(b)[1][:, 0]}]
            r = minimize(f, x0, jac=True, method="SLSQP", bounds=bounds, constraints=c2,
                         options={"maxiter": 200, "ftol": FTOL})
        beta = np.zeros(n)
        # A carving narrower than the smallest feature stays solid.
        beta[free] = np.where(CELL * np.sqrt(np.maximum(r.x, 0)) >= MIN_FEATURE, r.x, 0.0)
        return beta, cost_and_grad(model, layout_props(has_ball, beta), target)[0]

    t = time.perf_counter()
    beta, cur = carve(has)
    times["inner carving"] = time.perf_counter() - t

    # Flip refinement: the twelve flips with the best linearized change.
    t = time.perf_counter()
    P = layout_props(has, beta)
    _, g, _ = cost_and_grad(model, P, target)
    gains = []
    for p in range(n):
        trial = has.copy()
        trial[p] = not trial[p]
        if conflict_free(trial):
            # A ball removed leaves its pair fully carved.
            b = beta.copy()
            b[p] = 0.0 if trial[p] else caps(trial)[p]
            gains.append((g @ (layout_props(trial, b) - P), p))
    for _, p in sorted(gains)[:12]:
        trial = has.copy()
        trial[p] = not trial[p]
        if layout_props(trial, caps(trial))[0] > MAX_MASS:
            continue
        # From the current carving: a pair that loses its ball starts at its cap.
        start = beta.copy()
        start[p] = 0.0 if trial[p] else caps(trial)[p]
        b2, c2 = carve(trial, start)
        if c2 < cur:
            has, beta, cur = trial, b2, c2
    times["flip refinement"] = time.perf_counter() - t

    # The reachable region over the relaxation: per pair a (ball) and s (solid).
    t = time.perf_counter()
    solid_cols = -carved_full
    C = np.vstack([cols, solid_cols])  # 2n × 4
    rows = [np.concatenate([np.eye(n), np.eye(n)], axis=1)]
    if edges:
        rows.append(np.concatenate([A, np.zeros_like(A)], axis=1))
    rows.append(C[:, 0][None, :])
    A_ub = np.vstack(rows)
    b_ub = np.concatenate([np.ones(n), np.ones(len(edges)), [MAX_MASS - base[0]]])
    region = []
    z = np.zeros(2 * n)
    # One LP, its costs changed for each solve: HiGHS starts from the last basis.
    lp = quiet_highs()
    inf = highspy.kHighsInf
    csc = scipy.sparse.csc_matrix(A_ub)
    lp.passModel(2 * n, A_ub.shape[0], csc.nnz, 1, 1, 0.0, np.zeros(2 * n), np.zeros(2 * n),
                 np.ones(2 * n), np.full(A_ub.shape[0], -inf), b_ub, csc.indptr[:-1].astype(np.int32),
                 csc.indices.astype(np.int32), csc.data, np.zeros(2 * n, np.int32))
    every = np.arange(2 * n, dtype=np.int32)
    for k in range(8):
        ang = 2 * math.pi * k / 8
        d = np.array([math.cos(ang), math.sin(ang)])

        def neg(zz):
            (L, W), (gL, gW) = model.predict(base + zz @ C)
            return -(d[0] * L + d[1] * W), -(d[0] * gL + d[1] * gW)

        for _ in range(30):
            v, g = neg(z)
            lp.changeColsCost(2 * n, every, C @ g)
            if lp.run() != highspy.HighsStatus.kOk:
                raise SystemExit(f"peer: HiGHS failed on the reachable region's LP ({lp.getModelStatus()})")
            s = np.asarray(lp.getSolution().col_value)
            if (C @ g) @ (z - s) <= 1e-7 * (1 + abs(v)):
                break
            ls = minimize_scalar(lambda tt: neg(z + tt * (s - z))[0], bounds=(0, 1), method="bounded",
                                 options={"xatol": 1e-9})
            z = z + ls.x * (s - z)
        (L, W), _ = model.predict(base + z @ C)
        region.append((L, W))
    times["reachable ranges"] = time.perf_counter() - t
    P = layout_props(has, beta)
    (L, W), _ = model.predict(P)
    return {"centers": centers, "pairs": pairs, "has": has, "beta": beta, "P": P,
            "predicted": (L, W), "region": region, "times": times, "r_socket": r_socket,
            "thickness": th}


def part_geometry(d, outline):
    holes, sockets = [], []
    for p, cells in enumerate(d["pairs"]):
        for c in cells:
            x, y = d["centers"][c]
            if d["has"][p]:
                sockets.append((x, y))
            elif d["beta"][p] > 0:
                holes.append((x, y, CELL * math.sqrt(d["beta"][p])))
    return holes, sockets


def write_dxf(path, outline, holes, sockets, r):
    doc = ezdxf.new("R2000", setup=False)
    doc.units = ezdxf.units.MM
    for name, colour in (("MARK", 7), ("CUT_INNER", 5), ("CUT_OUTER", 1)):
        doc.layers.add(name, color=colour)
    msp = doc.modelspace()
    for i, (x, y) in enumerate(sockets):
        msp.add_text(str(i + 1), height=2.0, dxfattribs={"layer": "MARK"}).set_placement((x + r + 0.6, y))
    for x, y, s in holes:
        h = s / 2
        msp.add_lwpolyline([(x - h, y - h), (x + h, y - h), (x + h, y + h), (x - h, y + h)], close=True,
                           dxfattribs={"layer": "CUT_INNER"})
    for x, y in sockets:
        msp.add_circle((x, y), r, dxfattribs={"layer": "CUT_INNER"})
    msp.add_lwpolyline(outline["outline"], close=True, dxfattribs={"layer": "CUT_OUTER"})
    doc.saveas(path)


def write_svg(path, outline, holes, sockets, r):
    xs = [p[0] for p in outline["outline"]]
    ys = [p[1] for p in outline["outline"]]
    x0, x1, y0, y1 = min(xs) - 5, max(xs) + 5, min(ys) - 5, max(ys) + 5
    w, h = x1 - x0, y1 - y0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.3f}mm" height="{h:.3f}mm" '
           f'viewBox="{x0:.3f} {-y1:.3f} {w:.3f} {h:.3f}">',
           '<g id="MARK" fill="none" stroke="#000000" stroke-width="0.1">']
    for i, (x, y) in enumerate(sockets):
        out.append(f'<text x="{x + r + 0.6:.3f}" y="{-y:.3f}" font-size="2">{i + 1}</text>')
    out.append('</g><g id="CUT_INNER" fill="none" stroke="#0000ff" stroke-width="0.1">')
    for x, y, s in holes:
        out.append(f'<rect x="{x - s / 2:.3f}" y="{-y - s / 2:.3f}" width="{s:.3f}" height="{s:.3f}"/>')
    for x, y in sockets:
        out.append(f'<circle cx="{x:.3f}" cy="{-y:.3f}" r="{r:.3f}"/>')
    pts = " ".join(f"{x:.3f},{-y:.3f}" for x, y in outline["outline"])
    out.append(f'</g><g id="CUT_OUTER" fill="none" stroke="#ff0000" stroke-width="0.1"><polygon points="{pts}"/></g></svg>')
    pathlib.Path(path).write_text("\n".join(out) + "\n")


def plate_mesh(outline, holes, sockets, r, t):
    interiors = [[(x - s / 2, y - s / 2), (x + s / 2, y - s / 2), (x + s / 2, y + s / 2), (x - s / 2, y + s / 2)]
                 for x, y, s in holes]
    ang = np.linspace(0, 2 * math.pi, SOCKET_SEGMENTS, endpoint=False)
    interiors += [list(zip(x + r * np.cos(ang), y + r * np.sin(ang))) for x, y in sockets]
    mesh = trimesh.creation.extrude_polygon(Polygon(outline["outline"], interiors), height=t)
    mesh.apply_translation([0, 0, -t / 2])
    return mesh


def write_pdf(path, outline, holes, sockets, r, d):
    c = canvas.Canvas(str(path), pagesize=A4)
    pw, ph = A4
    xs = [p[0] for p in outline["outline"]]
    ys = [p[1] for p in outline["outline"]]
    bx0, bx1, by0, by1 = min(xs), max(xs), min(ys), max(ys)

    def draw(scale, ox, oy):
        def tr(x, y):
            return ox + (x - bx0) * scale, oy + (y - by0) * scale
        p = c.beginPath()
        p.moveTo(*tr(*outline["outline"][0]))
        for q in outline["outline"][1:]:
            p.lineTo(*tr(*q))
        p.close()
        c.setStrokeColorRGB(1, 0, 0)
        c.drawPath(p)
        c.setStrokeColorRGB(0, 0, 1)
        for x, y, s in holes:
            x0, y0 = tr(x - s / 2, y - s / 2)
            c.rect(x0, y0, s * scale, s * scale)
        c.setStrokeColorRGB(0, 0, 0)
        for i, (x, y) in enumerate(sockets):
            cx, cy = tr(x, y)
            c.circle(cx, cy, r * scale)
            c.setFont("Helvetica", 6)
            c.drawString(cx + r * scale + 1, cy, str(i + 1))

    L, W = d["predicted"]
    c.setFont("Helvetica-Bold", 14)
    c.drawString(15 * MM, ph - 15 * MM, f"Assembly: {outline['name']}, {len(sockets)} balls")
    c.setFont("Helvetica", 9)
    for k, line in enumerate([f"Feels {L:.1f} x {W:.1f} mm; {d['P'][0]:.1f} g.",
                              "1. Cut the plate: inner cuts (blue) first, then the outline (red).",
                              "2. Press a ball into each numbered socket and glue it."]):
        c.drawString(15 * MM, ph - (24 + 5 * k) * MM, line)
    scale = min((pw - 30 * MM) / (bx1 - bx0), (ph - 60 * MM) / (by1 - by0))
    draw(scale, 15 * MM, 15 * MM)
    c.showPage()
    # 1:1 tiles over the part, those with part on them.
    tw, th_ = (pw / MM - 20), (ph / MM - 30)
    part = Polygon(outline["outline"])
    for ty in np.arange(by0, by1, th_):
        for tx in np.arange(bx0, bx1, tw):
            if not part.intersects(box(tx, ty, tx + tw, ty + th_)):
                continue
            c.setFont("Helvetica", 8)
            c.drawString(10 * MM, ph - 8 * MM, f"Tile at x {tx:.0f}, y {ty:.0f} mm, scale 1:1")
            c.saveState()
            p = c.beginPath()
            p.rect(10 * MM, 10 * MM, tw * MM, th_ * MM)
            c.clipPath(p, stroke=1, fill=0)
            draw(MM, 10 * MM - (tx - bx0) * MM, 10 * MM - (ty - by0) * MM)
            c.restoreState()
            c.showPage()
    c.save()


def atomic(path, write):
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    tmp.replace(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--target-size", required=True)
    ap.add_argument("--outline", default="paper-frame")
    ap.add_argument("--out", required=True)
    ap.add_argument("--model", default=MODELS[0], choices=MODELS)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    target = tuple(float(v) for v in a.target_size.lower().split("x"))
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    outline, mat, wt, model = load(a.outline, a.model)
    d = design(target, outline, mat, wt, model)
    holes, sockets = part_geometry(d, outline)
    r, t = d["r_socket"], d["thickness"]
    times = d["times"]
    for name, write in (
        ("dxf", lambda p: write_dxf(p, outline, holes, sockets, r)),
        ("svg", lambda p: write_svg(p, outline, holes, sockets, r)),
        ("stl", lambda p: plate_mesh(outline, holes, sockets, r, t).export(p, file_type="stl")),
        ("3mf", lambda p: plate_mesh(outline, holes, sockets, r, t).export(p, file_type="3mf")),
        ("pdf", lambda p: write_pdf(p, outline, holes, sockets, r, d)),
    ):
        t0 = time.perf_counter()
        target_file = out / ("assembly.pdf" if name == "pdf" else f"controller.{name}")
        atomic(target_file, write)
        times[f"export {name}"] = time.perf_counter() - t0
    L, W = d["predicted"]
    record = {"target_mm": list(target), "predicted_mm": [L, W], "mass_g": float(d["P"][0]),
              "balls": len(sockets), "holes": len(holes), "cells": int(len(d["centers"])),
              "region_mm": [list(p) for p in d["region"]]}
    atomic(out / "design.json", lambda p: p.write_text(json.dumps(record, indent=1) + "\n"))
    total = time.perf_counter() - T0
    if a.json:
        print(json.dumps({"imports_ms": (IMPORTED - T0) * 1e3, "total_ms": total * 1e3,
                          "stages_ms": {k: v * 1e3 for k, v in times.items()}, **record}))
    else:
        print(f"peer: {a.outline} for {target[0]:g} x {target[1]:g} mm: feels {L:.1f} x {W:.1f} mm, "
              f"{d['P'][0]:.1f} g, {len(sockets)} balls, {len(holes)} squares; {total * 1e3:.0f} ms")


if __name__ == "__main__":
    sys.exit(main())
