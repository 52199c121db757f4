"""The one ball-impact scene shared by millkin, LAMMPS and LIGGGHTS (SI units).

Every number the three codes see comes from here, so the scenes cannot drift apart.
The contact law is Hertz-Mindlin no-slip (method.md section 3.1); this module also maps
it onto each peer's own parameters (see lammps_tsuji_restitution).
"""
import math
import os

# Materials. E is softened about 700x from real glass / steel so that dt is practical;
# both materials share one Poisson ratio so that every pair has the same ratio of
# tangential to normal damping (LAMMPS sets it with one number, x_gamma_t).
GLASS = {"name": "glass", "E": 1.0e8, "nu": 0.3, "rho": 2500.0}
STEEL = {"name": "steel", "E": 3.0e8, "nu": 0.3, "rho": 7800.0}

RESTITUTION = 0.5        # every pair: particle-particle, ball-particle, particle-plate
FRICTION = 0.3           # sliding friction, every pair; no rolling resistance

PARTICLE_DIAMETER = 2.0e-3
PARTICLE_COUNT = 5000
BALL_DIAMETER = 20.0e-3
IMPACT_SPEED = 2.0       # m/s, straight down, at the centre of the bed
BALL_GAP = 0.1e-3        # initial gap between the ball and the top of the bed

BOX_XY = 60.0e-3         # lateral period (x and y), plate at z = 0
GRAVITY = 9.81

DT = 1.0e-6              # same time step in all three codes
IMPACT_STEPS = 10000
HISTORY_EVERY = 20       # steps between history samples
NEIGHBOR_SKIN = 0.2e-3   # 0.1 particle diameters, the same in all three codes

# Bed preparation (LAMMPS): random sequential addition into a tall box, then settling.
PACKING_SEED = 20261213
SETTLE_DT = 5.0e-6
SETTLE_STEPS = 40000
SETTLE_RESTITUTION = 0.1  # LAMMPS 'cor' while settling: a lossy bed settles faster
RSA_PACKING_FRACTION = 0.25


def effective_modulus(m1, m2):
    """E* of a pair, method.md 3.1."""
    return 1.0 / ((1.0 - m1["nu"] ** 2) / m1["E"] + (1.0 - m2["nu"] ** 2) / m2["E"])


def effective_shear_modulus(m1, m2):
    """G* of a pair, method.md 3.1."""
    return 1.0 / (2.0 * (2.0 - m1["nu"]) * (1.0 + m1["nu"]) / m1["E"]
                  + 2.0 * (2.0 - m2["nu"]) * (1.0 + m2["nu"]) / m2["E"])


def beta_of_restitution(e):
    """beta = ln e / sqrt(ln^2 e + pi^2), method.md 3.1 (negative for e < 1)."""
    return math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)


def hertz_damping_alpha(e):
    """Tsuji-form coefficient alpha in F_d = alpha sqrt(m* k) delta^(1/4) v, k = 4/3 E* sqrt(R*).

    method.md 3.1: 2 sqrt(5/6) beta sqrt(S_n m*) equals this with alpha = sqrt(5) |beta|.
    This is what millkin and LIGGGHTS apply for a restitution input e.
    """
    return math.sqrt(5.0) * abs(beta_of_restitution(e))


def lammps_tsuji_alpha(cor):
    """The polynomial LAMMPS pair granular applies for 'damping tsuji' with input cor (Tsuji 1992 fit)."""
    return (1.2728 - 4.2783 * cor + 11.087 * cor ** 2 - 22.348 * cor ** 3
            + 27.467 * cor ** 4 - 18.022 * cor ** 5 + 4.8218 * cor ** 6)


def lammps_tsuji_restitution(e):
    """The 'cor' to give LAMMPS so that its Tsuji damping equals millkin's for restitution e.

    LAMMPS maps cor to alpha with Tsuji's fit, millkin and LIGGGHTS with sqrt(5)|beta|; the
    two differ (alpha 0.34 vs 0.48 at e = 0.5), so the same 'e' would not be the same scene.
    Bisection on the fit, which decreases monotonically on (0, 1).
    """
    if e == 1.0:
        return 1.0  # Tsuji's fit gives alpha(1) = 3e-4, the nearest LAMMPS gets to undamped
    target = hertz_damping_alpha(e)
    if not lammps_tsuji_alpha(1.0) < target < lammps_tsuji_alpha(0.0):
        raise ValueError(f"restitution {e}: alpha {target:.4f} is outside what LAMMPS tsuji can express")
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if lammps_tsuji_alpha(mid) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def lammps_tangential_damping_ratio(m1, m2):
    """x_gamma_t = eta_t / eta_n = sqrt(S_t / S_n) = sqrt(4 G* / E*) (method.md 3.1 damping in both)."""
    return math.sqrt(4.0 * effective_shear_modulus(m1, m2) / effective_modulus(m1, m2))


def sphere_mass(diameter, material):
    return material["rho"] * math.pi * diameter ** 3 / 6.0


def lammps_model_variables(restitution=RESTITUTION):
    """The -var values of lammps_contact_model.in for this scene."""
    return {
        "model": _here("lammps_contact_model.in"),
        "E1": GLASS["E"], "E2": STEEL["E"], "nu": GLASS["nu"], "mu": FRICTION,
        "E12": 2.0 * GLASS["E"] * STEEL["E"] / (GLASS["E"] + STEEL["E"]),
        "cor": lammps_tsuji_restitution(restitution),
        "xgt": lammps_tangential_damping_ratio(GLASS, STEEL),
        "kn_wall": 4.0 / 3.0 * effective_modulus(GLASS, GLASS),
        "kt_wall": 8.0 * effective_shear_modulus(GLASS, GLASS),
    }


def liggghts_model_variables(restitution=RESTITUTION):
    """The -var values of liggghts_contact_model.in for this scene."""
    return {"model": _here("liggghts_contact_model.in"), "E1": GLASS["E"], "E2": STEEL["E"],
            "nu": GLASS["nu"], "mu": FRICTION, "e": restitution}


def _here(name):
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), name)
