#!/usr/bin/env python3
"""Soak of the real millkin-server (issue 11, proof): mixed submissions (with Idempotency-Keys), cancels
and reads from several client threads for DURATION seconds while the server is SIGKILLed every KILL_EVERY
seconds and restarted on the same data directory. Clients retry a refused or cut-off submission with the
same key, as a careful client does. At the end every job the clients were given must exist, none may be
left accepted/running once the queue drains, no key may have made two jobs, every successful job's HDF5
file must match its checksum, and every failed job must say why.

  tests/soak/service_soak.py SERVER_BIN EXAMPLES_DIR [--duration 600] [--kill-every 30] [--clients 4]
                             [--dem-share 0.03]

Every 5xx is counted by status and problem type (and the first words of its detail), so that none goes
unexplained. A DEM impact costs seconds of a worker, a PBM milliseconds: --dem-share keeps the DEM jobs
to what 2 workers on 2 cores get through (identical DEM specs are reused once one of them has run).

Exit 0 when all checks hold; prints the counts either way. Standard library only."""
import argparse, hashlib, http.client, json, os, random, shutil, signal, subprocess, sys, tempfile, threading, time
import urllib.error, urllib.request

TOKEN = "soak-token"


def fnv1a64(data: bytes) -> str:
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "fnv1a64:%016x" % h


class Server:
    def __init__(self, binary, data_dir):
        self.binary, self.data_dir, self.proc, self.port = binary, data_dir, None, None
        self.starts = 0

    def start(self):
        args = [self.binary, "--port", str(self.port or 0), "--data-dir", self.data_dir, "--token", TOKEN,
                "--workers", "2", "--max-attempts", "100"]
        # Output to a file, not a pipe nobody drains (a full pipe would stall the server).
        log = os.path.join(self.data_dir, "server-%d.log" % self.starts)
        self.proc = subprocess.Popen(args, stdout=open(log, "w"), stderr=subprocess.STDOUT)
        deadline, line = time.time() + 60, ""
        while time.time() < deadline and "http://127.0.0.1:" not in line:
            time.sleep(0.05)
            line = open(log).read()
            if self.proc.poll() is not None:
                break
        if "http://127.0.0.1:" not in line:
            raise RuntimeError("server did not start: %r" % line)
        self.port = int(line.split("http://127.0.0.1:")[1].split()[0])
        self.starts += 1

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=60)


