#!/usr/bin/env python3
"""Monte Carlo, by scipy, of what the scale of the effectiveness fit's residuals does to its estimates (the peer of
tests/pbm/fit_shared_errors_test.cpp FitEffectivenessLnF.*; independent of the engine's Ceres code).

The paper's layout: classes 4 / 2 / 1 mm, the 4 + 1 mm binary at 7 fines fractions (14 points), F from the split
power law fitted on 24 Dec 2026 (kappa 3.2, omega_a 0.385, omega_d 0.694). Each data set draws F as the study
computes it, a ratio of two k means: F_obs = F (1 + e_bed) / (1 + e_mono(class)), e ~ N(0, relative SE), the mono
error once per class. Each set is fitted by generalised least squares (the mono part shared within a class) three
ways: in F with sigmas from the observed F (the study before 24 Dec 2026), in ln F with the relative SEs (the
study now), and in F with sigmas from the true F (a reference no study has). Prints the bias of kappa omega_a and
kappa omega_d in units of their scatter, and the scatter of the paired difference ln F - F.

    /usr/bin/python3 bench/study/fit_scale_mc.py [RELATIVE_MONO RELATIVE_BED SETS]   (default 0.07 0.12 600)
"""
import math
import sys

import numpy as np
from scipy.optimize import least_squares

X = np.array([4e-3, 2e-3, 1e-3])
LOG_RATIO = np.log(X[None, :] / X[:, None])  # [i, q] = ln(x_q / x_i)
KAPPA, OMEGA_A, OMEGA_D = 3.2, 0.385, 0.694
TRUTH = np.array([KAPPA * OMEGA_A, KAPPA * OMEGA_D])
FINES = [0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9]
LAMBDA_MAX = math.log(100.0) / math.log(4.0)  # the engine's cap box: F within [1/100, 100]


def split_F(lambda_a, lambda_d, tau, m, i):
    w = np.where(np.arange(3) < i, lambda_a * tau, lambda_d * tau)
    w[i] = 0.0
    return math.exp(math.log(np.sum(np.exp(w * LOG_RATIO[i]) * m)) / tau)


def draw(rng, rel_mono, rel_bed):
    e_mono = {0: rel_mono * rng.standard_normal(), 2: rel_mono * rng.standard_normal()}
    out = []
    for f in FINES:
        m = np.array([1 - f, 0.0, f])
        for i in (0, 2):
            F = split_F(TRUTH[0], TRUTH[1], 1 / KAPPA, m, i)
            out.append((m, i, F * (1 + rel_bed * rng.standard_normal()) / (1 + e_mono[i]), F))
    return out


def fit(points, rel_mono, rel_bed, how):
    # sigma and shared part per point on the fit's scale
    level = {"F observed": [p[2] for p in points], "F true": [p[3] for p in points], "ln F": [1.0] * len(points)}[how]
    n = len(points)
    C = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            if a == b:
                C[a, a] = (level[a] * math.hypot(rel_mono, rel_bed)) ** 2
            elif points[a][1] == points[b][1]:
                C[a, b] = level[a] * rel_mono * level[b] * rel_mono
    W = np.linalg.inv(np.linalg.cholesky(C))
    g = np.log if how == "ln F" else (lambda v: v)
    observed = g(np.array([p[2] for p in points]))

    def residuals(p):
        return W @ (g(np.array([split_F(p[0], p[1], p[2], m, i) for m, i, _, _ in points])) - observed)

    s = least_squares(residuals, [1.0, 2.0, 0.5], bounds=([-LAMBDA_MAX, -LAMBDA_MAX, 1e-4], [LAMBDA_MAX, LAMBDA_MAX, 100.0]),
                      xtol=1e-12, ftol=1e-14, gtol=1e-14)
    return s.x[:2]


def main():
    rel_mono, rel_bed, sets = (float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (0.07, 0.12, 600)
    rng = np.random.default_rng(1)
    ways = ("F observed", "ln F", "F true")
    estimates = {w: [] for w in ways}
    for _ in range(sets):
        points = draw(rng, rel_mono, rel_bed)
        for w in ways:
            estimates[w].append(fit(points, rel_mono, rel_bed, w))
    print(f"{sets} data sets, relative SE mono {rel_mono}, bed {rel_bed}; truth kappa omega_a {TRUTH[0]:.3f}, _d {TRUTH[1]:.3f}")
    for w in ways:
        v = np.array(estimates[w])
        sd = v.std(0, ddof=1)
        bias = (v.mean(0) - TRUTH) / sd
        print(f"  {w:10s}: bias / SD  kappa omega_a {bias[0]:+.3f}, _d {bias[1]:+.3f};  SD {sd[0]:.4f}, {sd[1]:.4f}")
    d = np.array(estimates["ln F"]) - np.array(estimates["F observed"])
    print(f"  ln F - F observed, paired: kappa omega_a {d[:, 0].mean():+.4f} ± {d[:, 0].std(ddof=1):.4f} (SD), "
          f"_d {d[:, 1].mean():+.4f} ± {d[:, 1].std(ddof=1):.4f}")


if __name__ == "__main__":
    main()
