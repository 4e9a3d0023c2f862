"""numpy and scikit-learn as oracles for `heft fit`.

Makes a kit with synthetic responses, fits the linear, quadratic and GPR
families with heft, and checks them against independent implementations:
predictions of the fitted linear and quadratic models (evaluated here from
the documented model JSON) and their leave-one-controller-out errors against
scikit-learn's LinearRegression / PolynomialFeatures with LeaveOneGroupOut, to
1e-6 relative; the GPR's log marginal likelihood at heft's hyperparameters
against GaussianProcessRegressor.log_marginal_likelihood, and its predictions.
The offset output of an asymmetric kit's fit: the linear law against numpy's
least squares on (Mx/My)·[1, Ix, Iy, My] (predictions and leave-one-out),
the power law against scipy's least_squares, the prior's scale against its
closed form.
Closes with "N passed, N failed"; exits 1 on any failure.

Usage: python check_fit.py HEFT_BINARY WORK_DIR
"""

import csv
import json
import warnings
import subprocess
import sys
from pathlib import Path

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
from sklearn.linear_model import LinearRegression
from sklearn.model_selection import LeaveOneGroupOut
from sklearn.preprocessing import PolynomialFeatures

RESULTS = []


def check(name, ok, detail=""):
    RESULTS.append(bool(ok))
    print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-12)))


def heft(binary, *args):
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"heft {' '.join(args)} failed:\n{r.stdout}\n{r.stderr}")
    return r.stdout


def load(kit):
    feats = {}
    with open(kit / "controllers.csv") as f:
        for row in csv.DictReader(f):
            feats[row["id"]] = [float(row["ix_g_mm2"]), float(row["iy_g_mm2"]), float(row["my_g_mm"])]
    X, Y, groups = [], [], []
    with open(kit / "responses.csv") as f:
        for row in csv.DictReader(f):
            X.append(feats[row["controller"]])
            Y.append([float(row["length_mm"]), float(row["width_mm"])])
            groups.append(row["controller"])
    return np.array(X), np.array(Y), np.array(groups)


def standardize(X):
    return X.mean(axis=0), X.std(axis=0)


def predict_linear(m, X):
    p = m["parameters"]
    out = []
    for o in ("length", "width"):
        c = p[o]
        out.append(c["intercept_mm"] + X[:, 0] * c["ix_mm_per_g_mm2"] + X[:, 1] * c["iy_mm_per_g_mm2"] + X[:, 2] * c["my_mm_per_g_mm"])
    return np.stack(out, axis=1)


def quad_terms(Z):
    z0, z1, z2 = Z[:, 0], Z[:, 1], Z[:, 2]
    return np.stack([np.ones_like(z0), z0, z1, z2, z0 * z0, z1 * z1, z2 * z2, z0 * z1, z0 * z2, z1 * z2], axis=1)


def predict_quadratic(m, X):
    p = m["parameters"]
    Z = (X - np.array(p["standardization"]["mean"])) / np.array(p["standardization"]["std"])
    T = quad_terms(Z)
    return np.stack([T @ np.array(p[o]["coefficients_mm"]) for o in ("length", "width")], axis=1)


def sk_linear(X, Y):
    return LinearRegression().fit(X, Y)


def sk_quadratic(X, Y):
    mean, std = standardize(X)
    poly = PolynomialFeatures(2)
    model = LinearRegression().fit(poly.fit_transform((X - mean) / std), Y)
    return lambda Xt: model.predict(poly.transform((Xt - mean) / std))


def loo(fit_predict, X, Y, groups):
    err = np.zeros_like(Y)
    for train, test in LeaveOneGroupOut().split(X, Y, groups):
        err[test] = fit_predict(X[train], Y[train])(X[test]) - Y[test]
    return {"loo_rmse_length_mm": np.sqrt(np.mean(err[:, 0] ** 2)), "loo_rmse_width_mm": np.sqrt(np.mean(err[:, 1] ** 2)),
            "loo_mae_length_mm": np.mean(np.abs(err[:, 0])), "loo_mae_width_mm": np.mean(np.abs(err[:, 1]))}