def request(port, method, path, body=None, headers=None, timeout=10):
    req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), method=method,
                                 data=None if body is None else body.encode(), headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read(), dict(r.headers)
    except urllib.error.HTTPError as e:
        return e.code, e.read(), dict(e.headers)
    except (urllib.error.URLError, http.client.HTTPException, ConnectionError, TimeoutError, OSError):
        # a kill cuts answers short (IncompleteRead, RemoteDisconnected): the client retries
        return None, b"", {}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("server_bin")
    ap.add_argument("examples_dir")
    ap.add_argument("--duration", type=float, default=600)
    ap.add_argument("--kill-every", type=float, default=30)
    ap.add_argument("--clients", type=int, default=4)
    ap.add_argument("--dem-share", type=float, default=0.03, help="share of submissions that are DEM impacts")
    a = ap.parse_args()
    pbm = json.load(open(os.path.join(a.examples_dir, "pbm-nonlinear.json")))
    dem = json.load(open(os.path.join(a.examples_dir, "dem-impact-small.json")))
    data = tempfile.mkdtemp(prefix="millkin-soak-")
    os.environ["MILLKIN_DATA_DIR"] = data
    server = Server(a.server_bin, data)
    server.start()
    lock = threading.Lock()
    given = {}          # Idempotency-Key -> job id the client was given
    cancelled = set()
    counts = {"submits": 0, "retries": 0, "cancels": 0, "reads": 0, "refused_5xx": 0, "kills": 0, "no_answer": 0}
    five_xx = {}        # "STATUS TYPE: detail words" -> count, for every 5xx any request got
    stop = threading.Event()

    def note(status, text, what):
        """Counts a 5xx by status, problem type and the start of its detail; an answer cut short by a kill apart."""
        if status is None:
            with lock:
                counts["no_answer"] += 1
            return
        if status < 500:
            return
        try:
            p = json.loads(text)
            kind = "%d %s %s: %s" % (status, what, p.get("type", "?"), " ".join(str(p.get("detail", "")).split()[:8]))
        except ValueError:
            kind = "%d %s (not problem+json) %r" % (status, what, text[:60])
        with lock:
            five_xx[kind] = five_xx.get(kind, 0) + 1

    def submit(rng):
        key = "soak-%d-%d" % (threading.get_ident(), rng.getrandbits(48))
        if rng.random() < a.dem_share:   # a short DEM impact (a new bed seed now and then: settling to cancel)
            spec = json.loads(json.dumps(dem))
            spec["bed"]["seed"] = rng.randint(1, 5)
            process = "dem-impact"
        else:                     # a PBM with its own rate constant: not reused
            spec = json.loads(json.dumps(pbm))
            process = "pbm"
            spec["breakage_rate"]["A"] = round(rng.uniform(0.5, 1.0), 12)
        body = json.dumps(spec)
        for attempt in range(200):
            status, text, _ = request(server.port, "POST", "/processes/%s/execution" % process, body,
                                      {"Content-Type": "application/json", "Authorization": "Bearer " + TOKEN,
                                       "Idempotency-Key": key})
            note(status, text, "POST")
            if status == 201:
                job = json.loads(text)["jobID"]
                with lock:
                    if key in given and given[key] != job:
                        raise SystemExit("key %s made two jobs: %s and %s" % (key, given[key], job))
                    given[key] = job
                    counts["submits"] += 1
                return job
            with lock:
                counts["retries"] += 1
                if status and status >= 500:
                    counts["refused_5xx"] += 1
            if status in (400, 401, 404, 415, 422):
                raise SystemExit("submit refused %s: %s" % (status, text[:300]))
            time.sleep(0.2)
        raise SystemExit("a submit never got through")

    errors = []

    def client(seed):
        try:
            client_loop(seed)
        except BaseException as e:  # a thread's failure is the soak's failure
            with lock:
                errors.append(repr(e))

    def client_loop(seed):
        rng = random.Random(seed)
        mine = []
        while not stop.is_set():
            r = rng.random()
            if r < 0.35 or not mine:
                mine.append(submit(rng))
            elif r < 0.45:
                job = rng.choice(mine)
                status, text, _ = request(server.port, "DELETE", "/jobs/" + job, headers={"Authorization": "Bearer " + TOKEN})
                note(status, text, "DELETE")
                if status == 200:
                    with lock:
                        cancelled.add(job)
                        counts["cancels"] += 1
            else:
                job = rng.choice(mine)
                path = rng.choice(["/jobs/" + job, "/jobs?limit=20", "/jobs/" + job + "/results", "/health"])
                status, text, _ = request(server.port, "GET", path)
                note(status, text, "GET")
                with lock:
                    counts["reads"] += 1
            time.sleep(rng.uniform(0.0, 0.05))

    threads = [threading.Thread(target=client, args=(k,), daemon=True) for k in range(a.clients)]
    t0 = time.time()
    for t in threads:
        t.start()
    next_kill = t0 + a.kill_every
    while time.time() - t0 < a.duration:
        time.sleep(0.1)
        if time.time() >= next_kill:
            server.kill()
            counts["kills"] += 1
            server.start()
            next_kill += a.kill_every
    stop.set()
    for t in threads:
        t.join(timeout=120)

    # Drain: every job ends (the server runs what was queued and re-queues what a kill interrupted).
    deadline = time.time() + 600
    jobs = {}
    while time.time() < deadline:
        jobs, after = {}, 0
        while True:
            status, text, _ = request(server.port, "GET", "/jobs?limit=1000&after=%d" % after)
            page = json.loads(text)
            for j in page["jobs"]:
                jobs[j["jobID"]] = j
            nxt = [l for l in page.get("links", []) if l.get("rel") == "next"]
            if not nxt:
                break
            after = int(nxt[0]["href"].split("after=")[1].split("&")[0])
        if all(j["status"] in ("successful", "failed") or (j["status"] == "dismissed" and "finished" in j)
               for j in jobs.values()):
            break
        time.sleep(1)

    problems = []
    lost = [k for k, job in given.items() if job not in jobs]
    stuck = [j for j in jobs.values() if j["status"] in ("accepted", "running")]
    unexplained = [j["jobID"] for j in jobs.values() if j["status"] == "failed" and not j.get("message")]
    bad_files = 0
    for j in jobs.values():
        if j["status"] != "successful":
            continue
        status, body, headers = request(server.port, "GET", "/jobs/%s/results.h5" % j["jobID"], timeout=60)
        if status != 200 or fnv1a64(body) != headers.get("Millkin-Checksum"):
            bad_files += 1
    by_status = {}
    for j in jobs.values():
        by_status[j["status"]] = by_status.get(j["status"], 0) + 1
    problems += ["client error: " + e for e in errors]
    if lost: problems.append("%d jobs lost" % len(lost))
    if stuck: problems.append("%d jobs stuck" % len(stuck))
    if unexplained: problems.append("%d failed jobs without a reason" % len(unexplained))
    if bad_files: problems.append("%d result files unreadable or with a wrong checksum" % bad_files)
    if len(set(given.values())) != len(given): problems.append("a key made two jobs")
    failed_reasons = sorted({j.get("message", "")[:80] for j in jobs.values() if j["status"] == "failed"})
    server.stop()
    shutil.rmtree(data, ignore_errors=True)
    unexplained_5xx = {k: v for k, v in five_xx.items() if "queue-full" not in k}
    if unexplained_5xx: problems.append("5xx other than queue-full: %s" % unexplained_5xx)
    print(json.dumps({"duration_s": round(time.time() - t0, 1), "server_starts": server.starts, **counts,
                      "5xx_by_type": five_xx, "queued_at_drain_end": by_status.get("accepted", 0),
                      "jobs": len(jobs), "by_status": by_status, "jobs_lost": len(lost), "stuck": len(stuck),
                      "files_checked": by_status.get("successful", 0), "bad_files": bad_files,
                      "failed_reasons": failed_reasons, "problems": problems}, indent=1))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
