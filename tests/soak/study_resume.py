#!/usr/bin/env python3
"""A study job on the real millkin-server, SIGKILLed part way and run again after a restart on the same data
directory (the server re-runs a job it was running, tests/server/crash_recovery_test.cpp), must go on from
the impacts it had kept (engine/study/impact_cache.hpp) and end with the answer of an uninterrupted run:
the same summary as `millkin-run study` on a fresh data directory, the performance section aside, and,
finished, leave none of its impact records behind.

  tests/soak/study_resume.py SERVER_BIN MILLKIN_RUN SPEC.json"""
import json, os, shutil, signal, subprocess, sys, tempfile, time, urllib.request

from server_process import start_server

TOKEN = "resume-token"


def request(port, method, path, body=None):
    req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), method=method,
                                 data=None if body is None else body.encode(),
                                 headers={"Content-Type": "application/json", "Authorization": "Bearer " + TOKEN})
    with urllib.request.urlopen(req, timeout=20) as r:
        return json.loads(r.read())


def start(binary, data, log):
    return start_server(binary, ["--data-dir", data, "--token", TOKEN, "--workers", "1"], log)


def kept(data):
    d = os.path.join(data, "impacts")
    return len([f for f in os.listdir(d) if f.endswith(".cbor")]) if os.path.isdir(d) else 0


def main():
    binary, millkin_run, spec_path = sys.argv[1:4]
    base = tempfile.mkdtemp(prefix="millkin-resume-")
    data = os.path.join(base, "data")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    try:
        spec = open(spec_path).read()
        proc, port = start(binary, data, os.path.join(base, "server-1.log"))
        job = request(port, "POST", "/processes/study/execution", spec)["jobID"]
        deadline = time.time() + 300
        while kept(data) < 5 and time.time() < deadline:  # some impacts done, not all
            time.sleep(0.05)
        at_kill = kept(data)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc, port = start(binary, data, os.path.join(base, "server-2.log"))
        while time.time() < deadline:
            j = request(port, "GET", "/jobs/" + job)
            if j["status"] in ("successful", "failed", "dismissed"):
                break
            time.sleep(0.2)
        summary = request(port, "GET", "/jobs/%s/results" % job)["summary"] if j["status"] == "successful" else {}
        proc.send_signal(signal.SIGTERM)
        proc.wait()
        direct = os.path.join(base, "direct.json")
        subprocess.run([millkin_run, "study", spec_path, "--json", direct, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL, env=dict(env, MILLKIN_DATA_DIR=os.path.join(base, "direct")))
        whole = json.load(open(direct))
        problems = []
        if j["status"] != "successful" or j.get("attempts") != 2:
            problems.append("the job after the restart: %s" % json.dumps(j))
        perf = summary.get("performance", {})
        if not (at_kill <= perf.get("impacts_from_cache", -1) < perf.get("impacts", 0)):
            problems.append("%d impacts kept at the kill, performance after the restart %s" % (at_kill, perf))
        if kept(data):
            problems.append("%d impact records left after the study finished (a finished study removes its own)" % kept(data))
        for s in (summary, whole):
            s.pop("performance", None)
        if summary != whole:
            diff = [k for k in set(summary) | set(whole) if summary.get(k) != whole.get(k)]
            problems.append("the resumed study's summary differs from an uninterrupted run's in %s" % sorted(diff))
        print("killed with %d of %d impacts kept; after the restart %d read from the cache, %d simulated; summary %s"
              % (at_kill, perf.get("impacts", 0), perf.get("impacts_from_cache", 0),
                 perf.get("impacts", 0) - perf.get("impacts_from_cache", 0),
                 "equal to the uninterrupted run's" if summary == whole else "DIFFERENT"))
        for p in problems:
            print("FAIL:", p)
        return 1 if problems else 0
    finally:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
