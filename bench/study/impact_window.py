#!/usr/bin/env python3
"""When does an impact's breakage energy arrive? (issue 12 §3: can an impact end sooner?)

Runs one dem-impact scene with its event table twice, to the study's max_time (0.01 s) and to a longer one, and
reads, per class, the Vogel-Peukert excess sum_c (W_c,p - W_min)+ that k_i is made of (method.md §4.1-4.2: W of
each contact = its normal E_c = 1/2 m* v_n^2 shared by compliance, over the particle's mass), by the time each
contact began: how much arrives after the ball left, and how much the longer run adds.

    python3 bench/study/impact_window.py [--scene bench/study/paper-mixture-50-impact.json] [--x-w-min 0.002]
        [--long 0.04] [--millkin-run build/engine/millkin-run] [--out bench/out/study/impact-window]
About 4 min of one core for the paper-scale scene (155 s settling, cached after the first run; 49 s and 137 s of
impact). Needs numpy (/usr/bin/python3 on Debian). The scene's materials must be one particle material and one for
the ball and plate, as the study's scenes are.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np


def run(binary, scene, max_time, out):
    os.makedirs(out, exist_ok=True)
    s = json.load(open(scene))
    s["end"] = {"max_time": max_time}
    s["record"]["event_table"] = True
    path = f"{out}/scene-{max_time}.json"
    json.dump(s, open(path, "w"))
    result = f"{out}/result-{max_time}.json"
    if not os.path.exists(result):
        env = dict(os.environ, OMP_NUM_THREADS="1", MILLKIN_DATA_DIR=f"{out}/data")
        subprocess.run([binary, "dem-impact", path, "--json", f"{out}/summary-{max_time}.json", "--result", result, "--quiet"],
                       check=True, env=env, stdout=subprocess.DEVNULL)
    return s, json.load(open(result)), json.load(open(f"{out}/summary-{max_time}.json"))


def excess_by_class(scene, result, x_w_min):
    """Per bed class: (excess of each contact end of a particle of that class, the contact's start time)."""
    arr = next(a for a in result["arrays"] if a["name"] == "dem/events")
    ev = np.array(arr["values"]).reshape(-1, 13)
    kind, ca, cb, t0, vn, meff = ev[:, 0], ev[:, 3], ev[:, 4], ev[:, 5], ev[:, 7], ev[:, 8]
    mats = scene["materials"]
    comp = lambda m: (1 - m["poisson_ratio"] ** 2) / m["youngs_modulus"]
    particle = comp(mats[scene["classes"][0]["material"]])
    body = comp(mats[scene["ball"]["material"]])
    plate = comp(mats[scene["bed"]["plate_material"]])
    e_c = 0.5 * meff * vn ** 2
    out = {}
    for k, c in enumerate(scene["classes"]):
        x = c["diameter"]
        m = mats[c["material"]]["density"] * np.pi / 6 * x ** 3
        parts = [(ca, 0.5, kind == 1), (cb, 0.5, kind == 1),                     # particle-particle: equal shares
                 (cb, particle / (particle + body), kind == 0),                    # ball-particle: the particle is b
                 (ca, particle / (particle + plate), kind == 2)]                   # particle-plate
        exc, start = [], []
        for cls, share, sel in parts:
            s = sel & (cls == k)
            exc.append(np.maximum(share * e_c[s] / m - x_w_min / x, 0.0))
            start.append(t0[s])
        out[k] = (np.concatenate(exc), np.concatenate(start))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="bench/study/paper-mixture-50-impact.json")
    ap.add_argument("--x-w-min", type=float, default=0.002, help="J m/kg (examples/study-paper-standard.json)")
    ap.add_argument("--short", type=float, default=0.01, help="the study's max_time, s")
    ap.add_argument("--long", type=float, default=0.04, help="s")
    ap.add_argument("--millkin-run", default="build/engine/millkin-run")
    ap.add_argument("--out", default="bench/out/study/impact-window")
    a = ap.parse_args()
    s_short, r_short, sum_short = run(a.millkin_run, a.scene, a.short, a.out)
    s_long, r_long, sum_long = run(a.millkin_run, a.scene, a.long, a.out)
    vz = np.array(sum_short["history"]["ball_vz"]); t = np.array(sum_short["history"]["t"])
    rebound = t[np.argmax(vz > 0)] if (vz > 0).any() else float("nan")
    print(f"scene {a.scene}: {sum_short['particles']} particles; the ball moves up from t = {rebound * 1e3:.2f} ms "
          f"(history every {sum_short['history']['t'][1] * 1e3:.2f} ms); bed kinetic energy at {a.short} s "
          f"{sum_short['history']['ke'][-1]:.3g} J, at {a.long} s {sum_long['history']['ke'][-1]:.3g} J")
    print(f"impact wall: {sum_short['performance']['wall_s']:.1f} s to {a.short} s, {sum_long['performance']['wall_s']:.1f} s to {a.long} s (one thread)")
    short, long = excess_by_class(s_short, r_short, a.x_w_min), excess_by_class(s_long, r_long, a.x_w_min)
    marks = [rebound, rebound + 0.5e-3, rebound + 1e-3, rebound + 2e-3, a.short]
    print("| class | excess to %g s (J/kg) | to %g s | ratio | contacts with excess (short / long) | "
          "%% of the short run's excess from contacts starting after: %s |" % (a.short, a.long, ", ".join(f"{m * 1e3:.1f} ms" for m in marks[:-1])))
    print("|---|---:|---:|---:|---:|---|")
    for k, c in enumerate(s_short["classes"]):
        es, ts = short[k]; el, tl = long[k]
        after = " / ".join(f"{100 * es[ts > m].sum() / es.sum():.1f}" for m in marks[:-1])
        print(f"| {c['diameter'] * 1e3:g} mm | {es.sum():.4g} | {el.sum():.4g} | {el.sum() / es.sum():.4f} | "
              f"{(es > 0).sum()} / {(el > 0).sum()} | {after} |")


if __name__ == "__main__":
    sys.exit(main())
