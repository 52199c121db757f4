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
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def spec_for(example, level, packings, per_packing, definition, partition):
    """The example's scene, reduced to the 50 % binary bed (classes 2 mm and 1 mm) and its monos."""
    d = example["class_diameters"]
    spec = {
        "description": f"softening convergence (issue 10 §4): 50 % binary bed of study-example.json, "
                       f"E x {level:g}, {packings} packings x {per_packing} impacts, energy {definition}",
        "class_diameters": [d[0], d[-1]],
        "breakage": dict(example["breakage"]),
        "dem": dict(example["dem"]),
        "replicates": {"target_se_relative": 1e-6, "min": packings * per_packing,
                       "max": packings * per_packing},
        "beds": {"binary": [{"coarse": 0, "fine": 1, "fines_fractions": [0.5]}]},
        "executor": {"kind": "local", "workers": 1},
    }
    spec["breakage"]["energy"] = {"definition": definition, "partition": partition}
    spec["dem"]["youngs_modulus_scale"] = level
    spec["dem"]["impacts_per_packing"] = per_packing
    # Every impact simulated, so that a second definition's CPU column is its impacts' cost (packings reused).
    spec["dem"]["reuse_impacts"] = False
    return spec


def run_one(args, level, definition):
    tag = f"E{level:g}__{definition}__{args.packings}x{args.impacts_per_packing}"
    spec_path = os.path.join(args.work_dir, f"spec-{tag}.json")
    out_path = os.path.join(args.work_dir, f"study-{tag}.json")
    cpu_path = os.path.join(args.work_dir, f"cpu-{tag}.txt")
    if os.path.exists(out_path) and os.path.exists(cpu_path) and not args.force:
        return tag
    with open(os.path.join(ROOT, "examples", "study-example.json")) as f:
        example = json.load(f)
    with open(spec_path, "w") as f:
        json.dump(spec_for(example, level, args.packings, args.impacts_per_packing, definition,
                           args.partition), f, indent=1)
    env = dict(os.environ, OMP_NUM_THREADS="1",
               MILLKIN_DATA_DIR=os.path.join(args.work_dir, f"data-{level:g}"))
    cmd = ["/usr/bin/time", "-f", "%U %S %e", "-o", cpu_path]
    if args.nice:
        cmd += ["nice", "-n", str(args.nice)]
    cmd += [args.millkin_run, "study", spec_path, "--json", out_path + ".part", "--quiet"]
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    with open(os.path.join(args.work_dir, f"report-{tag}.txt"), "w") as report:
        r = subprocess.run(cmd, env=env, stdout=report)
    if r.returncode != 0:
        sys.exit(f"millkin-run failed ({r.returncode}) for {tag}")
    os.replace(out_path + ".part", out_path)
    return tag


def fmt(e, digits=3):
    if not e or e.get("mean") is None:
        return "—"
    se = e.get("se")
    return f"{e['mean']:.{digits}f} ± {se:.{digits}f}" if se is not None else f"{e['mean']:.{digits}f}"


def table(args, tags):
    rows = []
    for tag in tags:
        out_path = os.path.join(args.work_dir, f"study-{tag}.json")
        cpu_path = os.path.join(args.work_dir, f"cpu-{tag}.txt")
        if not os.path.exists(out_path):
            continue
        with open(out_path) as f:
            s = json.load(f)
        with open(cpu_path) as f:
            user, system, wall = (float(x) for x in f.read().split()[-3:])
        beds = {b["family"] if b["family"] != "mono" else f"mono-{b['mass_fractions'].index(1.0)}": b
                for b in s["beds"]}
        rows.append((tag, s, beds, user, system, wall))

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
