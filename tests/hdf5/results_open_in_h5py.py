#!/usr/bin/env python3
"""The HDF5 result files as users open them (issue 13, section 4): starts millkin-server with a token,
runs a pbm, a dem-impact and a small study through the HTTP API (urllib), downloads each job's
results.h5 and opens it with h5py. Checks, per file: the provenance attributes, the summary_json and
spec_json datasets against the API's JSON, every array the API lists (shape, float64, units and
description attributes equal to the listing), that every numeric dataset has a non-empty units
attribute and is listed, and arrays against numbers of the JSON summary (stated per process below).

  python3 results_open_in_h5py.py --server BUILD/server/millkin-server --root REPO
"""
import argparse
import io
import json
import re
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

import h5py
import numpy as np

TOKEN = "hdf5-test-token"
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)


def request(url, body=None, method=None):
    headers = {"Authorization": f"Bearer {TOKEN}"}
    data = None
    if body is not None:
        data = json.dumps(body).encode()
        headers["Content-Type"] = "application/json"
    req = urllib.request.Request(url, data=data, headers=headers, method=method)
    with urllib.request.urlopen(req, timeout=60) as res:
        return res.read(), res.headers


def start_server(binary, data_dir):
    log = open(f"{data_dir}/server.log", "w+")
    proc = subprocess.Popen([binary, "--port", "0", "--data-dir", f"{data_dir}/data", "--token", TOKEN],
                            stdout=log, stderr=subprocess.STDOUT)
    for _ in range(300):
        log.seek(0)
        m = re.search(r"listening on (http://127\.0\.0\.1:\d+)", log.read())
        if m:
            return proc, m.group(1)
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    log.seek(0)
    sys.exit("millkin-server did not start:\n" + log.read())