def prior_by_numpy():
    """The embedded prior derived independently: reference plates' exact mass
    properties (shoelace moments) and numpy's least squares."""
    rho, t = 0.75e-3, 5.5
    rows = []
    for L in np.arange(150, 701, 25):
        for W in np.arange(60, 451, 15):
            pts = [(-15, -50), (15, -50), (15, 50), (W / 2, 50), (W / 2, L), (-W / 2, L), (-W / 2, 50), (-15, 50)]
            A = Sy = Jxx = Jyy = 0.0
            for i in range(len(pts)):
                (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % len(pts)]
                c = x0 * y1 - x1 * y0
                A += c / 2
                Sy += (y0 + y1) * c / 6
                Jxx += (x0 * x0 + x0 * x1 + x1 * x1) * c / 12
                Jyy += (y0 * y0 + y0 * y1 + y1 * y1) * c / 12
            rows.append((L, W, rho * (t * Jyy + A * t ** 3 / 12), rho * (t * Jxx + A * t ** 3 / 12), rho * t * Sy))
    L, W, ix, iy, my = np.array(rows).T
    bl, *_ = np.linalg.lstsq(np.c_[np.ones(len(L)), np.log(iy), np.log(my)], np.log(L) - np.log(ix) / 3, rcond=None)
    bw, *_ = np.linalg.lstsq(np.c_[np.ones(len(L)), np.log(ix), np.log(my)], np.log(W) - np.log(iy) / 3, rcond=None)
    return bl, bw


def load_offsets(kit):
    """Off-axis trials: features, Mx/My, felt offset, controller."""
    feats = {}
    with open(kit / "controllers.csv") as f:
        for row in csv.DictReader(f):
            feats[row["id"]] = [float(row[k]) for k in ("ix_g_mm2", "iy_g_mm2", "my_g_mm", "mx_g_mm")]
    X, r, o, groups = [], [], [], []
    with open(kit / "responses.csv") as f:
        for row in csv.DictReader(f):
            ix, iy, my, mx = feats[row["controller"]]
            if mx != 0.0:
                X.append([ix, iy, my])
                r.append(mx / my)
                o.append(float(row["offset_mm"]))
                groups.append(row["controller"])
    return np.array(X), np.array(r), np.array(o), np.array(groups)


def distance(params, X):
    """The documented distance laws of a model file's offset."""
    fam = params.get("distance_family", "power")
    if fam == "linear":
        return params["intercept_mm"] + X @ np.array([params["ix_mm_per_g_mm2"], params["iy_mm_per_g_mm2"], params["my_mm_per_g_mm"]])
    if fam == "power":
        e = np.array([params["ix_exponent"], params["iy_exponent"], params["my_exponent"]])
        return np.exp(params["ln_intercept"] + np.log(X) @ e)
    raise ValueError(fam)


