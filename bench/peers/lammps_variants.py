"""Which LAMMPS setting is its fastest on the benchmark scene (so that the ratio is against its best).

usage: lammps_variants.py OUT_DIR      (needs OUT_DIR/bed.txt; 4 LAMMPS runs of the centred drop)
Variants of lammps_impact.in with neighbor multi: communication by collection with reduce/multi
and newton on (what impact.py runs), without reduce/multi, single-cutoff communication, newton off.
Reports the loop's wall time, the CPU share LAMMPS saw, and their product (CPU seconds of the loop).
"""
import os
import re
import sys

import impact
import peer_run
import scene

COMM_MULTI = "comm_modify mode multi vel yes reduce/multi"
VARIANTS = {
    "multi, comm multi reduce/multi, newton on (used)": lambda s: s,
    "multi, comm multi, newton on": lambda s: s.replace(COMM_MULTI, "comm_modify mode multi vel yes"),
    "multi, comm single, newton on": lambda s: s.replace(COMM_MULTI, "comm_modify vel yes"),
    "multi, comm multi, newton off": lambda s: s.replace(COMM_MULTI, "comm_modify mode multi vel yes").replace(
        "read_data       ${data}", "newton          off\nread_data       ${data}"),
}


def main(out_dir):
    out_dir = os.path.abspath(out_dir)
    with open(os.path.join(peer_run.HERE, "lammps_impact.in")) as f:
        template = f.read()
    print("| LAMMPS setting | loop wall s | CPU share | loop CPU s |\n|---|---|---|---|")
    for k, (name, edit) in enumerate(VARIANTS.items()):
        run_dir = os.path.join(out_dir, "variants", str(k))
        os.makedirs(run_dir, exist_ok=True)
        variant = os.path.join(run_dir, "impact.in")
        with open(variant, "w") as f:
            f.write(edit(template))
        data = os.path.join(run_dir, "impact.data")
        variables = impact.common_variables(data, os.path.join(run_dir, "history.txt"),
                                            impact.write_impact_data(os.path.join(out_dir, "bed.txt"), data),
                                            scene.IMPACT_STEPS)
        variables.update(scene.lammps_model_variables(), neigh="multi")
        log, _ = peer_run.run_input("lmp", variant, variables, run_dir)
        wall = float(impact.LOOP_TIME.findall(log)[-1][0])
        share = float(re.findall(r"([\d.]+)% CPU use with", log)[-1]) / 100.0
        print(f"| {name} | {wall:.2f} | {share:.0%} | {wall * share:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1])
