#!/usr/bin/env python3
"""Speed versus accuracy of the mechanistic F (docs/study.md): one binary bed (2 mm + 1 mm, 50 % fines)
and its two mono references, run through `millkin-run study` with one knob changed at a time
(replicates, E softening, time step, lateral bed size, impacts per packing, bed settling) and the fidelity
presets.
Prints a markdown table: F_coarse, F_fine (mean ± standard error), impacts, wall and CPU time of the sweep
(CPU = user + system of millkin-run: the small beds step on one thread, so it is the one-core cost and does
not depend on the machine's load).
Each variant gets a fresh bed cache, so its cost includes settling its beds.

    python3 bench/study/speed_accuracy.py [--millkin-run build/engine/millkin-run] [--only NAME ...] [--seed N]
"""
import argparse
import copy
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

BASE = {
    "class_diameters": [0.002, 0.001],
    "breakage": {"f_mat": 1.0, "x_w_min": 0.0005},
    "dem": {
        "ball": {"diameter": 0.01, "impact_speed": 2.0},
        "lateral_size": 0.016, "bed_mass": 0.0015, "max_time": 0.008,
        "fidelity": "draft", "seed": 11,
    },
    "replicates": {"target_se_relative": 0.001, "min": 6, "max": 6},
    "beds": {"binary": [{"coarse": 0, "fine": 1, "fines_fractions": [0.5]}]},
}


def variant(name, dem=None, replicates=None, breakage=None):
    spec = copy.deepcopy(BASE)
    spec["dem"].update(dem or {})
    spec["breakage"].update(breakage or {})
    spec["replicates"].update(replicates or {})
    return name, spec


VARIANTS = [
    variant("reps-3", replicates={"min": 3, "max": 3}),
    variant("reps-6 (base: draft, E x1e-4, dt x1, L 16 mm, 4 impacts/packing)"),
    variant("reps-12", replicates={"min": 12, "max": 12}),
    variant("E x3e-4", dem={"youngs_modulus_scale": 3e-4}),
    variant("E x1e-3", dem={"youngs_modulus_scale": 1e-3}),
    variant("dt x0.5", dem={"dt_fraction": 0.5}),
    variant("L x1.5 (same height)", dem={"lateral_scale": 1.5}),
    variant("1 impact/packing", dem={"impacts_per_packing": 1}),
    variant("settle softened (E x0.1, then relaxed)", dem={"settle_stiffness_scale": 0.1}),
    variant("contacts: ball_particle only", breakage={"contacts": ["ball_particle"]}),
    variant("contacts: no particle_plate", breakage={"contacts": ["ball_particle", "particle_particle"]}),
    variant("energy: elastic_work", breakage={"energy": "elastic_work"}),
    variant("preset draft", dem={"fidelity": "draft"}, replicates=None),
    variant("preset standard", dem={"fidelity": "standard"}),
    variant("preset standard, settle unsoftened", dem={"fidelity": "standard", "settle_stiffness_scale": 1.0}),
    variant("preset reference", dem={"fidelity": "reference"}),  # hours on one core: run it only with --only
    # Reference with its own stopping rule is hours here; this row measures its cost per replicate and F.
    variant("reference knobs, 3 replicates per bed", dem={"fidelity": "reference"}, replicates={"min": 3, "max": 3}),
]
# The presets choose their own replicate rule: drop the fixed counts for those rows.
for name, spec in VARIANTS:
    if name.startswith("preset"):
        del spec["replicates"]


def fmt(e):
    if e is None:
        return "—"
    se = e.get("se")
    return f"{e['mean']:.3f} ± {se:.3f}" if se is not None else f"{e['mean']:.3f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--millkin-run", default="build/engine/millkin-run")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--json-dir", default=None, help="keep each variant's summary here")
    ap.add_argument("--seed", type=int, default=None, help="DEM seed of every row (default: BASE's 11)")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="millkin-study-bench-")
    rows = []
    for name, spec in VARIANTS:
        if args.only and not any(o in name for o in args.only):
            continue
        cache = os.path.join(work, "beds")
        shutil.rmtree(cache, ignore_errors=True)
        spec["dem"]["bed_cache_dir"] = cache
        if args.seed is not None:
            spec["dem"]["seed"] = args.seed
        spec_path = os.path.join(work, "spec.json")
        out_path = os.path.join(work, "out.json")
        with open(spec_path, "w") as f:
            json.dump(spec, f)
        t0 = time.time()
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([args.millkin_run, "study", spec_path, "--json", out_path, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        wall = time.time() - t0
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)  # load-independent cost
        with open(out_path) as f:
            s = json.load(f)
        if args.json_dir:
            os.makedirs(args.json_dir, exist_ok=True)
            slug = "".join(c if c.isalnum() else "_" for c in name)[:40]
            shutil.copy(out_path, os.path.join(args.json_dir, slug + ".json"))
        binary = next(b for b in s["beds"] if b["family"] == "binary")
        rows.append((name, fmt(binary["F"][0]), fmt(binary["F"][1]), s["performance"]["impacts"], wall, cpu,
                     s["settings"]["youngs_modulus_scale"], s["settings"]["dt_fraction"]))
        print(f"done: {name} ({wall:.0f} s wall, {cpu:.0f} s CPU)", file=sys.stderr, flush=True)
    print("| variant | F_coarse (2 mm) | F_fine (1 mm) | impacts | wall s | CPU s |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.0f} | {r[5]:.0f} |")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
