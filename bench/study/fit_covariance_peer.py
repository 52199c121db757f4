#!/usr/bin/env python3
"""The study's effectiveness fits redone by scipy from a study result (`millkin-run study ... --json`).

Independent of the engine's Ceres code: the binary points are read from the result (F ± se per bed and class,
floored at 1e-3 as engine/study/effectiveness_fit.hpp does), each point's mono part of its error,
F · se(k_mono)/k_mono, is shared with the other points of its class (capped at 0.99 of the point's sigma),
and each form is fitted twice with scipy.optimize.least_squares in the engine's parameterisation and bounds:
"independent" (diagonal covariance: the weighted fit before 24 Dec 2026) and "covariance" (generalised least
squares, residuals whitened by the Cholesky factor of C: the engine's fit since then). SEs are
sqrt(diag((J^T J)^-1) chi²/(n - p)) for both, as the engine reports them. With --check, each form's covariance
fit is compared with the result's own fit section (the engine's) and the script exits 1 on a disagreement
beyond 1e-4 relative in a value or 1e-3 in a finite SE (parameters on a bound or not identified are skipped).

The scale of the residuals is the result's own (`fit.residual_scale`: "ln_F" since 24 Dec 2026, residuals
ln F_model − ln F with sigma se/F and shared part se(k_mono)/k_mono, points with F <= 0 left out; absent in older
results, which fitted F itself) unless --scale F or --scale ln_F says otherwise.

    /usr/bin/python3 bench/study/fit_covariance_peer.py RESULT.json [--check] [--scale F|ln_F]
"""
import json
import math
import sys

import numpy as np
from scipy.optimize import least_squares

F_CAP, OMEGA_MIN, OMEGA_MAX, TAU_MIN, TAU_MAX, MIN_SIGMA, SHARED_MAX = 100.0, 1e-3, 10.0, 1e-4, 100.0, 1e-3, 0.99


def points(result, scale):
    beds = result["beds"]
    mono = {}
    for b in beds:
        if b["family"] == "mono":
            mono[[i for i, m in enumerate(b["mass_fractions"]) if m > 0][0]] = b
    out = []
    for b in beds:
        if b["family"] != "binary":
            continue
        for i, m in enumerate(b["mass_fractions"]):
            F = b["F"][i]
            if m <= 0 or not F or F["mean"] is None or not math.isfinite(F["mean"]):
                continue
            if scale == "ln_F" and F["mean"] <= 0:
                continue
            # In F: sigma = se and the mono part F se(k_mono)/k_mono; in ln F both divided by F.
            per = 1.0 / F["mean"] if scale == "ln_F" else 1.0
            sigma = max(F["se"] * per, MIN_SIGMA)
            k = mono[i]["k"][i] if i in mono else None
            shared = min(F["mean"] * per * k["se"] / k["mean"], SHARED_MAX * sigma) if k and k["mean"] > 0 else 0.0
            out.append(dict(m=np.array(b["mass_fractions"]), i=i, F=F["mean"], sigma=sigma, shared=shared))
    return out


def covariance(pts, shared):
    n = len(pts)
    C = np.diag([p["sigma"] ** 2 for p in pts])
    if shared:
        for a in range(n):
            for b in range(n):
                if a != b and pts[a]["i"] == pts[b]["i"]:
                    C[a, b] = pts[a]["shared"] * pts[b]["shared"]
    return C


def forms(x):
    lam = math.log(F_CAP) / math.log(x.max() / x.min())
    N = len(x)

    def s_of(p_coarser, p_finer, pt):
        lr = np.log(x / x[pt["i"]])
        w = np.where(np.arange(N) < pt["i"], p_coarser, p_finer)
        return np.sum(np.exp(w * lr) * pt["m"])

    def power(p, pt):
        return math.exp(p[0] * math.log(s_of(p[1], p[1], pt)) / p[1])

    def split(p, pt):
        return math.exp(math.log(s_of(p[0] * p[2], p[1] * p[2], pt)) / p[2])

    def saturating(p, pt):
        lr = np.log(x / x[pt["i"]])
        finer = sum(math.exp(p[1] * lr[q]) * pt["m"][q] for q in range(pt["i"] + 1, N))
        return 1.0 / (1.0 + p[0] * finer)

    # name: model, bounds, starts, reported parameters (name, value(p), gradient(p)) as the engine reports them
    return {
        "power_law": (power, ([-lam, OMEGA_MIN], [lam, OMEGA_MAX]), [[0.5, 1.0], [1.5, 0.01], [-0.5, 2.0]],
                      [("kappa", lambda p: p[0] / p[1], lambda p: [1 / p[1], -p[0] / p[1] ** 2]),
                       ("kappa_omega", lambda p: p[0], lambda p: [1, 0])]),
        "split_power_law": (split, ([-lam, -lam, TAU_MIN], [lam, lam, TAU_MAX]),
                            [[0.5, 0.5, 2.0], [1.0, 2.0, 0.3], [2.0, 2.0, 0.01]],
                            [("kappa", lambda p: 1 / p[2], lambda p: [0, 0, -1 / p[2] ** 2]),
                             ("omega_a", lambda p: p[0] * p[2], lambda p: [p[2], 0, p[0]]),
                             ("omega_d", lambda p: p[1] * p[2], lambda p: [0, p[2], p[1]]),
                             ("kappa_omega_a", lambda p: p[0], lambda p: [1, 0, 0]),
                             ("kappa_omega_d", lambda p: p[1], lambda p: [0, 1, 0])]),
        "saturating": (saturating, ([0.0, 0.0], [F_CAP - 1, OMEGA_MAX]), [[1.0, 1.0], [3.0, 0.1]],
                       [("kappa", lambda p: p[0], lambda p: [1, 0]), ("omega", lambda p: p[1], lambda p: [0, 1])]),
    }


