#!/usr/bin/env python3
"""Two study results (`millkin-run study ... --json`) compared packing by packing.

A bed's packing seeds and impact points follow from the study seed, the bed's index and the replicate
(engine/study/dem_scene.cpp), so the same bed at the same index in two runs of the same seed hits the same
random insertions at the same points: what differs is only what the runs changed (another build, another
settling). For each such bed and class: ln k of each run ± its SE over packings, and the paired difference
Δ ln k = ln mean k_B − ln mean k_A over the packings both have, with the SE of the per-packing differences
of k/mean (delta method; bench/study/settling_check.py's reading). For a mixture, Δ ln F = Δ ln k(bed) −
Δ ln k(mono of the class), the two SEs combined (independent beds). A bed at another index in the other run
(other seeds) is compared unpaired and marked so.

    python3 bench/study/paired_results.py A.json B.json
"""
import math
import sys

from settling_check import paired_log_ratio


def beds_of(path):
    result = __import__("json").load(open(path))
    return {b["name"]: (i, b) for i, b in enumerate(result["beds"])}, result["settings"]


def ln_k(bed, cls):
    k = bed["k"][cls]
    if not k or k["mean"] <= 0:
        return None
    return math.log(k["mean"]), k["se"] / k["mean"]


def fmt(v):
    return f"{v[0]:+.3f} ± {v[1]:.3f}" if v else "—"


def delta(a, b, cls, paired):
    if paired:
        d = paired_log_ratio(b, a, cls)
        return (d[0], d[1]) if d else None
    la, lb = ln_k(a, cls), ln_k(b, cls)
    return (lb[0] - la[0], math.hypot(la[1], lb[1])) if la and lb else None


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    A, sa = beds_of(sys.argv[1])
    B, sb = beds_of(sys.argv[2])
    if sa.get("replicates") != sb.get("replicates") or sa.get("fidelity") != sb.get("fidelity"):
        print(f"note: the runs' settings differ: {sa} / {sb}\n")
    classes = len(next(iter(A.values()))[1]["k"])
    mono_delta = {}
    rows = []
    for name, (ia, a) in A.items():
        if name not in B:
            continue
        ib, b = B[name]
        paired = ia == ib
        for c in range(classes):
            la, lb = ln_k(a, c), ln_k(b, c)
            if not la or not lb:
                continue
            d = delta(a, b, c, paired)
            if name.startswith("mono"):
                mono_delta[c] = d
            rows.append((name, c, la, lb, d, paired))
    print("| bed | class | ln k A | ln k B | Δ ln k (B − A) | packings | Δ ln F (B − A) | in SE |")
    print("|---|---|---|---|---|---|---|---:|")
    for name, c, la, lb, d, paired in rows:
        dF, inse = "", ""
        if not name.startswith("mono") and c in mono_delta and d:
            m = mono_delta[c]
            v, se = d[0] - m[0], math.hypot(d[1], m[1])
            dF, inse = f"{v:+.3f} ± {se:.3f}", (f"{v / se:+.1f}" if se > 0 else "")
        print(f"| {name} | c{c} | {fmt(la)} | {fmt(lb)} | {fmt(d)} | {'paired' if paired else 'other seeds'} | {dF} | {inse} |")


if __name__ == "__main__":
    main()
