"""What softening_convergence.py and settling_check.py share: the example's 50 % binary bed as a study spec,
one timed `millkin-run study` run of it, and its result read back.

The bed: examples/study-example.json reduced to its coarsest and finest class (2 mm + 1 mm glass) and the one
binary bed at 50 % fines, with its two monos; every bed exactly `packings` x `per_packing` impacts (replicates
min = max), one local worker, every impact simulated (so that a run's CPU is its own).
"""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def load_example():
    with open(os.path.join(ROOT, "examples", "study-example.json")) as f:
        return json.load(f)


def binary_bed_spec(example, packings, per_packing, description):
    d = example["class_diameters"]
    spec = {
        "description": description,
        "class_diameters": [d[0], d[-1]],
        "breakage": dict(example["breakage"]),
        "dem": dict(example["dem"]),
        "replicates": {"target_se_relative": 1e-6, "min": packings * per_packing, "max": packings * per_packing},
        "beds": {"binary": [{"coarse": 0, "fine": 1, "fines_fractions": [0.5]}]},
        "executor": {"kind": "local", "workers": 1},
    }
    spec["dem"]["impacts_per_packing"] = per_packing
    spec["dem"]["reuse_impacts"] = False
    return spec


def paths(work_dir, tag):
    return {k: os.path.join(work_dir, f"{k}-{tag}.{ext}")
            for k, ext in (("spec", "json"), ("study", "json"), ("cpu", "txt"), ("report", "txt"))}


def run_study(millkin_run, spec, work_dir, tag, data_dir, nice=0, force=False):
    """Writes spec-TAG.json and runs it on one thread under /usr/bin/time (cpu-TAG.txt: user, system, wall s),
    the study JSON to study-TAG.json, the text report to report-TAG.txt; the bed cache in data_dir. A tag whose
    JSON and CPU file exist is not run again unless force."""
    p = paths(work_dir, tag)
    if os.path.exists(p["study"]) and os.path.exists(p["cpu"]) and not force:
        return
    with open(p["spec"], "w") as f:
        json.dump(spec, f, indent=1)
    env = dict(os.environ, OMP_NUM_THREADS="1", MILLKIN_DATA_DIR=data_dir)
    cmd = ["/usr/bin/time", "-f", "%U %S %e", "-o", p["cpu"]]
    if nice:
        cmd += ["nice", "-n", str(nice)]
    cmd += [millkin_run, "study", p["spec"], "--json", p["study"] + ".part", "--quiet"]
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    with open(p["report"], "w") as report:
        r = subprocess.run(cmd, env=env, stdout=report)
    if r.returncode != 0:
        sys.exit(f"millkin-run failed ({r.returncode}) for {tag}")
    os.replace(p["study"] + ".part", p["study"])


def load_run(work_dir, tag):
    """(study JSON, its beds by "binary" / "mono-0" / "mono-1", user, system, wall CPU s), or None if not run."""
    p = paths(work_dir, tag)
    if not os.path.exists(p["study"]):
        return None
    with open(p["study"]) as f:
        s = json.load(f)
    with open(p["cpu"]) as f:
        user, system, wall = (float(x) for x in f.read().split()[-3:])
    beds = {b["family"] if b["family"] != "mono" else f"mono-{b['mass_fractions'].index(1.0)}": b for b in s["beds"]}
    return s, beds, user, system, wall
