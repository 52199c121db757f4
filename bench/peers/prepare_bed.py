"""Step 1: make the shared settled bed once (LAMMPS, serial, deterministic for the seed).

usage: prepare_bed.py OUT_DIR   -> OUT_DIR/bed.txt (and OUT_DIR/settle/: the LAMMPS run it came from)
"""
import os
import sys

import numpy as np

import bed
import peer_run
import scene


def main(out_dir):
    out_dir = os.path.abspath(out_dir)
    settle_dir = os.path.join(out_dir, "settle")
    os.makedirs(settle_dir, exist_ok=True)
    radius = scene.PARTICLE_DIAMETER / 2.0
    positions, top = bed.random_loose_packing(scene.PARTICLE_COUNT, radius, scene.BOX_XY,
                                              scene.RSA_PACKING_FRACTION, scene.PACKING_SEED)
    count = len(positions)
    loose = os.path.join(settle_dir, "loose.data")
    bed.write_lammps_data(loose, positions, [radius] * count, [bed.PARTICLE_TYPE] * count,
                          [scene.GLASS["rho"]] * count, scene.BOX_XY, top * 1.2,
                          f"loose random column, seed {scene.PACKING_SEED}")

    dump = os.path.join(settle_dir, "settled.dump")
    glass = scene.GLASS
    particle_mass = scene.sphere_mass(scene.PARTICLE_DIAMETER, glass)
    variables = {
        "data": loose, "dump": dump, "E": glass["E"], "nu": glass["nu"],
        "cor": scene.SETTLE_RESTITUTION,  # preparation only; the impact maps e exactly
        "xgt": scene.lammps_tangential_damping_ratio(glass, glass), "mu": scene.FRICTION,
        "g": scene.GRAVITY, "dt": scene.SETTLE_DT, "skin": scene.NEIGHBOR_SKIN,
        "steps_fall": scene.SETTLE_STEPS * 3 // 4, "steps_rest": scene.SETTLE_STEPS // 4,
        "drag": particle_mass / 2.0e-3,  # relaxation time 2 ms
    }
    log, _ = peer_run.run_input("lmp", "lammps_settle.in", variables, settle_dir)
    positions, radii, _ = bed.read_lammps_dump(dump)
    velocities_note = "velocities are zero: every code starts the impact from rest"
    kinetic = _last_thermo_value(log.splitlines(), "c_ke")
    bed.write_bed_file(os.path.join(out_dir, "bed.txt"), positions, radii, np.zeros(len(radii), int), [
        "millkin peer benchmark bed: settled by LAMMPS (bench/peers/prepare_bed.py)",
        f"{len(radii)} glass spheres d = {scene.PARTICLE_DIAMETER} m, box {scene.BOX_XY} m periodic in x, y, "
        f"plate z = 0, seed {scene.PACKING_SEED}",
        f"kinetic energy at the end of settling {kinetic:.3e} J; {velocities_note}",
        f"top of bed {float(np.max(positions[:, 2] + radii)):.17g} m",
    ])
    print(f"bed: {len(radii)} particles, top {np.max(positions[:, 2] + radii) * 1e3:.3f} mm, "
          f"settled KE {kinetic:.3e} J -> {os.path.join(out_dir, 'bed.txt')}")


def _last_thermo_value(lines, column):
    """Value of a thermo column on the last thermo line of a LAMMPS log."""
    header, value = None, None
    for line in lines:
        words = line.split()
        if words[:1] == ["Step"]:
            header = words
        elif header and len(words) == len(header):
            try:
                value = float(words[header.index(column)])
            except ValueError:
                header = None
    return value


if __name__ == "__main__":
    main(sys.argv[1])
