"""Cost per particle-step against bed size, millkin beside LAMMPS, on the peers' settled bed tiled K x K.

usage: /usr/bin/python3 bench/peers/scaling.py [OUT_DIR=bench/out/peers] [K,K,...=1,2,4,6] [STEPS=2000] [REPEATS=3]
  OUT_DIR/bed.txt is the peers' bed (made by prepare_bed.py, as run.sh does, when absent); MILLKIN_RUN as in
  run.sh (default build/engine/millkin-run, which must be built). Needs lmp (Debian lammps). Not part of CI.

The bed at rest under gravity (the ball held still 2 mm above it, so it never touches): every particle
does the same work at every K, so a cost per particle-step that grows with K is the memory system's
answer to a larger state, in either code. Both run on one core, alternately, repeat by repeat; the table
gives each code's median cost and its ratio to that code's own cheapest row.
"""
import os
import shutil
import statistics
import sys

import numpy as np

import bed
import impact
import millkin_scene
import prepare_bed
import scene

HOLD_GAP = 2.0e-3  # the ball's bottom this far above the bed's top: it falls ~20 um in 2 ms


def tiled(bed_path, k):
    positions, radii, classes = bed.read_bed_file(bed_path)
    shifts = [(a * scene.BOX_XY, b * scene.BOX_XY) for a in range(k) for b in range(k)]
    tiles = [positions + np.array([sx, sy, 0.0]) for sx, sy in shifts]
    return np.vstack(tiles), np.tile(radii, k * k), np.tile(classes, k * k)


def ball_above(positions, radii, box):
    top = float(np.max(positions[:, 2] + radii))
    return [box / 2.0, box / 2.0, top + scene.BALL_DIAMETER / 2.0 + HOLD_GAP]


def run_millkin(bed_path, run_dir, box, ball, steps):
    # held still, sampled once: no sampling cost to speak of, as LAMMPS below
    r = millkin_scene.run(bed_path, run_dir, ball, steps=steps, box=box, ball_speed=0.0, history_every=steps)
    return r["wall_s"], r["particles"], r["steps"]


def run_lammps(positions, radii, run_dir, box, ball, steps):
    data = os.path.join(run_dir, "scaling.data")
    count = len(radii)
    bed.write_lammps_data(data, np.vstack([positions, [ball]]), list(radii) + [scene.BALL_DIAMETER / 2.0],
                          [bed.PARTICLE_TYPE] * count + [bed.BALL_TYPE],
                          [scene.GLASS["rho"]] * count + [scene.STEEL["rho"]], box,
                          ball[2] + scene.BALL_DIAMETER, "tiled shared bed + resting ball")
    variables = impact.common_variables(data, os.path.join(run_dir, "history.txt"), count + 1, steps)
    variables.update(scene.lammps_model_variables(), neigh="multi", v=0.0, every=steps)
    result = impact.run_peer("lmp", "lammps_impact.in", variables, run_dir)
    return result["wall_s"], result["particles"] - 1, result["steps"], result["cpu_share"]


def main(out_dir="bench/out/peers", ks="1,2,4,6", steps="2000", repeats="3"):
    if shutil.which("lmp") is None:
        raise SystemExit("needs lmp (Debian lammps: MILLKIN_BENCH_DEPS=1 bash scripts/install-deps.sh)")
    if not os.access(millkin_scene.MILLKIN_RUN, os.X_OK):
        raise SystemExit(f"needs {millkin_scene.MILLKIN_RUN} (cmake --build build --target millkin-run, or set MILLKIN_RUN)")
    out_dir = os.path.abspath(out_dir)
    if not os.path.exists(os.path.join(out_dir, "bed.txt")):
        prepare_bed.main(out_dir)
    ks, steps, repeats = [int(k) for k in ks.split(",")], int(steps), int(repeats)
    cost = {code: {k: [] for k in ks} for code in ("millkin", "lammps-multi")}
    shares, particles = [], {}
    for rep in range(repeats):
        for k in ks:
            run_dir = os.path.join(out_dir, "scaling", f"K{k}-{rep}")
            os.makedirs(run_dir, exist_ok=True)
            positions, radii, classes = tiled(os.path.join(out_dir, "bed.txt"), k)
            box = k * scene.BOX_XY
            bed_path = os.path.join(run_dir, "bed.txt")
            bed.write_bed_file(bed_path, positions, radii, classes, [f"bench/peers bed tiled {k} x {k}"])
            ball = ball_above(positions, radii, box)
            wall, n, s = run_millkin(bed_path, run_dir, box, ball, steps)
            cost["millkin"][k].append(wall / (n * s))
            particles[k] = n
            wall, n_l, s_l, share = run_lammps(positions, radii, run_dir, box, ball, steps)
            if n_l != n or s_l != s:
                raise RuntimeError(f"LAMMPS ran {n_l} particles x {s_l} steps, millkin {n} x {s}")
            cost["lammps-multi"][k].append(wall / (n_l * s_l))
            shares.append(share)
            print(f"K = {k} ({n} particles) repeat {rep}: millkin {1e9 * cost['millkin'][k][-1]:.1f} ns, "
                  f"LAMMPS multi {1e9 * cost['lammps-multi'][k][-1]:.1f} ns per particle-step", file=sys.stderr)
    medians = {code: {k: statistics.median(v) for k, v in c.items()} for code, c in cost.items()}
    best = {code: min(m.values()) for code, m in medians.items()}
    print(f"Tiled peers' bed at rest, {steps} steps, one core, median of {repeats} alternated repeats "
          f"(LAMMPS CPU share {min(shares):.0%}–{max(shares):.0%}); run-phase wall per particle-step\n")
    print("| tiles | particles | millkin (ns) | millkin / its best | LAMMPS multi (ns) | LAMMPS / its best | LAMMPS / millkin |")
    print("|---|---|---|---|---|---|---|")
    for k in ks:
        m, l = medians["millkin"][k], medians["lammps-multi"][k]
        print(f"| {k} x {k} | {particles[k]} | {1e9 * m:.1f} | {m / best['millkin']:.2f} | {1e9 * l:.1f} | "
              f"{l / best['lammps-multi']:.2f} | {l / m:.2f} |")


if __name__ == "__main__":
    main(*sys.argv[1:5])
