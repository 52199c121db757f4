#!/usr/bin/env python3
"""Softening convergence of the mechanistic F (issue 10 §4; docs/study.md "Softening convergence of F").

The 50 % binary bed of examples/study-example.json (2 mm coarse + 1 mm fine glass, 1.5 g on 16 x 16 mm,
10 mm steel ball at 2 m/s, draft preset) and its two mono references, run through `millkin-run study` at
several `dem.youngs_modulus_scale` levels with everything else as the example (draft preset: dt x 1,
lateral x 1, settling at the level's own E, i.e. `settle_stiffness_scale` 1 as the preset gives; same
study seed at every level, so the same packing and impact seeds). Every bed gets exactly
`--packings` x `--impacts-per-packing` impacts (replicates min = max), so the SE of each bed is taken
over the same number of packings at every level.

For each level and energy definition the script writes the spec, runs
`OMP_NUM_THREADS=1 /usr/bin/time -f '%U %S' millkin-run study SPEC --json OUT --quiet` and keeps the
study JSON; then it prints a markdown table: level, packings, impacts, user CPU s, F and ln F +- SE of
both classes, and the pre-existing-contact shares of each bed (energy_balance.pre_existing_contacts).
Levels share one bed cache per level (MILLKIN_DATA_DIR=<work>/data-<level>), so a second energy
definition at a level reuses its packings (same beds, same impacts) and costs the impacts only; a
level whose JSON already exists in the work dir is not rerun (delete it, or use --force).

    python3 bench/study/softening_convergence.py --levels 1e-4,1e-3 --packings 12
    python3 bench/study/softening_convergence.py --levels 1e-3 --definitions elastic_work
    python3 bench/study/softening_convergence.py --table-only          # table from the JSONs already there

Smaller run (a check that it works: ~1 min of CPU): --levels 1e-4 --packings 4.
"""
import argparse
import math
import os

from binary_bed_runs import ROOT, binary_bed_spec, load_example, load_run, run_study


def spec_for(example, level, packings, per_packing, definition, partition):
    """The example's 50 % binary bed and its monos at E x level, energy by definition and partition."""
    spec = binary_bed_spec(example, packings, per_packing,
                           f"softening convergence (issue 10 §4): 50 % binary bed of study-example.json, "
                           f"E x {level:g}, {packings} packings x {per_packing} impacts, energy {definition}")
    spec["breakage"]["energy"] = {"definition": definition, "partition": partition}
    spec["dem"]["youngs_modulus_scale"] = level
    return spec


def run_one(args, level, definition):
    tag = f"E{level:g}__{definition}__{args.packings}x{args.impacts_per_packing}"
    spec = spec_for(load_example(), level, args.packings, args.impacts_per_packing, definition, args.partition)
    # One bed cache per level: a second definition reuses the level's packings and costs its impacts only.
    run_study(args.millkin_run, spec, args.work_dir, tag, os.path.join(args.work_dir, f"data-{level:g}"),
              nice=args.nice, force=args.force)
    return tag


def fmt(e, digits=3):
    if not e or e.get("mean") is None:
        return "—"
    se = e.get("se")
    return f"{e['mean']:.{digits}f} ± {se:.{digits}f}" if se is not None else f"{e['mean']:.{digits}f}"


