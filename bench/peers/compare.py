"""Steps 3 and 4: agreement of the outcomes and the speed table, from OUT_DIR/runs/*/result.json.

usage: compare.py OUT_DIR   -> prints markdown, also written to OUT_DIR/report.md
Speed: median over repeats of the run-phase wall time (as each code reports it); particle-steps/s =
particles x steps / wall. Also the run phase's CPU time: the process's CPU time less that of the same
launch without steps (impact.py ... startup), less disturbed by other load than wall time is.
Agreement: peak bed kinetic energy (translational + rotational), the ball's rebound speed (its
largest upward vz) and its lowest z, as means over the repeats, which form an ensemble (repeat k
drops the ball k micrometres off centre in every code, see impact.py); and the bed KE history's RMS
difference to LAMMPS multi on the same drop, relative to the peak, and its largest relative
difference between 0.5 and 2 ms (the ball in the bed, before the pinch). The single-drop outcome is
chaotic (a few micrometres move the rebound by several percent), so codes are compared on the
ensemble means, with a 5% tolerance: the peers differ by a few percent between themselves too.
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
    "millkin-arch": ("millkin", "contact events off, built with -DMILLKIN_ARCH (not portable)"),
}


def load(out_dir):
    """({code: [timed runs]}, {code: its start-up run})."""
    runs, startup = {}, {}
    for path in sorted(glob.glob(os.path.join(out_dir, "runs", "*", "result.json"))):
        with open(path) as f:
            r = json.load(f)
        if r.get("startup"):
            startup[r["code"]] = r
        else:
            runs.setdefault(r["code"], []).append(r)
    return runs, startup


def outcome(history):
    t, ke, z, vz = (np.asarray(history[k], float) for k in ("t", "ke", "ball_z", "ball_vz"))
    return {"t": t, "ke": ke, "peak_ke": float(ke.max()), "rebound": float(vz.max()), "lowest_z": float(z.min())}


def rel(a, b):
    return (a - b) / abs(b)


def run_phase_cpu(run, startup):
    """Process CPU seconds of a run less those of the same launch without steps (None if unknown)."""
    if startup is None or run.get("cpu_s") is None:
        return None
    return run["cpu_s"] - startup["cpu_s"]


def speed_table(runs, startup):
    def medians(code):
        rs = runs[code]
        cpus = [run_phase_cpu(r, startup.get(code)) for r in rs]
        return (statistics.median(r["wall_s"] for r in rs), min(r["wall_s"] for r in rs),
                statistics.median(cpus) if None not in cpus else None)

    ref_wall, _, ref_cpu = medians(REFERENCE) if REFERENCE in runs else (None, None, None)
    lines = ["| code | setting | repeats | wall s (median) | wall s (best) | particle-steps/s (median wall) "
             "| ratio to LAMMPS multi (median wall) | run-phase CPU s (median) | ratio to LAMMPS multi (CPU) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for code in SETTINGS:
        if code not in runs:
            continue
        rs = runs[code]
        wall, best, cpu = medians(code)
        rate = statistics.median(r["particles"] * r["steps"] / r["wall_s"] for r in rs)
        ratio = f"{ref_wall / wall:.2f}" if ref_wall else "n/a"
        cpu_text = f"{cpu:.2f}" if cpu is not None else "n/a"
        cpu_ratio = f"{ref_cpu / cpu:.2f}" if cpu and ref_cpu else "n/a"
        name, setting = SETTINGS[code]
        lines.append(f"| {name} | {setting} | {len(rs)} | {wall:.2f} | {best:.2f} | {rate:.3g} | {ratio} "
                     f"| {cpu_text} | {cpu_ratio} |")
    shares = [r["cpu_share"] for rs in runs.values() for r in rs if r.get("cpu_share")]
    if shares:
        lines += ["", f"CPU share of its core that LAMMPS reported for its run phases: {min(shares):.0%} to "
                  f"{max(shares):.0%} (below 100%: the machine was busy with other work; the CPU-time "
                  "columns are the less disturbed measure)."]
    return lines


def agreement_table(runs):
    if REFERENCE not in runs:
        return ["(no LAMMPS multi run: nothing to compare against)"], True
    codes = [c for c in SETTINGS if c in runs]
    repeats = sorted(set.intersection(*(set(r["repeat"] for r in runs[c]) for c in codes)))
    by_repeat = {c: {r["repeat"]: outcome(r["history"]) for r in runs[c]} for c in codes}
    ensemble = {c: {key: [by_repeat[c][k][key] for k in repeats] for key in ("peak_ke", "rebound", "lowest_z")}
                for c in codes}
    mean = {c: {key: statistics.mean(v) for key, v in ensemble[c].items()} for c in codes}
    ref = mean[REFERENCE]
    lines = [f"Ensemble of {len(repeats)} drops (repeat k: ball k um off centre, the same in every code); "
             "mean [min, max] over the ensemble, difference of the means to LAMMPS multi:", "",
             "| code | setting | peak bed KE (mJ) | vs ref | ball rebound vz (m/s) | vs ref | lowest ball z (mm) "
             "| KE history RMS diff / peak, same drop | bed KE max diff before the pinch, same drop |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in codes:
        e, m = ensemble[c], mean[c]
        rms = [history_rms(by_repeat[c][k], by_repeat[REFERENCE][k]) for k in repeats]
        early = [early_difference(by_repeat[c][k], by_repeat[REFERENCE][k]) for k in repeats]
        name, setting = SETTINGS[c]
        lines.append(
            f"| {name} | {setting} | {m['peak_ke'] * 1e3:.3f} [{min(e['peak_ke']) * 1e3:.3f}, "
            f"{max(e['peak_ke']) * 1e3:.3f}] | {rel(m['peak_ke'], ref['peak_ke']):+.1%} "
            f"| {m['rebound']:.3f} [{min(e['rebound']):.3f}, {max(e['rebound']):.3f}] "
            f"| {rel(m['rebound'], ref['rebound']):+.1%} | {m['lowest_z'] * 1e3:.3f} "
            f"| {statistics.mean(rms):.1%} | {max(early):.2%} |")
    ok = True
    summary = []
    for key, label in (("peak_ke", "peak bed KE"), ("rebound", "ball rebound speed")):
        values = [mean[c][key] for c in codes]
        spread = (max(values) - min(values)) / abs(statistics.mean(values))
        single = [(max(e) - min(e)) / abs(statistics.mean(e)) for e in (ensemble[c][key] for c in codes)]
        ok = ok and spread <= TOLERANCE
        summary.append(f"- {label}: max relative difference of the ensemble means over all codes {spread:.1%} "
                       f"({'within' if spread <= TOLERANCE else 'OUTSIDE'} {TOLERANCE:.0%}); "
                       f"spread within one code's ensemble up to {max(single):.1%}")
    if any(mean[c]["rebound"] <= 0.0 for c in codes):
        ok = False
        summary.append("- a code's ball never moved upwards: no rebound within the run")
    return lines + [""] + summary, ok


def early_difference(o, ref, start=0.5e-3, end=2.0e-3):
    """Largest relative bed-KE difference from the ball's entry to 2 ms, before chaos has grown."""
    window = (ref["t"] >= start) & (ref["t"] <= end)
    ke_on_ref = np.interp(ref["t"][window], o["t"], o["ke"])
    return float(np.max(np.abs(ke_on_ref / ref["ke"][window] - 1.0)))


def history_rms(o, ref):
    """RMS of the bed KE difference over the common time span, relative to the reference's peak."""
    ke_on_ref = np.interp(ref["t"], o["t"], o["ke"])
    window = ref["t"] <= min(o["t"].max(), ref["t"].max())
    return float(np.sqrt(np.mean((ke_on_ref[window] - ref["ke"][window]) ** 2))) / ref["peak_ke"]


def main(out_dir):
    runs, startup = load(out_dir)
    first = next(iter(runs.values()))[0]
    with open(os.path.join(out_dir, "bed.txt"), "rb") as f:
        bed_hash = hashlib.sha256(f.read()).hexdigest()[:16]
    report = [f"Scene: {first['particles']} bodies (bed + ball), {first['steps']} steps; single core; "
              f"run phase only. Bed file sha256 {bed_hash}...", "", "Speed (median over repeats):", ""]
    report += speed_table(runs, startup)
    agreement, ok = agreement_table(runs)
    report += ["", "Agreement of the outcome:", ""] + agreement
    text = "\n".join(report) + "\n"
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write(text)
    print(text, end="")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
