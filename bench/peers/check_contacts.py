"""Checks that the peers' inputs implement the scene's contact law, one contact at a time.

usage: check_contacts.py OUT_DIR     (a few seconds; exit status 1 when a check is off its tolerance)
Runs the very model files the impact uses (lammps_contact_model.in, liggghts_contact_model.in) on
two-body cases with known answers (method.md 3.3): Hertz maximum overlap of an elastic impact (0.5%)
and the restitution achieved for e = 0.5 (1%), for every pair the impact has. The oblique impact on
the plate is reported against its rigid-body sliding limit but not checked: the peers apply the
Coulomb cap differently (LAMMPS's wall caps at mu times another normal force than its pair style,
LIGGGHTS leaves the tangential damping outside the cap while sticking), and those differences are
what limits how closely the bed outcomes of the codes can agree. It also shows what LAMMPS's
fix wall/gran hertz/material would have given.
"""
import math
import os
import sys

import numpy as np

import peer_run
import scene

DT = 5.0e-8
STEPS = 6000
V = 1.0        # normal approach speed, m/s
V_T = 5.0      # tangential speed of the oblique case: well inside sliding (V_T / V >= 3.5 mu (1 + e))
FAR = 0.08     # where body 2 is parked when body 1 hits the plate

GLASS_SPHERE = {"type": 1, "d": scene.PARTICLE_DIAMETER, "material": scene.GLASS}
BALL = {"type": 2, "d": scene.BALL_DIAMETER, "material": scene.STEEL}


def pair_values(b1, b2):
    """(E*, R*, m*) for body 1 on body 2 (None: the glass plate)."""
    r1, m1 = b1["d"] / 2.0, scene.sphere_mass(b1["d"], b1["material"])
    if b2 is None:
        return scene.effective_modulus(b1["material"], scene.GLASS), r1, m1
    r2, m2 = b2["d"] / 2.0, scene.sphere_mass(b2["d"], b2["material"])
    return scene.effective_modulus(b1["material"], b2["material"]), r1 * r2 / (r1 + r2), m1 * m2 / (m1 + m2)


def hertz_max_overlap(E_star, R_star, m_star, v):
    """delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), method.md 3.3."""
    return (15.0 * m_star * v * v / (16.0 * E_star * math.sqrt(R_star))) ** 0.4


def run_case(out, code, b1, b2, restitution, vx1, wall_material=False, tag=""):
    """Thermo rows (step z1 z2 vx1 vz1 vz2 wy1) of one two-body run."""
    other = b2 if b2 is not None else GLASS_SPHERE
    z1 = FAR / 2.0 if b2 is not None else b1["d"] / 2.0 + 1e-7
    z2 = z1 - (b1["d"] + other["d"]) / 2.0 - 1e-7 if b2 is not None else FAR
    variables = {"type1": b1["type"], "d1": b1["d"], "rho1": b1["material"]["rho"], "z1": z1,
                 "type2": other["type"], "d2": other["d"], "rho2": other["material"]["rho"], "z2": z2,
                 "vx1": vx1, "vz1": V, "dt": DT, "steps": STEPS}
    if code == "lammps":
        variables.update(scene.lammps_model_variables(restitution), wall_material=int(wall_material))
        executable, template = "lmp", "lammps_contact.in"
    else:
        variables.update(scene.liggghts_model_variables(restitution))
        executable, template = "liggghts", "liggghts_contact.in"
    run_dir = os.path.join(out, f"{code}-{tag}")
    os.makedirs(run_dir, exist_ok=True)
    log, _ = peer_run.run_input(executable, template, variables, run_dir)
    rows, in_table = [], False
    for line in log.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            in_table = True
        elif in_table and len(words) == 7:
            try:
                rows.append([float(w) for w in words])
            except ValueError:
                in_table = False
        elif in_table and words[:2] == ["Loop", "time"]:
            in_table = False
    return np.array(rows)


