"""Steps 3 and 4: agreement of the outcomes and the speed table, from OUT_DIR/runs/*/result.json.

usage: compare.py OUT_DIR   -> prints markdown, also written to OUT_DIR/report.md
Speed: median over repeats of the run-phase wall time; particle-steps/s = particles x steps / wall.
Agreement: peak bed kinetic energy (translational + rotational), the ball's rebound speed (its
largest upward vz) and its lowest z, each against LAMMPS multi, and the bed KE history's RMS
difference relative to the reference peak. Tolerance 5%: LAMMPS and LIGGGHTS differ by a few
percent between themselves (sliding rule, torque arm), and the ball leaves through a handful of
particles pinched against the plate, so the outcome is sensitive to round-off-level differences.
"""
import glob
import hashlib
import json
import os
import statistics
import sys

import numpy as np

REFERENCE = "lammps-multi"
TOLERANCE = 0.05
SETTINGS = {
    "lammps-multi": ("LAMMPS", "neighbor multi (per-type bins)"),
    "lammps-bin": ("LAMMPS", "neighbor bin"),
    "liggghts": ("LIGGGHTS 3.8", "neighbor bin"),
    "millkin": ("millkin", "contact events off"),
    "millkin-events": ("millkin", "contact events + aggregates on"),
}


def load(out_dir):
    runs = {}
    for path in sorted(glob.glob(os.path.join(out_dir, "runs", "*", "result.json"))):
        with open(path) as f:
            r = json.load(f)
        runs.setdefault(r["code"], []).append(r)
    return runs


def outcome(history):
    t, ke, z, vz = (np.asarray(history[k], float) for k in ("t", "ke", "ball_z", "ball_vz"))
    return {"t": t, "ke": ke, "peak_ke": float(ke.max()), "rebound": float(vz.max()), "lowest_z": float(z.min())}


def rel(a, b):
    return (a - b) / abs(b)


def speed_table(runs):
    ref_wall = statistics.median(r["wall_s"] for r in runs[REFERENCE]) if REFERENCE in runs else None
    lines = ["| code | setting | repeats | wall s (median) | particle-steps/s | ratio to LAMMPS multi |",
             "|---|---|---|---|---|---|"]
    for code in SETTINGS:
        if code not in runs:
            continue
        rs = runs[code]
        wall = statistics.median(r["wall_s"] for r in rs)
        rate = statistics.median(r["particles"] * r["steps"] / r["wall_s"] for r in rs)
        ratio = f"{ref_wall / wall:.2f}" if ref_wall else "n/a"
        name, setting = SETTINGS[code]
        lines.append(f"| {name} | {setting} | {len(rs)} | {wall:.2f} | {rate:.3g} | {ratio} |")
    return lines


def agreement_table(runs):
    if REFERENCE not in runs:
        return ["(no LAMMPS multi run: nothing to compare against)"], True
    ref = outcome(runs[REFERENCE][0]["history"])
    lines = ["| code | setting | peak bed KE (J) | vs ref | rebound vz (m/s) | vs ref | lowest ball z (mm) | vs ref "
             "| KE history RMS diff / peak |", "|---|---|---|---|---|---|---|---|---|"]
    outcomes = {}
    for code in SETTINGS:
        if code not in runs:
            continue
        o = outcome(runs[code][0]["history"])
        outcomes[code] = o
        ke_on_ref = np.interp(ref["t"], o["t"], o["ke"])
        window = ref["t"] <= min(o["t"].max(), ref["t"].max())
        rms = float(np.sqrt(np.mean((ke_on_ref[window] - ref["ke"][window]) ** 2))) / ref["peak_ke"]
        name, setting = SETTINGS[code]
        lines.append(f"| {name} | {setting} | {o['peak_ke']:.4g} | {rel(o['peak_ke'], ref['peak_ke']):+.1%} "
                     f"| {o['rebound']:.4f} | {rel(o['rebound'], ref['rebound']):+.1%} "
                     f"| {o['lowest_z'] * 1e3:.3f} | {rel(o['lowest_z'], ref['lowest_z']):+.1%} | {rms:.1%} |")
    ok = True
    summary = []
    for key, label in (("peak_ke", "peak bed KE"), ("rebound", "ball rebound speed")):
        values = [o[key] for o in outcomes.values()]
        spread = (max(values) - min(values)) / abs(statistics.mean(values))
        ok = ok and spread <= TOLERANCE
        summary.append(f"- max relative difference of the {label} over all codes: {spread:.1%} "
                       f"({'within' if spread <= TOLERANCE else 'OUTSIDE'} {TOLERANCE:.0%})")
    if any(o["rebound"] <= 0.0 for o in outcomes.values()):
        ok = False
        summary.append("- a code's ball never moved upwards: no rebound within the run")
    for code, rs in runs.items():
        kes = [r["history"]["ke"] for r in rs]
        if any(k != kes[0] for k in kes[1:]):
            summary.append(f"- {code}: repeats gave different histories (not deterministic)")
    return lines + [""] + summary, ok


def main(out_dir):
    runs = load(out_dir)
    first = next(iter(runs.values()))[0]
    with open(os.path.join(out_dir, "bed.txt"), "rb") as f:
        bed_hash = hashlib.sha256(f.read()).hexdigest()[:16]
    report = [f"Scene: {first['particles']} bodies (bed + ball), {first['steps']} steps; single core; "
              f"run phase only. Bed file sha256 {bed_hash}...", "", "Speed (median over repeats):", ""]
    report += speed_table(runs)
    agreement, ok = agreement_table(runs)
    report += ["", "Agreement of the outcome (first repeat of each; reference LAMMPS multi):", ""] + agreement
    text = "\n".join(report) + "\n"
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write(text)
    print(text, end="")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