def run_job(base, process, spec, timeout_s):
    body, headers = request(f"{base}/processes/{process}/execution", spec)
    job = json.loads(body)["jobID"]
    deadline = time.time() + timeout_s
    while True:
        status = json.loads(request(f"{base}/jobs/{job}")[0])
        if status["status"] not in ("accepted", "running"):
            break
        if time.time() > deadline:
            sys.exit(f"{process} job {job} still {status['status']} after {timeout_s} s")
        time.sleep(0.5)
    if status["status"] != "successful":
        sys.exit(f"{process} job {job} ended {status['status']}: {status.get('message')}")
    result = json.loads(request(f"{base}/jobs/{job}/results")[0])
    h5_bytes, _ = request(f"{base}/jobs/{job}/results.h5")
    return job, result, h5_bytes


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def check_common(name, job, spec, result, f):
    check(text(f.attrs["job_id"]) == job, f"{name}: job_id attribute")
    check(text(f.attrs["process"]) == result["processID"], f"{name}: process attribute")
    check(text(f.attrs["engine_version"]) == result["engineVersion"], f"{name}: engine_version attribute")
    check(text(f.attrs["input_hash"]) == result["inputHash"], f"{name}: input_hash attribute")
    check(json.loads(text(f["summary_json"][()])) == result["summary"], f"{name}: summary_json equals the JSON summary")
    check(json.loads(text(f["spec_json"][()])) == spec, f"{name}: spec_json equals the submitted spec")
    listed = {a["name"]: a for a in result["arrays"]}
    check(len(listed) > 0, f"{name}: the API lists arrays")
    for array_name, a in listed.items():
        if array_name not in f:
            check(False, f"{name}: {array_name} listed but not in the file")
            continue
        d = f[array_name]
        check(list(d.shape) == a["shape"], f"{name}: {array_name} shape {d.shape} vs listed {a['shape']}")
        check(d.dtype == np.float64, f"{name}: {array_name} is float64")
        check(text(d.attrs.get("units", "")) == a["units"], f"{name}: {array_name} units attribute equals the listing")
        check(text(d.attrs.get("description", "")) == a["description"], f"{name}: {array_name} description")
    numeric = []
    f.visititems(lambda path, obj: numeric.append(path)
                 if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f" else None)
    check(len(numeric) == len(listed), f"{name}: {len(numeric)} numeric datasets, {len(listed)} listed")
    for path in numeric:
        check(path in listed, f"{name}: dataset {path} is listed by the API")
        check(text(f[path].attrs.get("units", "")) != "", f"{name}: dataset {path} has a units attribute")
    return numeric


def same(a, b, what, rtol=0.0):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ok = a.shape == b.shape and np.allclose(a, b, rtol=rtol, atol=0.0)
    check(ok, what + ("" if ok else f": {a.ravel()[:4]} vs {b.ravel()[:4]}"))


# Arrays against numbers of the JSON summary. Both come from the same doubles (the JSON printed with
# round-trip precision), so they must agree to the last bit; rtol 1e-15 allows one last-digit rounding.
def check_pbm(f, summary, spec):
    final = summary["final"]
    same(f["pbm/times"], spec["times"], "pbm: pbm/times are the spec's output times", 1e-15)
    same(f["pbm/cumulative_passing"][-1], final["passing"], "pbm: last row of cumulative_passing = final.passing", 1e-15)
    same(f["pbm/mass_fraction"][-1], final["m"], "pbm: last row of mass_fraction = final.m", 1e-15)
    same(f["pbm/effectiveness_factor"][-1], final["F"], "pbm: last row of effectiveness_factor = final.F", 1e-15)
    same(f["pbm/breakage_rate"][-1], final["k"], "pbm: last row of breakage_rate = final.k", 1e-15)
    same(f["pbm/representative_sizes"], final["representative_size"], "pbm: representative_sizes", 1e-15)
    same(f["pbm/mass_fraction"][()].sum(axis=1), np.ones(len(spec["times"])), "pbm: every row of m sums to 1", 1e-9)


def check_dem_impact(f, summary, spec):
    for key in ("t", "ke", "ball_z", "ball_vz"):
        same(f[f"dem/history/{key}"], summary["history"][key], f"dem-impact: dem/history/{key} = summary.history.{key}", 1e-15)
    events = f["dem/events"][()]
    check(events.shape[0] == summary["events"], f"dem-impact: {events.shape[0]} event rows, summary.events {summary['events']}")
    kinds = ["ball_particle", "particle_particle", "particle_plate", "particle_wall", "ball_plate"]
    counts = {k: int((events[:, 0] == i).sum()) for i, k in enumerate(kinds)}
    check(counts == summary["aggregates"]["collisions"],
          f"dem-impact: event rows by kind {counts} = aggregates.collisions {summary['aggregates']['collisions']}")
    check(events[0, 7] >= 0 and np.all(events[:, 6] >= 0), "dem-impact: durations and v_n not negative")
    accounting = summary["aggregates"]["impact_energy"]["accounting"]
    d = f["dem/spectra/impact_energy"]
    check(text(d.attrs.get("energy_definition", "")) == accounting["definition"] and
          text(d.attrs.get("energy_partition", "")) == accounting["partition"] == summary["energy_balance"]["accounting"]["partition"],
          f"dem-impact: dem/spectra/impact_energy names the accounting {accounting} in its attributes")
    stressings = [c["stressings"] for c in summary["aggregates"]["classes"]]
    outside = [c["impact_energy_outside"]["below"] + c["impact_energy_outside"]["above"] for c in summary["aggregates"]["classes"]]
    same(d[()].sum(axis=1) + np.array(outside), stressings, "dem-impact: spectrum counts + outside = stressings per class")


def check_study(f, summary, spec):
    beds, classes = summary["beds"], len(spec["class_diameters"])
    # The F and k tables hold NaN where the JSON has null (a class absent from the bed).
    for table, key in (("F", "F"), ("k", "k")):
        for stat in ("mean", "se"):
            want = [[np.nan if cell is None else cell[stat] for cell in bed[key]] for bed in beds]
            got = f[f"study/{table}_{stat}"][()]
            ok = got.shape == (len(beds), classes) and np.array_equal(got, np.array(want), equal_nan=True)
            check(ok, f"study: study/{table}_{stat} = beds[b].{key}[c].{stat} (NaN for null)")
    same(f["study/class_diameters"], summary["classes"], "study: class_diameters = summary.classes", 1e-15)
    same(f["study/class_diameters"], spec["class_diameters"], "study: class_diameters = the spec's", 1e-15)
    same(f["pbm/times"], spec["pbm"]["times"], "study: pbm/times are the spec's pbm times", 1e-15)
    for model in ("ltinv", "nonlinear", "bounded"):
        m = f[f"pbm/{model}_mass_fraction"][()]
        same(m.sum(axis=1), np.ones(len(spec["pbm"]["times"])), f"study: every row of pbm/{model}_mass_fraction sums to 1", 1e-9)
    # The spectra per bed and class: [bed][class][bin] mean and SE over packings, NaN where the JSON has null
    # (a class the bed does not hold, or an SE from one packing); labelled with the study's energy accounting.
    accounting = summary["spectra"]["impact_energy"]["accounting"]
    for name, field in (("impact_energy", "impact_energy_spectrum"), ("normal_force", "normal_force_distribution")):
        edges = f[f"study/spectra/{name}_edges"][()]
        same(edges, summary["spectra"][name]["edges"], f"study: {name}_edges = summary.spectra.{name}.edges", 1e-15)
        cells = [[bed["analysis"][field][c] for c in range(classes)] for bed in beds]
        nan = [np.nan] * (len(edges) - 1)
        for stat, key in (("mean", "counts_per_impact"), ("se", "se")):
            want = [[nan if cell is None else [np.nan if v is None else v for v in cell[key]] for cell in row] for row in cells]
            got = f[f"study/spectra/{name}_{stat}"][()]
            check(got.shape == (len(beds), classes, len(edges) - 1) and np.array_equal(got, np.array(want), equal_nan=True),
                  f"study: study/spectra/{name}_{stat} = beds[b].analysis.{field}[c].{key} (NaN for null)")
        want = [[[np.nan, np.nan] if cell is None else [cell["below"]["mean"], cell["above"]["mean"]] for cell in row] for row in cells]
        check(np.array_equal(f[f"study/spectra/{name}_outside_mean"][()], np.array(want), equal_nan=True),
              f"study: study/spectra/{name}_outside_mean = below / above of the JSON")
    d = f["study/spectra/impact_energy_mean"]
    check(text(d.attrs.get("energy_definition", "")) == accounting["definition"] and
          text(d.attrs.get("energy_partition", "")) == accounting["partition"],
          f"study: impact_energy_mean names the accounting {accounting} in its attributes")


CHECKS = {"pbm": check_pbm, "dem-impact": check_dem_impact, "study": check_study}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True, help="millkin-server binary")
    ap.add_argument("--root", required=True, help="repository root (examples/, tests/web/study-tiny.json)")
    ap.add_argument("--dump", help="write each job's JSON result here (debugging)")
    args = ap.parse_args()
    load = lambda p: json.load(open(f"{args.root}/{p}"))
    with tempfile.TemporaryDirectory() as tmp:
        proc, base = start_server(args.server, tmp)
        try:
            jobs = [("pbm", load("examples/pbm-nonlinear.json"), 120),
                    ("dem-impact", load("examples/dem-impact-small.json"), 600),
                    ("study", load("tests/web/study-tiny.json"), 900)]
            for process, spec, timeout_s in jobs:
                t0 = time.time()
                job, result, h5_bytes = run_job(base, process, spec, timeout_s)
                if args.dump:
                    json.dump(result, open(f"{args.dump}/{process}.json", "w"), indent=1)
                with h5py.File(io.BytesIO(h5_bytes), "r") as f:
                    numeric = check_common(process, job, spec, result, f)
                    CHECKS[process](f, result["summary"], spec)
                print(f"{process}: job {job}, {len(numeric)} arrays with units, {time.time() - t0:.1f} s")
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("all HDF5 checks passed")


if __name__ == "__main__":
    main()
