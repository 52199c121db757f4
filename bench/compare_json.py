#!/usr/bin/env python3
"""Two JSON results of the same run by two builds, number by number: how many numbers differ and the largest
relative differences, with their paths. Timing fields (performance, wall and CPU seconds) are skipped.
  python3 bench/compare_json.py OLD.json NEW.json [--top N] [--key KEY]   (--key: compare only that top-level key)
Used for what a change does to a study's result (k, F, fit, PBM) and, by bench/dem/compare_builds.sh, to an
impact's aggregates."""
import argparse, json, sys

SKIP = {"performance", "wall_s", "cpu_s", "timing", "memory_bytes"}


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k in SKIP:
                continue
            if k not in b:
                out.append((path + "/" + k, "present", "absent", None))
            else:
                walk(a[k], b[k], path + "/" + k, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append((path, f"length {len(a)}", f"length {len(b)}", None))
            return
        for i, (u, v) in enumerate(zip(a, b)):
            walk(u, v, f"{path}[{i}]", out)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if a != b:
            out.append((path, a, b, abs(b - a) / abs(a) if a else abs(b)))
    elif a != b:
        out.append((path, a, b, None))  # text (a solver's message): listed, not ranked


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--top", type=int, default=5)
    ap.add_argument("--key")
    args = ap.parse_args()
    a, b = json.load(open(args.old)), json.load(open(args.new))
    if args.key:
        a, b = a.get(args.key), b.get(args.key)
    diffs = []
    walk(a, b, "", diffs)
    if not diffs:
        print("identical (timings aside)")
        return 0
    texts = [d for d in diffs if d[3] is None]
    numbers = sorted((d for d in diffs if d[3] is not None), key=lambda d: -d[3])
    if numbers:
        print(f"{len(numbers)} numbers differ; largest relative difference {numbers[0][3]:.2g}")
        for path, x, y, rel in numbers[: args.top]:
            print(f"  {path}: {x} -> {y} (relative {rel:.2g}, absolute {abs(y - x) if rel != float('inf') else 'n/a'})")
    for path, x, y, _ in texts:
        print(f"  text differs at {path}: {x!r} -> {y!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
