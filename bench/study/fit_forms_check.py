#!/usr/bin/env python3
"""Which F form do a study's binary beds need? Reads the JSON of `millkin-run study ... --json OUT` and
compares, on the binary F points (weighted by their DEM SE, floored at 1e-3 as the study does):
  - the study's fitted forms (chi² as reported by the engine),
  - the power law in the box the study used before (kappa in [-4, 4], omega in [0, 3]),
  - the power law's omega -> 0 limit with ONE exponent, F_i = exp(lam * sum_q m_q ln(x_q/x_i)),
  - the same limit with SEPARATE exponents for coarser (acceleration) and finer (deceleration) neighbours,
    F_i = exp(lam_a * sum_{q<i} m_q ln(x_q/x_i) + lam_d * sum_{q>i} m_q ln(x_q/x_i)), the omega -> 0 limit of
    the engine's split_power_law (which the engine's fit reaches at its tau = 1/kappa lower bound).
Per point it prints the pull (model - DEM) / se of each, then the mixture-bed errors of each form the engine fitted,
recomputed from its reported parameters. The engine's forms are not named here: how each computes F comes from
api/schemas/pbm.schema.json (x-millkin-F of its /effectiveness branch, checked against the engine's law by
tests/contract/registry_schema_test.cpp), so a new form needs no edit. Pure Python (coarse-to-fine grid search),
no SciPy.
Usage: python3 bench/study/fit_forms_check.py study.json [pbm.schema.json]
"""
import json
import math
import pathlib
import sys

DEFAULT_SCHEMA = pathlib.Path(__file__).resolve().parents[2] / "api" / "schemas" / "pbm.schema.json"


def described_forms(schema):
    """{form name: its x-millkin-F} from the pbm schema."""
    forms = {}
    for branch in schema["properties"]["effectiveness"]["oneOf"]:
        if "x-millkin-F" in branch:
            forms[branch["properties"]["form"]["const"]] = branch["x-millkin-F"]
    return forms


def free_parameters(described):
    """kappa and the exponents the form reads."""
    return {"kappa", described["coarser_exponent"], described["finer_exponent"]}


def described_F(described, p, x, m, i):
    """F_i as x-millkin-F describes it, for parameter values p by key."""
    first = i + 1 if described["neighbours"] == "finer" else 0
    s = 0.0
    for q in range(first, len(x)):
        if q == i:
            s += m[q]
        else:
            e = described["coarser_exponent"] if q < i else described["finer_exponent"]
            s += (x[q] / x[i]) ** p[e] * m[q]
    if described["of_sum"] == "saturating":
        return 1.0 / (1.0 + p["kappa"] * s)
    if described["of_sum"] == "power":
        return s ** p["kappa"]
    raise ValueError(f"x-millkin-F: unknown of_sum {described['of_sum']!r}")


def binary_points(summary):
    x = summary["classes"]
    pts = []
    for bed in summary["beds"]:
        if bed["family"] != "binary":
            continue
        m = bed["mass_fractions"]
        for i, f in enumerate(bed["F"]):
            if m[i] > 0 and f is not None:
                se = f["se"] if f["se"] is not None else 1.0
                coarser = sum(m[q] * math.log(x[q] / x[i]) for q in range(i))
                finer = sum(m[q] * math.log(x[q] / x[i]) for q in range(i + 1, len(x)))
                logs = [math.log(x[q] / x[i]) for q in range(len(x))]
                pts.append((bed["name"], i, f["mean"], max(se, 1e-3), coarser, finer, m, logs))
    return pts


def chi2(pts, lam_a, lam_d):
    return sum(((math.exp(lam_a * c + lam_d * d) - F) / se) ** 2 for _, _, F, se, c, d, _, _ in pts)


def chi2_power_law(pts, kappa, omega):
    total = 0.0
    for _, _, F, se, _, _, m, logs in pts:
        s = sum(mq * math.exp(omega * l) for mq, l in zip(m, logs))
        total += ((s ** kappa - F) / se) ** 2
    return total


