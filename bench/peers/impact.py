"""Step 2: one timed ball impact on the shared bed, in one code.

usage: impact.py OUT_DIR CODE REPEAT [startup]
  CODE = lammps-multi | lammps-bin | liggghts | millkin | millkin-events (contact events recorded)
         | millkin-arch (events off, the binary in $MILLKIN_RUN_ARCH: a build with -DMILLKIN_ARCH=...)
Writes OUT_DIR/runs/CODE-REPEAT/result.json: wall_s (run phase only), steps, particles and the
history (t, bed kinetic energy, ball z and vz).
Repeat k drops the ball k micrometres off centre (in x), the same in every code: the outcome of the
impact is chaotic (the ball leaves through a few particles pinched against the plate), so the
repeats are also an ensemble whose spread shows how closely any two codes can agree.
"""
import json
import os
import re
import sys
import time

import numpy as np

import bed
import peer_run
import scene

LOOP_TIME = re.compile(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
CPU_SHARE = re.compile(r"([\d.]+)% CPU use with")


def ball_start(positions, radii, x_offset=0.0):
    """Centre of the box (shifted by x_offset), the ball's bottom BALL_GAP above the highest particle."""
    top = float(np.max(positions[:, 2] + radii))
    return [scene.BOX_XY / 2.0 + x_offset, scene.BOX_XY / 2.0, top + scene.BALL_DIAMETER / 2.0 + scene.BALL_GAP]


def write_impact_data(bed_path, data_path, x_offset=0.0):
    """Bed + ball as a LAMMPS/LIGGGHTS data file; returns the ball's atom id."""
    positions, radii, _ = bed.read_bed_file(bed_path)
    ball = ball_start(positions, radii, x_offset)
    count = len(radii)
    z_top = ball[2] + 2.0 * scene.BALL_DIAMETER  # room for the rebound
    bed.write_lammps_data(data_path,
                          np.vstack([positions, [ball]]),
                          list(radii) + [scene.BALL_DIAMETER / 2.0],
                          [bed.PARTICLE_TYPE] * count + [bed.BALL_TYPE],
                          [scene.GLASS["rho"]] * count + [scene.STEEL["rho"]],
                          scene.BOX_XY, z_top, "shared bed + ball")
    return count + 1


def common_variables(data, hist, ball_id, steps):
    return {"data": data, "hist": hist, "g": scene.GRAVITY, "dt": scene.DT, "skin": scene.NEIGHBOR_SKIN,
            "v": scene.IMPACT_SPEED, "ball": ball_id, "steps": steps, "every": scene.HISTORY_EVERY}


def run_peer(executable, template, variables, run_dir):
    log, cpu_s = peer_run.run_input(executable, template, variables, run_dir)
    loops = LOOP_TIME.findall(log)
    cpu = CPU_SHARE.findall(log)  # LAMMPS only: how much of a core the run phase got on a shared machine
    wall, procs, steps, atoms = loops[-1]
    if int(procs) != 1:
        raise RuntimeError(f"{executable} ran on {procs} processes; the benchmark is per core")
    result = {"wall_s": float(wall), "cpu_s": cpu_s, "steps": int(steps), "particles": int(atoms), "threads": 1,
              "cpu_share": float(cpu[-1]) / 100.0 if cpu else None}
    if int(steps) == 0:
        return result
    rows = np.loadtxt(variables["hist"], comments="#", ndmin=2)
    return {**result,
            # ke: the bed's kinetic energy, translational + rotational (as millkin reports it)
            "history": {"t": rows[:, 0].tolist(), "ke": (rows[:, 1] + rows[:, 2]).tolist(),
                        "ke_translational": rows[:, 1].tolist(), "ball_z": rows[:, 3].tolist(),
                        "ball_vz": rows[:, 4].tolist()}}


def ball_offset(repeat):
    return 1e-6 * int(repeat)


def run_lammps(neigh, bed_path, run_dir, x_offset, steps):
    data = os.path.join(run_dir, "impact.data")
    variables = common_variables(data, os.path.join(run_dir, "history.txt"),
                                 write_impact_data(bed_path, data, x_offset), steps)
    variables.update(scene.lammps_model_variables(), neigh=neigh)
    return run_peer("lmp", "lammps_impact.in", variables, run_dir)


def run_liggghts(bed_path, run_dir, x_offset, steps):
    data = os.path.join(run_dir, "impact.data")
    variables = common_variables(data, os.path.join(run_dir, "history.txt"),
                                 write_impact_data(bed_path, data, x_offset), steps)
    variables.update(scene.liggghts_model_variables())
    return run_peer("liggghts", "liggghts_impact.in", variables, run_dir)


def main(out_dir, code, repeat, startup=None):
    """startup = 'startup': the same launch with no steps (1 for millkin, which needs one), whose CPU
    time is the start-up cost that compare.py takes off each run's process CPU time."""
    out_dir = os.path.abspath(out_dir)
    bed_path = os.path.join(out_dir, "bed.txt")
    steps = scene.IMPACT_STEPS
    if startup == "startup":
        steps, repeat = 0, "startup"
    run_dir = os.path.join(out_dir, "runs", f"{code}-{repeat}")
    os.makedirs(run_dir, exist_ok=True)
    started = time.time()
    offset = ball_offset(0 if steps == 0 else repeat)
    if code in ("lammps-multi", "lammps-bin"):
        result = run_lammps(code.split("-")[1], bed_path, run_dir, offset, steps)
    elif code == "liggghts":
        result = run_liggghts(bed_path, run_dir, offset, steps)
    elif code in ("millkin", "millkin-events", "millkin-arch"):
        import millkin_scene
        result = millkin_scene.run(bed_path, run_dir, ball_start(*bed.read_bed_file(bed_path)[:2], offset),
                                   record_events=code == "millkin-events", steps=max(steps, 1),
                                   binary=os.environ["MILLKIN_RUN_ARCH"] if code == "millkin-arch" else None)
    else:
        raise SystemExit(f"unknown code {code!r}")
    result.update({"code": code, "repeat": repeat if steps == 0 else int(repeat), "ball_x_offset": offset,
                   "startup": steps == 0})
    with open(os.path.join(run_dir, "result.json"), "w") as f:
        json.dump(result, f)
    print(f"{code} #{repeat}: run phase {result['wall_s']:.2f} s "
          f"({time.time() - started:.1f} s with start-up), {result['particles']} particles, {result['steps']} steps")


if __name__ == "__main__":
    main(*sys.argv[1:5])
