"""Bed geometry files: the loose initial packing, the shared bed file, the peers' data files.

The shared bed file is what all three codes start from: '#' comment lines, then
'x y z radius class' per particle (SI, class 0-based).
"""
import math

import numpy as np

PARTICLE_TYPE = 1  # LAMMPS / LIGGGHTS atom type of bed particles
BALL_TYPE = 2


def random_loose_packing(count, radius, box_xy, packing_fraction, seed):
    """Random sequential addition of equal spheres, laterally periodic, above the plate.

    Deterministic for a seed. Returns (positions, top of the column); LAMMPS then settles it.
    """
    height = count * (4.0 / 3.0) * math.pi * radius ** 3 / (packing_fraction * box_xy ** 2)
    rng = np.random.default_rng(seed)
    cells_xy = int(box_xy // (2.0 * radius))
    cell_xy = box_xy / cells_xy
    cell_z = 2.0 * radius
    grid = {}
    placed = []

    def fits(p, c):
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    key = ((c[0] + dx) % cells_xy, (c[1] + dy) % cells_xy, c[2] + dz)
                    for other in grid.get(key, ()):
                        d = p - placed[other]
                        d[:2] -= box_xy * np.round(d[:2] / box_xy)  # periodic minimum image
                        if d @ d < (2.0 * radius) ** 2:
                            return False
        return True

    while len(placed) < count:
        p = rng.uniform([0.0, 0.0, radius], [box_xy, box_xy, radius + height])
        c = (int(p[0] // cell_xy) % cells_xy, int(p[1] // cell_xy) % cells_xy, int(p[2] // cell_z))
        if fits(p, c):
            grid.setdefault(c, []).append(len(placed))
            placed.append(p)
    return np.array(placed), height + 2.0 * radius


def write_lammps_data(path, positions, radii, types, densities, box_xy, z_top, comment):
    """A LAMMPS 'atom_style sphere' / LIGGGHTS 'granular' data file (id type diameter density x y z)."""
    with open(path, "w") as f:
        f.write(f"# {comment}\n\n{len(positions)} atoms\n{max(types)} atom types\n\n")
        f.write(f"0 {box_xy:.17g} xlo xhi\n0 {box_xy:.17g} ylo yhi\n0 {z_top:.17g} zlo zhi\n\nAtoms\n\n")
        for i, (p, r, t, rho) in enumerate(zip(positions, radii, types, densities), start=1):
            f.write(f"{i} {t} {2.0 * r:.17g} {rho:.17g} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")


def read_lammps_dump(path):
    """Last frame of a 'custom id type radius x y z' dump, sorted by id: (positions, radii, types)."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    columns = lines[start].split()[2:]
    rows = np.array([[float(v) for v in line.split()] for line in lines[start + 1:] if line.strip()])
    rows = rows[np.argsort(rows[:, columns.index("id")])]
    col = {name: rows[:, k] for k, name in enumerate(columns)}
    return np.stack([col["x"], col["y"], col["z"]], axis=1), col["radius"], col["type"].astype(int)


def write_bed_file(path, positions, radii, classes, comment_lines):
    with open(path, "w") as f:
        for line in comment_lines:
            f.write(f"# {line}\n")
        f.write("# x y z radius class (SI units, class 0-based)\n")
        for p, r, c in zip(positions, radii, classes):
            f.write(f"{p[0]:.17g} {p[1]:.17g} {p[2]:.17g} {r:.17g} {c}\n")


def read_bed_file(path):
    """(positions, radii, classes) from the shared bed file."""
    rows = np.loadtxt(path, comments="#", ndmin=2)
    return rows[:, 0:3], rows[:, 3], rows[:, 4].astype(int)
