#!/usr/bin/env python3
"""Achieved restitution at the automatic time step, through the real millkin-run (issue 10 §4).

Runs glass-ball-on-plate.json (1 mm glass ball onto a glass plate, no gravity, automatic dt) for each input
e and PHASES initial gaps spread over one step (the contact's onset phase within a step), and prints the
rebound ratio v_z'/v_z: mean, min and max error over the phases, the dt and dt / t_c of the ball-plate
contact (t_c the Hertz elastic estimate, method.md §3.3; for the linear model pi sqrt(m/k)).
  usage: python3 bench/dem/restitution/measure.py [MILLKIN_RUN] [--model linear_spring_dashpot]
                                                   [--speed V] [--phases N] [--e 0.1,0.5] [--contact-fraction F]
"""
import argparse, json, math, os, subprocess, tempfile

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("run", nargs="?", default="build/engine/millkin-run")
ap.add_argument("--model", default="hertz_mindlin", choices=["hertz_mindlin", "linear_spring_dashpot"])
ap.add_argument("--speed", type=float, default=1.0, help="impact speed, m/s (the dt is chosen for >= 1 m/s)")
ap.add_argument("--phases", type=int, default=1, help="onset phases per e (1: the scene's own gap)")
ap.add_argument("--e", default="0.1,0.2,0.3,0.5,0.7,0.9,0.99")
ap.add_argument("--contact-fraction", type=float, default=None, help="time_step.contact_fraction (default 1/50)")
args = ap.parse_args()

base = json.load(open(os.path.join(here, "glass-ball-on-plate.json")))
base["bed"]["from_file"] = os.path.join(here, "bed-one.txt")
if args.model == "linear_spring_dashpot":
    base["contact_model"] = {"type": "linear_spring_dashpot", "stiffness": 1e5}
if args.contact_fraction:
    base["time_step"] = {"contact_fraction": args.contact_fraction}
glass = base["materials"]["glass"]
E, nu, rho = glass["youngs_modulus"], glass["poisson_ratio"], glass["density"]
R = 0.5 * base["ball"]["diameter"]
m = rho * 4.0 / 3.0 * math.pi * R ** 3
if args.model == "hertz_mindlin":
    E_star = 1.0 / (2.0 * (1.0 - nu * nu) / E)
    t_c = 2.868 * (m * m / (R * E_star ** 2 * args.speed)) ** 0.2
else:
    t_c = math.pi * math.sqrt(m / 1e5)


def run(scene):
    with tempfile.TemporaryDirectory() as d:
        sp, out = os.path.join(d, "s.json"), os.path.join(d, "o.json")
        json.dump(scene, open(sp, "w"))
        subprocess.run([args.run, "dem-impact", sp, "--json", out, "--quiet"], check=True,
                       env=dict(os.environ, OMP_NUM_THREADS="1"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return json.load(open(out))


print(f"{args.model}, {args.speed} m/s, {args.phases} onset phase(s), contact_fraction {args.contact_fraction or 0.02}, {args.run}\n")
print("| e in | e out (mean) | error mean | error min | error max | dt s | dt / t_c |")
print("|---:|---:|---:|---:|---:|---:|---:|")
for e in [float(x) for x in args.e.split(",")]:
    s = json.loads(json.dumps(base))
    s["interaction_default"]["restitution"] = e
    s["ball"]["velocity"] = [0, 0, -args.speed]
    s["end"] = {"max_time": 10 * t_c + 2e-6 / args.speed}
    s["record"] = {"history_every": 1000000}
    outs = []
    for k in range(args.phases):
        if args.phases > 1:
            dt = run(s)["dt"]
            s["ball"]["position"][2] = R + (k + 0.5) / args.phases * args.speed * dt + 2 * args.speed * dt
        r = run(s)
        outs.append(r["ball"]["final_velocity"][2] / args.speed)
    err = [100 * (x / e - 1) for x in outs]
    dt = r["dt"]
    print(f"| {e} | {sum(outs) / len(outs):.4f} | {sum(err) / len(err):+.2f} % | {min(err):+.2f} % | {max(err):+.2f} % "
          f"| {dt:.4g} | 1/{t_c / dt:.0f} |")