def measured_overlap(rows, b1, b2):
    if b2 is None:
        return b1["d"] / 2.0 - rows[:, 1].min()
    return (b1["d"] + b2["d"]) / 2.0 - (rows[:, 1] - rows[:, 2]).min()


def measured_restitution(rows, b2):
    vz1, vz2 = rows[-1, 4], rows[-1, 5]
    return (vz1 - (vz2 if b2 is not None else 0.0)) / V


def main(out_dir):
    out = os.path.join(os.path.abspath(out_dir), "contacts")
    cases = [("glass sphere - plate", GLASS_SPHERE, None), ("glass - glass", GLASS_SPHERE, GLASS_SPHERE),
             ("steel ball - glass sphere", BALL, GLASS_SPHERE)]
    lines = ["| case | quantity | expected | LAMMPS | LIGGGHTS | tolerance |", "|---|---|---|---|---|---|"]
    ok = True

    def row(case, quantity, expected, values, tol, unit_scale=1.0, fmt="{:.5g}"):
        """tol None: reported, not checked."""
        nonlocal ok
        good = tol is None or all(abs(v - expected) <= tol * abs(expected) for v in values)
        ok = ok and good
        shown = [fmt.format(v * unit_scale) + f" ({(v - expected) / abs(expected):+.2%})" for v in values]
        limit = "reported" if tol is None else f"{tol:.1%}{'' if good else ' FAILED'}"
        lines.append(f"| {case} | {quantity} | {fmt.format(expected * unit_scale)} | {' | '.join(shown)} | {limit} |")

    for k, (name, b1, b2) in enumerate(cases):
        E_star, R_star, m_star = pair_values(b1, b2)
        overlaps = [measured_overlap(run_case(out, c, b1, b2, 1.0, 0.0, tag=f"{k}-elastic"), b1, b2)
                    for c in ("lammps", "liggghts")]
        row(name, "max overlap, e = 1 (um)", hertz_max_overlap(E_star, R_star, m_star, V), overlaps, 0.005, 1e6)
        rest = [measured_restitution(run_case(out, c, b1, b2, scene.RESTITUTION, 0.0, tag=f"{k}-damped"), b2)
                for c in ("lammps", "liggghts")]
        row(name, f"restitution for e = {scene.RESTITUTION}", scene.RESTITUTION, rest, 0.01)

    mu, e, radius = scene.FRICTION, scene.RESTITUTION, scene.PARTICLE_DIAMETER / 2.0
    assert V_T / V >= 3.5 * mu * (1.0 + e), "the oblique case must be in the sliding regime"
    oblique = [run_case(out, c, GLASS_SPHERE, None, e, V_T, tag="oblique") for c in ("lammps", "liggghts")]
    row("oblique on the plate (sliding)", "loss of v_t (m/s)", mu * (1.0 + e) * V,
        [V_T - r[-1, 3] for r in oblique], None)
    row("oblique on the plate (sliding)", "rebound spin (rad/s)", 5.0 * mu * (1.0 + e) * V / (2.0 * radius),
        [r[-1, 6] for r in oblique], None)

    E_star, R_star, m_star = pair_values(GLASS_SPHERE, None)
    as_material = measured_overlap(run_case(out, "lammps", GLASS_SPHERE, None, 1.0, 0.0, wall_material=True,
                                            tag="wall-material"), GLASS_SPHERE, None)
    expected = hertz_max_overlap(E_star, R_star, m_star, V)
    lines += ["", f"Not used, for the record: LAMMPS fix wall/gran with hertz/material gives a max overlap of "
              f"{as_material * 1e6:.4g} um ({(as_material - expected) / expected:+.1%}; E/(2(1-nu)) as E* gives "
              f"{hertz_max_overlap(E_star * (1 + scene.GLASS['nu']), R_star, m_star, V) * 1e6:.4g} um), "
              "hence the plate's plain hertz with explicit k_n, k_t."]
    print("\n".join(lines))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
