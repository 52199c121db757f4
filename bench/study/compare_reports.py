#!/usr/bin/env python3
"""Two study text reports (millkin-run study's stdout) side by side: each bed's ln F per class, the difference and
the difference over the two SEs combined (unpaired: runs whose packings were settled differently decorrelate),
then the per-class means. Mono beds (F = 1 by construction) and cells without an SE on either side are skipped.

    python3 bench/study/compare_reports.py OLD_REPORT.txt NEW_REPORT.txt
"""
import math
import re
import sys
from collections import defaultdict


def ln_f_table(path):
    """{bed: [(ln F, SE) or None per class]} from the report's ln F table."""
    text = open(path).read()
    section = text[text.index("ln_F_c0"):]
    section = section[:section.index("\n\n")]
    header, *rows = section.splitlines()
    classes = re.findall(r"ln_F_c\d+ \(([^)]*)\)", header)
    table = {}
    for row in rows:
        cells = re.findall(r"(-?\d+\.\d+) ± (\d+\.\d+)|(—)", row)
        table[row.split()[0]] = [None if c[2] else (float(c[0]), float(c[1])) for c in cells]
    return classes, table


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    classes, old = ln_f_table(sys.argv[1])
    _, new = ln_f_table(sys.argv[2])
    per_class = defaultdict(list)
    print("| bed | class | ln F old | ln F new | Δ | Δ / combined SE |\n|---|---|---|---|---|---|")
    for bed, cells in new.items():
        if bed.startswith("mono") or bed not in old:
            continue
        for c, (a, b) in enumerate(zip(old[bed], cells)):
            if a is None or b is None or (a[1] == 0 and b[1] == 0):
                continue
            delta, se = b[0] - a[0], math.hypot(a[1], b[1])
            per_class[classes[c]].append((delta, delta / se))
            print(f"| {bed} | {classes[c]} | {a[0]:+.3f} ± {a[1]:.3f} | {b[0]:+.3f} ± {b[1]:.3f} | {delta:+.3f} | "
                  f"{delta / se:+.2f} |")
    z = [z for cells in per_class.values() for _, z in cells]
    print(f"\n{len(z)} cells: rms of Δ / SE {math.sqrt(sum(x * x for x in z) / len(z)):.2f}, beyond 2 SE: "
          f"{sum(abs(x) > 2 for x in z)}")
    for name, cells in per_class.items():
        print(f"{name}: {len(cells)} cells, mean Δ ln F {sum(d for d, _ in cells) / len(cells):+.3f}, "
              f"{sum(d > 0 for d, _ in cells)} up")


if __name__ == "__main__":
    main()
