#!/usr/bin/env python3
"""Does a cheaper settling move F? (issue 12 §3; docs/study.md "What settling costs, and three cuts measured").

The 50 % binary bed of examples/study-example.json (2 mm coarse + 1 mm fine glass, 1.5 g on 16 x 16 mm,
10 mm steel ball at 2 m/s) and its two mono references at the **standard** preset (E x 1e-2, beds settled
at E x 1e-3 then relaxed at E x 1e-2), run through `millkin-run study` once per run
NAME:REST_SPEED[:CONTACT_FRACTION_SCALE][:BINARY] (`dem.settle_rest_speed`, `dem.settle_contact_fraction_scale`,
default 1, and the millkin-run that runs it: another build settles another way), everything
else equal: the same study seed, so the same packing seeds (the same random insertion, settled another way)
and the same impact points. Every bed gets exactly --packings x 2 impacts.

Two readings per run against the first (the reference):
- unpaired: ln F of each run ± its own SE over packings (what a user of either run reads);
- paired: the difference of ln k of each bed packing by packing (`k_per_packing`, same label = same seeds),
  Δ ln k = ln mean(k_new) − ln mean(k_ref) with its SE from the per-packing differences of k/mean (delta
  method), and Δ ln F = Δ ln k(bed) − Δ ln k(mono) with the two SEs combined (the beds are independent).
  Packings settled from the same insertion are alike, so this SE is far below the unpaired one: it asks
  whether the criterion moves F at all, not only within the error bars.
Cost: the user CPU of each run (`/usr/bin/time`, one thread: settling and impacts together).

    python3 bench/study/settling_check.py --runs r2:0.002 r5:0.005 r10:0.01 --packings 12 --parallel 2
    python3 bench/study/settling_check.py --runs old:0.002:/path/to/older/millkin-run new:0.002
    python3 bench/study/settling_check.py --runs r2:0.002 r5:0.005 --table-only
    python3 bench/study/settling_check.py --runs r5:0.005:1 c25:0.005:2.5 --packings 24 --parallel 2
Runs one after the other (one core each); `--parallel 2` runs two at once. A run whose JSON is in the work
directory is not run again (--force does).
"""
import argparse
import concurrent.futures
import math
import os
import sys

from binary_bed_runs import ROOT, binary_bed_spec, load_example, load_run, run_study


def spec_for(example, rest_speed, contact_fraction_scale, packings):
    spec = binary_bed_spec(example, packings, 2,
                           f"settling check (issue 12 §3): 50 % binary bed of study-example.json, standard preset, "
                           f"beds settled until rms speed < {rest_speed:g} m/s at {contact_fraction_scale:g} x the "
                           f"contact fraction, {packings} packings x 2 impacts")
    spec["dem"].update({"fidelity": "standard", "settle_rest_speed": rest_speed,
                        "settle_contact_fraction_scale": contact_fraction_scale})
    return spec


def parse_run(text, default_binary):
    parts = text.split(":", 3)
    if len(parts) < 2:
        sys.exit(f"--runs: NAME:REST_SPEED[:CONTACT_FRACTION_SCALE][:BINARY], got {text}")
    scale, rest = 1.0, parts[2:]
    if rest:
        try:
            scale, rest = float(rest[0]), rest[1:]
        except ValueError:
            rest = [":".join(rest)]
    return parts[0], float(parts[1]), scale, rest[0] if rest else default_binary


def tag_of(name, packings):
    return f"{name}__{packings}x2"


def run_one(args, run):
    name, rest_speed, scale, binary = run
    # Each run its own bed cache (by name: a run with more packings settles only the new ones).
    run_study(binary, spec_for(load_example(), rest_speed, scale, args.packings), args.work_dir,
              tag_of(name, args.packings), os.path.join(args.work_dir, f"data-{name}"), force=args.force)


def load(args, name):
    run = load_run(args.work_dir, tag_of(name, args.packings))
    if run is None:
        sys.exit(f"no run {name} with {args.packings} packings in {args.work_dir}")
    _, beds, user, _, _ = run
    return beds, user