def table(args, tags):
    rows = []
    for tag in tags:
        run = load_run(args.work_dir, tag)
        if run:
            rows.append((tag, *run))

    print("| E × | energy | packings (bin / mono c / mono f) | impacts per bed | user CPU s | F_coarse (2 mm) | "
          "F_fine (1 mm) | ln F_coarse | ln F_fine |")
    print("|---|---|---|---|---:|---|---|---|---|")
    for tag, s, beds, user, system, wall in rows:
        b = beds["binary"]
        level, definition = tag.split("__")[0][1:], tag.split("__")[1]
        pk = " / ".join(str(beds[k]["packings"]) for k in ("binary", "mono-0", "mono-1"))
        print(f"| {level} | {definition} | {pk} | {b['impacts']} | {user:.0f} | {fmt(b['F'][0])} | {fmt(b['F'][1])} "
              f"| {fmt(b['ln_F'][0])} | {fmt(b['ln_F'][1])} |")
    print()
    print("Energy balance per bed (means over the bed's impacts): collision energy per impact, and the share of")
    print("the elastic work / collision energy / dissipation in contacts that existed before the ball arrived.")
    print()
    print("| E × | energy | bed | p–p collisions per impact | collision energy mJ | attributed / collision | "
          "pre-existing: events | elastic-work share | collision-energy share | dissipated share |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for tag, s, beds, user, system, wall in rows:
        level, definition = tag.split("__")[0][1:], tag.split("__")[1]
        for name in ("binary", "mono-0", "mono-1"):
            e = beds[name]["energy_balance"]
            p = e["pre_existing_contacts"]
            cpi = beds[name]["analysis"]["collisions_per_impact"]
            pp = sum(v for k, v in cpi.items() if k.count("c") == 2 and "ball" not in k)
            print(f"| {level} | {definition} | {name} | {pp:.0f} | {1e3 * e['collision_energy_J']:.3f} | "
                  f"{e['attributed_over_collision']:.4f} | {p['events']:.0f} | {p['elastic_work_share']:.3f} | "
                  f"{p['collision_energy_share']:.3f} | {p['dissipated_share']:.3f} |")
    print()
    # Successive differences on ln F in units of the combined SE.
    by_def = {}
    for tag, s, beds, *_ in rows:
        level, definition = float(tag.split("__")[0][1:]), tag.split("__")[1]
        by_def.setdefault(definition, []).append((level, beds["binary"]))
    for definition, lst in by_def.items():
        lst.sort(key=lambda x: x[0])
        for (l0, b0), (l1, b1) in zip(lst, lst[1:]):
            parts = []
            for i, name in ((0, "coarse"), (1, "fine")):
                a, c = b0["ln_F"][i], b1["ln_F"][i]
                if a and c:
                    d = c["mean"] - a["mean"]
                    se = math.hypot(a["se"], c["se"])
                    parts.append(f"Δ ln F_{name} = {d:+.3f} ({d / se:+.1f} combined SE; "
                                 f"{d / c['se']:+.1f} SE of the stiffer level)")
            print(f"- {definition}: E × {l0:g} → {l1:g}: " + "; ".join(parts))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--millkin-run", default=os.path.join(ROOT, "build", "engine", "millkin-run"))
    p.add_argument("--levels", default="1e-4,1e-3,1e-2,1e-1", help="youngs_modulus_scale values, comma-separated")
    p.add_argument("--packings", type=int, default=12)
    p.add_argument("--impacts-per-packing", type=int, default=2)
    p.add_argument("--definitions", default="normal_kinetic", help="energy definitions, comma-separated")
    p.add_argument("--partition", default="compliance")
    p.add_argument("--work-dir", default="/tmp/millkin-softening")
    p.add_argument("--nice", type=int, default=0)
    p.add_argument("--force", action="store_true", help="rerun levels whose JSON exists")
    p.add_argument("--table-only", action="store_true", help="print the table from the JSONs in --work-dir")
    args = p.parse_args()
    os.makedirs(args.work_dir, exist_ok=True)
    levels = [float(x) for x in args.levels.split(",") if x]
    defs = [x for x in args.definitions.split(",") if x]
    tags = []
    if args.table_only:
        tags = sorted({f[len("study-"):-len(".json")] for f in os.listdir(args.work_dir)
                       if f.startswith("study-") and f.endswith(".json")},
                      key=lambda t: (t.split("__")[1], float(t.split("__")[0][1:])))
    else:
        for definition in defs:
            for level in levels:
                tags.append(run_one(args, level, definition))
    table(args, tags)


if __name__ == "__main__":
    main()