def fit(model, bounds, starts, reported, pts, C, scale):
    W = np.linalg.inv(np.linalg.cholesky(C))
    g = np.log if scale == "ln_F" else (lambda v: v)
    Fo = g(np.array([p["F"] for p in pts]))
    res = lambda p: W @ (g(np.array([model(p, pt) for pt in pts])) - Fo)
    best = None
    for p0 in starts:
        p0 = np.clip(p0, bounds[0], bounds[1])
        s = least_squares(res, p0, bounds=bounds, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="trf")
        if best is None or s.cost < best.cost:
            best = s
    n, P = len(pts), len(best.x)
    chi2 = 2 * best.cost
    J = best.jac.copy()
    at_lower = [abs(v - lo) <= 1e-9 * (1 + abs(lo)) for v, lo in zip(best.x, bounds[0])]
    if P == 3 and at_lower[2]:
        J[:, 2] = 0.0  # split form in its tau -> 0 limit: SEs of the limit form (tau fixed), as the engine gives them
    free = [k for k in range(P) if np.any(J[:, k] != 0.0)]
    JtJ = J[:, free].T @ J[:, free]
    cov = None
    if np.linalg.cond(JtJ) < 1e14:
        cov = np.zeros((P, P))
        cov[np.ix_(free, free)] = np.linalg.inv(JtJ) * chi2 / (n - len(free))
    out = {}
    for name, value, grad in reported:
        g = np.array(grad(best.x), dtype=float)
        se = math.sqrt(g @ cov @ g) if cov is not None else math.inf
        out[name] = (value(best.x), se)
    return chi2, out


def main():
    result = json.load(open(sys.argv[1]))
    check = "--check" in sys.argv
    scale = sys.argv[sys.argv.index("--scale") + 1] if "--scale" in sys.argv else result["fit"].get("residual_scale", "F")
    if scale not in ("F", "ln_F"):
        sys.exit(f"--scale must be F or ln_F, got {scale}")
    x = np.array(result["classes"])
    pts = points(result, scale)
    engine = {f["form"]: f for f in result["fit"].get("forms", [])}
    bad = 0
    print(f"{len(pts)} binary points, residuals in {scale}; mono part of sigma: median "
          f"{np.median([p['shared'] / p['sigma'] for p in pts]):.2f}")
    for name, (model, bounds, starts, reported) in forms(x).items():
        for label, shared in (("independent", False), ("covariance", True)):
            chi2, params = fit(model, bounds, starts, reported, pts, covariance(pts, shared), scale)
            print(f"{name:16s} {label:11s} chi2 {chi2:8.3f}  " +
                  "  ".join(f"{k} {v:.4g} ± {se:.3g}" for k, (v, se) in params.items()))
            if check and shared and name in engine:
                bad_before = bad
                for k, (v, se) in params.items():
                    e = engine[name]["parameters"].get(k)
                    # A parameter on its bound, or one the points do not identify (SE infinite: the saturating
                    # form on one size ratio), has no value to compare.
                    if e is None or e["at_bound"] or e["se"] is None or math.isinf(se):
                        continue
                    ev, ese = e["value"], e["se"] if e["se"] is not None else math.inf
                    ok = abs(ev - v) <= 1e-4 * max(1.0, abs(v)) and (
                        (math.isinf(se) and math.isinf(ese)) or abs(ese - se) <= 1e-3 * max(se, 1e-12))
                    if not ok:
                        bad += 1
                        print(f"  DISAGREES with the engine: {k} engine {ev} ± {ese}, scipy {v} ± {se}")
                print(f"  engine chi2 {engine[name]['chi2']:.3f}: " + ("agrees" if bad == bad_before else "see above"))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