def grid_min(f, lo, hi, dims, steps=41, rounds=6, box=None):
    best = None
    ranges = box or [(lo, hi)] * dims
    for _ in range(rounds):
        axes = [[a + (b - a) * k / (steps - 1) for k in range(steps)] for a, b in ranges]
        cands = [(v,) for v in axes[0]] if dims == 1 else [(u, v) for u in axes[0] for v in axes[1]]
        best = min((f(*c), c) for c in cands)
        ranges = [(v - (b - a) / (steps - 1) * 2, v + (b - a) / (steps - 1) * 2) for v, (a, b) in zip(best[1], ranges)]
        if box:  # stay inside the box
            ranges = [(max(a, bl), min(b, bh)) for (a, b), (bl, bh) in zip(ranges, box)]
    return best


def main():
    j = json.load(open(sys.argv[1]))
    forms = described_forms(json.load(open(sys.argv[2] if len(sys.argv) > 2 else DEFAULT_SCHEMA)))
    s = j.get("summary", j)
    pts = binary_points(s)
    n = len(pts)
    print(f"{n} binary points")
    for form in s["fit"].get("forms", []):
        p = len(free_parameters(forms[form["form"]])) if form["form"] in forms else len(form["parameters"])
        print(f"engine {form['form']:<15} chi2 {form['chi2']:8.2f}  ({n - p} dof)")
    old = grid_min(lambda k, w: chi2_power_law(pts, k, w), 0, 0, 2, box=[(-4.0, 4.0), (0.0, 3.0)])
    print(f"power law, old box       kappa = {old[1][0]:.3f}  omega = {old[1][1]:.3f}  chi2 {old[0]:8.2f}  ({n - 2} dof)")
    one = grid_min(lambda l: chi2(pts, l, l), 0.0, 10.0, 1)
    two = grid_min(lambda a, d: chi2(pts, a, d), 0.0, 10.0, 2)
    print(f"limit, one exponent      lam = {one[1][0]:.3f}                 chi2 {one[0]:8.2f}  ({n - 1} dof)")
    print(f"limit, two exponents     lam_a = {two[1][0]:.3f}  lam_d = {two[1][1]:.3f}  chi2 {two[0]:8.2f}  ({n - 2} dof)")
    print("pulls (model - DEM) / se:   bed, class, DEM F ± se, one exponent, two exponents")
    for name, i, F, se, c, d, _, _ in pts:
        p1 = (math.exp(one[1][0] * (c + d)) - F) / se
        p2 = (math.exp(two[1][0] * c + two[1][1] * d) - F) / se
        print(f"  {name:<24} c{i}  {F:6.3f} ± {se:5.3f}   {p1:+6.2f}   {p2:+6.2f}")
    mixture_errors(s, forms)


def mixture_errors(summary, described):
    """|model - DEM| on the ternary / polydisperse beds for each form the engine fitted (and the schema describes),
    recomputed here from its reported parameters (the engine's JSON holds the points of the chosen form only)."""
    x = summary["classes"]
    fitted = [(f["form"], {k: v["value"] for k, v in f["parameters"].items()})
              for f in summary["fit"].get("forms", []) if f["form"] in described]
    if not fitted:
        return
    print("mixtures: bed, class, DEM F, |error| of " + ", ".join(name for name, _ in fitted))
    for bed in summary["beds"]:
        if bed["family"] not in ("ternary", "polydisperse"):
            continue
        m = bed["mass_fractions"]
        for i, f in enumerate(bed["F"]):
            if m[i] > 0 and f is not None:
                errors = [abs(described_F(described[name], p, x, m, i) - f["mean"]) for name, p in fitted]
                print(f"  {bed['name']:<24} c{i}  {f['mean']:6.3f}   " + "   ".join(f"{e:6.3f}" for e in errors))


if __name__ == "__main__":
    main()
