#!/usr/bin/env python3
"""Disk-full test of the real millkin-server (issue 11, proof): its data directory on a 3 MiB tmpfs,
PBM jobs submitted until the disk is full. Every job must end successful or failed with a reason that
names the storage problem, every refused submission must be a problem+json answer, /health must answer
throughout, and after a restart on the same directory every job the clients were given is still there.
Needs root (to mount the tmpfs); exits 77 (ctest's skip) only when the mount is not permitted.

  tests/soak/disk_full.py SERVER_BIN EXAMPLES_DIR"""
import json, os, signal, subprocess, sys, tempfile, time, urllib.error, urllib.request

from server_process import start_server

TOKEN = "full-token"


def request(port, method, path, body=None):
    req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), method=method,
                                 data=None if body is None else body.encode(),
                                 headers={"Content-Type": "application/json", "Authorization": "Bearer " + TOKEN})
    try:
        with urllib.request.urlopen(req, timeout=20) as r:
            return r.status, r.read(), dict(r.headers)
    except urllib.error.HTTPError as e:
        return e.code, e.read(), dict(e.headers)


def start(binary, data, log):
    return start_server(binary, ["--data-dir", data, "--token", TOKEN, "--workers", "2", "--min-free-bytes", str(1 << 20)], log)


def main():
    binary, examples = sys.argv[1], sys.argv[2]
    base = tempfile.mkdtemp(prefix="millkin-full-")
    data = os.path.join(base, "data")
    os.mkdir(data)
    if subprocess.call(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", data], stderr=subprocess.DEVNULL) != 0:
        print("disk-full test skipped: cannot mount a tmpfs here (needs root)")
        return 77
    problems, given = [], []
    try:
        spec = json.load(open(os.path.join(examples, "pbm-nonlinear.json")))
        proc, port = start(binary, data, os.path.join(base, "server-1.log"))
        refused = {}
        for k in range(400):
            spec["breakage_rate"]["A"] = 0.5 + k * 1e-3  # each its own job: no reuse
            status, body, headers = request(port, "POST", "/processes/pbm/execution", json.dumps(spec))
            if status == 201:
                given.append(json.loads(body)["jobID"])
            else:
                if headers.get("Content-Type") != "application/problem+json":
                    problems.append("a refusal (%s) that is not problem+json: %r" % (status, body[:200]))
                refused[status] = refused.get(status, 0) + 1
            if request(port, "GET", "/health")[0] not in (200, 503):
                problems.append("/health did not answer after submission %d" % k)
        time.sleep(5)  # let the queue drain
        deadline = time.time() + 120
        while time.time() < deadline:
            jobs = {j["jobID"]: j for j in json.loads(request(port, "GET", "/jobs?limit=1000")[1])["jobs"]}
            if all(j["status"] in ("successful", "failed") for j in jobs.values()):
                break
            time.sleep(1)
        by_status, reasons = {}, set()
        for j in jobs.values():
            by_status[j["status"]] = by_status.get(j["status"], 0) + 1
            if j["status"] == "failed":
                reasons.add(j.get("message", "")[:100])
                if "stor" not in j.get("message", "") and "space" not in j.get("message", ""):
                    problems.append("job %s failed without naming the storage: %s" % (j["jobID"], j.get("message")))
            if j["status"] in ("accepted", "running"):
                problems.append("job %s stuck %s" % (j["jobID"], j["status"]))
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        proc, port = start(binary, data, os.path.join(base, "server-2.log"))
        after = {j["jobID"] for j in json.loads(request(port, "GET", "/jobs?limit=1000")[1])["jobs"]}
        lost = [g for g in given if g not in after]
        if lost:
            problems.append("%d jobs lost across the restart" % len(lost))
        if not by_status.get("failed") and not refused:
            problems.append("the disk never filled: the test did not test anything")
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        print(json.dumps({"accepted": len(given), "refused": refused, "by_status": by_status,
                          "failure_reasons": sorted(reasons), "lost": len(lost), "problems": problems}, indent=1))
    finally:
        subprocess.call(["umount", "-l", data])
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
