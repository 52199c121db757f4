#!/usr/bin/env python3
"""Medians over the repeats of each wrk measurement, with the ratio to the landing page (the HTTP-only
peer measured in the same run, at the same number of connections): the cost the job store and the queue
add on top of HTTP."""
import statistics
import sys

runs = {}
for line in open(sys.argv[1]):
    name, _, *fields = line.split()
    kv = dict(f.split("=") for f in fields)
    runs.setdefault(name, []).append({k: float(v) for k, v in kv.items()})
med = {n: {k: statistics.median(r[k] for r in rs) for k in rs[0]} for n, rs in runs.items()}
print("| endpoint | connections | requests/s (median) | p50 ms | p99 ms | p99 vs landing | throughput vs landing | errors |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
label = {"landing": "GET / (peer: no store)", "status": "GET /jobs/{id}", "submit": "POST /processes/echo/execution"}
for n in ("landing", "status", "submit", "landing64", "status64", "landing64paced", "status64paced"):
    if n not in med:
        continue
    paced = n.endswith("paced")
    core = n.removesuffix("paced")
    m, base = med[n], med[("landing64" if core.endswith("64") else "landing") + ("paced" if paced else "")]
    print(f"| {label[core.removesuffix('64')]}{', paced ~5,500 req/s offered' if paced else ''} | "
          f"{64 if core.endswith('64') else 32} | {m['rps']:.0f} | {m['p50_ms']:.2f} | "
          f"{m['p99_ms']:.1f} | {m['p99_ms'] / base['p99_ms']:.2f} | {m['rps'] / base['rps']:.2f} | "
          f"{sum(r['errors'] for r in runs[n]):.0f} |")