def check_offsets(binary, work):
    from scipy.optimize import least_squares

    kit = work / "asymmetric-kit"
    heft(binary, "kit", "--out", str(kit), "--asymmetric", "--simulate", "10", "--formats", "none", "--candidates", "300", "--seed", "4")
    X, r, o, groups = load_offsets(kit)
    responses = str(kit / "responses.csv")
    check("asymmetric data set: 8 controllers off the axis", len(set(groups)) == 8, ", ".join(sorted(set(map(str, groups)))))
    cmp = {f["family"]: f for f in json.loads(heft(binary, "fit", responses, "--compare", "--json"))["families"]}

    lin = json.loads(heft(binary, "fit", responses, "--family", "linear"))["offset"]
    check("linear offset: a linear distance law", lin["parameters"].get("distance_family") == "linear", lin["provenance"].get("fallback"))
    A = r[:, None] * np.column_stack([np.ones(len(r)), X])
    beta = np.linalg.lstsq(A, o, rcond=None)[0]
    ours = r * distance(lin["parameters"], X)
    check("linear offset predictions = numpy least squares to 1e-6", rel(ours, A @ beta) < 1e-6, f"{rel(ours, A @ beta):.2e}")
    se = 0.0
    for g in sorted(set(groups)):
        keep = groups != g
        b = np.linalg.lstsq(A[keep], o[keep], rcond=None)[0]
        se += float(((A[~keep] @ b - o[~keep]) ** 2).sum())
    ref = (se / len(o)) ** 0.5
    got = cmp["linear"]["loo_rmse_offset_mm"]
    check("linear offset LOO RMSE = numpy leave-one-controller-out", rel(got, ref) < 1e-6, f"{got:.6f} vs {ref:.6f}")

    pw = json.loads(heft(binary, "fit", responses, "--family", "power"))["offset"]
    q = pw["parameters"]
    check("power offset: a power distance law", q.get("distance_family") == "power", pw["provenance"].get("fallback"))
    L = np.log(X)
    mu = L.mean(axis=0)

    def resid(b):
        return r * np.exp(b[0] + (L - mu) @ b[1:]) - o

    e = np.array([q["ix_exponent"], q["iy_exponent"], q["my_exponent"]])
    start = np.array([q["ln_intercept"] + mu @ e, *e])
    sol = least_squares(resid, start, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    ours_sse, ref_sse = float((resid(start) ** 2).sum()), float((sol.fun ** 2).sum())
    check("power offset: scipy least_squares cannot improve heft's fit by 1e-7", ours_sse <= ref_sse * (1 + 1e-7), f"{ours_sse:.6f} vs {ref_sse:.6f}")
    prior = json.loads(heft(binary, "model", "show", "true-size"))["offset"]["parameters"]
    pe = np.array([prior["ix_exponent"], prior["iy_exponent"], prior["my_exponent"]])
    cold = least_squares(resid, np.array([prior["ln_intercept"] + mu @ pe, *pe]), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    ours_pred = r * distance(q, X)
    check("power offset predictions = scipy least_squares from the prior to 1e-5", rel(ours_pred, cold.fun + o) < 1e-5, f"{rel(ours_pred, cold.fun + o):.2e}")

    quad = json.loads(heft(binary, "fit", responses, "--family", "quadratic"))["offset"]
    p = r * distance(prior, X)
    k = float((o * p).sum() / (p * p).sum())
    got = quad["provenance"]["scale_of_prior"]
    check("quadratic offset (8 controllers < 11) falls back to the prior's scale = closed form", quad["provenance"]["method"] == "prior-scale" and rel(got, k) < 1e-9, f"{got} vs {k}")
    ours = r * distance(quad["parameters"], X)
    check("the scaled prior's predictions = k × the prior's", rel(ours, k * p) < 1e-9, f"{rel(ours, k * p):.2e}")


def main():
    warnings.filterwarnings("ignore", module="sklearn")
    binary, work = sys.argv[1], Path(sys.argv[2])
    prior = json.loads(heft(binary, "model", "show", "true-size"))["parameters"]
    bl, bw = prior_by_numpy()
    got_l = [prior["length"]["ln_intercept"], prior["length"]["iy_exponent"], prior["length"]["my_exponent"]]
    got_w = [prior["width"]["ln_intercept"], prior["width"]["ix_exponent"], prior["width"]["my_exponent"]]
    check("embedded prior = independent numpy derivation", rel(got_l, bl) < 1e-8 and rel(got_w, bw) < 1e-8, f"{got_l} vs {bl}")
    kit = work / "kit"
    heft(binary, "kit", "--out", str(kit), "--simulate", "10", "--formats", "none", "--candidates", "600", "--seed", "4")
    X, Y, groups = load(kit)
    check("synthetic data set: 640 trials", len(Y) == 640, str(len(Y)))
    responses = str(kit / "responses.csv")
    cmp = json.loads(heft(binary, "fit", responses, "--compare", "--json"))
    by_family = {f["family"]: f for f in cmp["families"]}

    lin = json.loads(heft(binary, "fit", responses, "--family", "linear"))
    sk = sk_linear(X, Y)
    check("linear fit predictions = scikit-learn to 1e-6", rel(predict_linear(lin, X), sk.predict(X)) < 1e-6, f"{rel(predict_linear(lin, X), sk.predict(X)):.2e}")
    ref = loo(lambda a, b: sk_linear(a, b).predict, X, Y, groups)
    for k, v in ref.items():
        got = by_family["linear"][k]
        check(f"linear {k} = scikit-learn LeaveOneGroupOut", rel(got, v) < 1e-6, f"{got:.6f} vs {v:.6f}")

    quad = json.loads(heft(binary, "fit", responses, "--family", "quadratic"))
    skq = sk_quadratic(X, Y)
    check("quadratic fit predictions = scikit-learn to 1e-6", rel(predict_quadratic(quad, X), skq(X)) < 1e-6, f"{rel(predict_quadratic(quad, X), skq(X)):.2e}")
    ref = loo(sk_quadratic, X, Y, groups)
    for k, v in ref.items():
        got = by_family["quadratic"][k]
        check(f"quadratic {k} = scikit-learn LeaveOneGroupOut", rel(got, v) < 1e-6, f"{got:.6f} vs {v:.6f}")

    gp = json.loads(heft(binary, "fit", responses, "--family", "gpr"))
    p = gp["parameters"]
    mean, std = np.array(p["standardization"]["mean"]), np.array(p["standardization"]["std"])
    check("GPR standardization = numpy mean/std", rel(mean, X.mean(axis=0)) < 1e-9 and rel(std, X.std(axis=0)) < 1e-9)
    Z = (X - mean) / std
    for k, o in enumerate(("length", "width")):
        q = p[o]
        theta = np.array([q["log_signal_variance"], *q["log_length_scales"], q["log_noise_variance"]])
        kernel = ConstantKernel(1.0) * RBF(length_scale=[1.0, 1.0, 1.0]) + WhiteKernel(1.0)
        reg = GaussianProcessRegressor(kernel=kernel, normalize_y=True, optimizer=None, alpha=1e-10).fit(Z, Y[:, k])
        lml = reg.log_marginal_likelihood(theta)
        check(f"GPR {o}: log marginal likelihood = scikit-learn at heft's hyperparameters", rel(q["log_marginal_likelihood"], lml) < 1e-6,
              f"{q['log_marginal_likelihood']:.8f} vs {lml:.8f}")
        fitted = GaussianProcessRegressor(kernel=kernel.clone_with_theta(theta), normalize_y=True, optimizer=None, alpha=1e-10).fit(Z, Y[:, k])
        probe = Z[::37] + 0.1
        sk_pred = fitted.predict(probe)
        sf2, ell2 = np.exp(theta[0]), np.exp(2 * theta[1:4])
        Kx = sf2 * np.exp(-0.5 * (((probe[:, None, :] - np.array(q["inputs"])[None, :, :]) ** 2) / ell2).sum(axis=2))
        ours = q["y_mean_mm"] + q["y_std_mm"] * (Kx @ np.array(q["alpha"]))
        check(f"GPR {o}: predictions = scikit-learn posterior mean", rel(ours, sk_pred) < 1e-5, f"{rel(ours, sk_pred):.2e}")
        # heft's optimum is at least as good as scikit-learn's own optimizer from heft's start.
        own = GaussianProcessRegressor(kernel=kernel.clone_with_theta(theta), normalize_y=True, alpha=1e-10, n_restarts_optimizer=0).fit(Z, Y[:, k])
        check(f"GPR {o}: heft's hyperparameters are a local optimum (scikit-learn cannot improve them by >1e-3)",
              own.log_marginal_likelihood_value_ <= lml + 1e-3, f"{own.log_marginal_likelihood_value_:.6f} vs {lml:.6f}")

    check_offsets(binary, work)

    passed = sum(RESULTS)
    print(f"fitref: {passed} passed, {len(RESULTS) - passed} failed")
    sys.exit(0 if passed == len(RESULTS) else 1)


if __name__ == "__main__":
    main()
