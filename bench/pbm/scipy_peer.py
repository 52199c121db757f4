#!/usr/bin/python3
"""scipy peer of the PBM benchmark: the same problem (read from pbm-bench's problem_N.json) solved by
solve_ivp(method="BDF") with the analytic Jacobian and the same rtol/atol; prints one markdown row per N.

    /usr/bin/python3 bench/pbm/scipy_peer.py OUT_DIR N1,N2,...          (pbm-bench scaling's case)
    /usr/bin/python3 bench/pbm/scipy_peer.py tight OUT_DIR N1,N2,...    (pbm-bench tight's case: CPU-time
        medians, every output compared with millkin's rtol 1e-12 reference)

dm/dt = (b - I)(k m), k = S F, F_i = s_i^kappa, s_i = (x_i/x_ref)^-omega sum_q (x_q/x_ref)^omega m_q (O(N)),
J = (b - I)(diag(k) + diag(m S) a c^T), a_i = kappa s_i^(kappa-1) (x_ref/x_i)^omega, c_q = (x_q/x_ref)^omega.
"""
import json
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp


def make_problem(p):
    S = np.array(p["S"])
    b = np.array(p["b"])
    x = np.array(p["x"])
    kappa, omega = p["kappa"], p["omega"]
    x_ref = np.sqrt(x[0] * x[-1])
    c = (x / x_ref) ** omega
    B = np.tril(b, -1) - np.eye(len(S))

    def rates(m):
        s = (c @ m) / c
        return S * s**kappa, s

    def rhs(t, m):
        k, _ = rates(m)
        return B @ (k * m)

    def jac(t, m):
        k, s = rates(m)
        a = kappa * s ** (kappa - 1.0) / c
        return B * k + np.outer(B @ (m * S * a), c)

    return rhs, jac


def tight(out_dir, sizes):
    print("| N | millkin general b (ms) | millkin geometric b, O(N) (ms) | scipy BDF (ms) | scipy / general "
          "| scipy / geometric | millkin steps general / geometric | scipy fev, jac, LU "
          "| max \\|Δm\\| vs reference: general / geometric / scipy |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        p = json.load(open(f"{out_dir}/tight_problem_{n}.json"))
        mk = json.load(open(f"{out_dir}/tight_millkin_{n}.json"))
        rhs, jac = make_problem(p)
        times = p["times"]
        repeats = 7 if int(n) <= 60 else 5 if int(n) <= 240 else 3
        seconds = []
        for _ in range(repeats):
            start = time.process_time()
            sol = solve_ivp(rhs, (0.0, times[-1]), np.array(p["m0"]), method="BDF", t_eval=times, jac=jac,
                            rtol=p["rtol"], atol=p["atol"])
            seconds.append(time.process_time() - start)
        assert sol.success, sol.message
        scipy_s = statistics.median(seconds)
        ref = np.array(mk["reference"])
        general, geometric = mk["general"], mk["geometric"]
        d_general = np.max(np.abs(np.array(general["m"]) - ref))
        d_geometric = np.max(np.abs(np.array(geometric["m"]) - ref))
        d_scipy = np.max(np.abs(sol.y.T - ref))
        print(f"| {n} | {1e3 * general['cpu_s']:.3f} | {1e3 * geometric['cpu_s']:.3f} | {1e3 * scipy_s:.1f} "
              f"| {scipy_s / general['cpu_s']:.1f}x | {scipy_s / geometric['cpu_s']:.1f}x "
              f"| {general['steps']} / {geometric['steps']} "
              f"| {sol.nfev}, {sol.njev}, {sol.nlu} | {d_general:.1e} / {d_geometric:.1e} / {d_scipy:.1e} |")
        sys.stdout.flush()


def main():
    if sys.argv[1] == "tight":
        return tight(sys.argv[2], sys.argv[3].split(","))
    out_dir, sizes = sys.argv[1], sys.argv[2].split(",")
    print("| N | millkin structured (ms) | millkin SUNLinSol_Dense (ms) | millkin Eigen LU (ms) | scipy BDF (ms) "
          "| scipy / structured | scipy / SUNLinSol_Dense | millkin steps structured / dense | scipy evaluations | max abs difference of m(t_end) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        p = json.load(open(f"{out_dir}/problem_{n}.json"))
        mk = json.load(open(f"{out_dir}/millkin_{n}.json"))
        rhs, jac = make_problem(p)
        times = p["times"]
        repeats = 5 if int(n) <= 60 else 3
        seconds = []
        for _ in range(repeats):
            start = time.perf_counter()
            sol = solve_ivp(rhs, (0.0, times[-1]), np.array(p["m0"]), method="BDF", t_eval=times, jac=jac,
                            rtol=p["rtol"], atol=p["atol"])
            seconds.append(time.perf_counter() - start)
        assert sol.success, sol.message
        scipy_s = statistics.median(seconds)
        dense = mk["sundials_dense"]["median_s"]
        eigen = mk["eigen_lu"]["median_s"]
        structured = mk["structured"]["median_s"]
        diff = np.max(np.abs(sol.y[:, -1] - np.array(mk["m_final"])))
        print(f"| {n} | {1e3 * structured:.3f} | {1e3 * dense:.3f} | {1e3 * eigen:.3f} | {1e3 * scipy_s:.1f} "
              f"| {scipy_s / structured:.0f}x | {scipy_s / dense:.1f}x "
              f"| {mk['structured']['steps']} / {mk['sundials_dense']['steps']} | {sol.nfev} fev, {sol.njev} jac, {sol.nlu} LU | {diff:.1e} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