def paired_log_ratio(new_bed, ref_bed, cls):
    """ln mean k_new − ln mean k_ref over packings with the same label, and its SE (delta method)."""
    ref = {p["packing"]: p["k"][cls] for p in ref_bed["k_per_packing"]}
    pairs = [(p["k"][cls], ref[p["packing"]]) for p in new_bed["k_per_packing"] if p["packing"] in ref]
    n = len(pairs)
    a = sum(x for x, _ in pairs) / n
    b = sum(y for _, y in pairs) / n
    if a <= 0 or b <= 0 or n < 2:
        return None
    d = [x / a - y / b for x, y in pairs]
    mean = sum(d) / n
    var = sum((v - mean) ** 2 for v in d) / (n - 1)
    return math.log(a / b), math.sqrt(var / n), n


def table(args, runs):
    ref = runs[0][0]
    ref_beds, ref_cpu = load(args, ref)
    print("| run | rest speed m/s | contact fraction × | user CPU s (3 beds) | CPU vs reference | ln F_coarse (2 mm) "
          "| ln F_fine (1 mm) |")
    print("|---|---|---|---:|---:|---|---|")
    rows = {}
    for name, v, scale, _ in runs:
        beds, cpu = load(args, name)
        rows[name] = beds
        b = beds["binary"]
        cells = [f"{e['mean']:+.3f} ± {e['se']:.3f}" for e in b["ln_F"]]
        print(f"| {name} | {v:g} | {scale:g} | {cpu:.0f} | {cpu / ref_cpu:.2f} | {cells[0]} | {cells[1]} |")
    print()
    print(f"Against {ref}, packing by packing (same seeds): Δ ln k per bed and class, Δ ln F = "
          "Δ ln k(binary) − Δ ln k(mono); ± paired SE; in brackets the unpaired difference of ln F in combined SE.")
    print()
    print("| run | class | Δ ln k binary | Δ ln k mono | **Δ ln F (paired)** | in paired SE | "
          "Δ ln F unpaired (combined SE) |")
    print("|---|---|---|---|---|---:|---|")
    for v, _, _, _ in runs[1:]:
        for cls, name, mono in ((0, "coarse 2 mm", "mono-0"), (1, "fine 1 mm", "mono-1")):
            db = paired_log_ratio(rows[v]["binary"], ref_beds["binary"], cls)
            dm = paired_log_ratio(rows[v][mono], ref_beds[mono], cls)
            if not db or not dm:
                continue
            dF, se = db[0] - dm[0], math.hypot(db[1], dm[1])
            u_new, u_ref = rows[v]["binary"]["ln_F"][cls], ref_beds["binary"]["ln_F"][cls]
            du, use = u_new["mean"] - u_ref["mean"], math.hypot(u_new["se"], u_ref["se"])
            print(f"| {v} | {name} | {db[0]:+.3f} ± {db[1]:.3f} | {dm[0]:+.3f} ± {dm[1]:.3f} | "
                  f"**{dF:+.3f} ± {se:.3f}** | {dF / se:+.1f} | {du:+.3f} ({du / use:+.1f}) |")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--millkin-run", default=os.path.join(ROOT, "build", "engine", "millkin-run"))
    p.add_argument("--runs", nargs="+", default=["r2:0.002", "r5:0.005", "r10:0.01"],
                   help="NAME:REST_SPEED[:CONTACT_FRACTION_SCALE][:MILLKIN_RUN] each; the first is the reference")
    p.add_argument("--packings", type=int, default=12)
    p.add_argument("--work-dir", default="/tmp/millkin-settling-check")
    p.add_argument("--parallel", type=int, default=1, help="runs at once (each on one thread)")
    p.add_argument("--force", action="store_true", help="rerun levels whose JSON exists")
    p.add_argument("--table-only", action="store_true")
    args = p.parse_args()
    runs = [parse_run(r, args.millkin_run) for r in args.runs]
    os.makedirs(args.work_dir, exist_ok=True)
    if not args.table_only:
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.parallel) as pool:
            list(pool.map(lambda r: run_one(args, r), runs))
    table(args, runs)


if __name__ == "__main__":
    main()
