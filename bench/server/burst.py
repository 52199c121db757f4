#!/usr/bin/env python3
"""1,000 concurrent submissions, all accounted for.

Opens N connections at once (a barrier releases every POST together), records each answer, then waits
until every accepted job has finished and checks that the store holds exactly the accepted jobs, each
successful, none lost and none duplicated. 503s (queue full) are counted as refused, never as lost.
    burst.py PORT [N]
"""
import http.client
import json
import sys
import threading
import time

port = int(sys.argv[1])
n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
barrier = threading.Barrier(n)
answers = [None] * n


def submit(i):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    body = json.dumps({"values": [i], "note": f"burst-{i}-{time.time_ns()}"})
    barrier.wait()
    t0 = time.perf_counter()
    try:
        conn.request("POST", "/processes/echo/execution", body, {"Content-Type": "application/json"})
        r = conn.getresponse()
        answers[i] = (r.status, json.loads(r.read()), time.perf_counter() - t0)
    except Exception as e:  # a lost answer is a failure of the check below
        answers[i] = (None, str(e), time.perf_counter() - t0)
    finally:
        conn.close()


threads = [threading.Thread(target=submit, args=(i,)) for i in range(n)]
start = time.perf_counter()
for t in threads:
    t.start()
for t in threads:
    t.join()
elapsed = time.perf_counter() - start
accepted = {a[1]["jobID"] for a in answers if a[0] == 201}
refused = sum(1 for a in answers if a[0] == 503)
broken = [a for a in answers if a[0] not in (201, 503)]

conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
deadline = time.time() + 300
while True:
    stored, path = {}, "/jobs?limit=1000&process=echo"
    while path:
        conn.request("GET", path)
        page = json.loads(conn.getresponse().read())
        stored.update({j["jobID"]: j["status"] for j in page["jobs"]})
        path = next((l["href"] for l in page["links"] if l["rel"] == "next"), None)
    burst_jobs = {k: v for k, v in stored.items() if k in accepted}
    if all(v == "successful" for v in burst_jobs.values()) or time.time() > deadline:
        break
    time.sleep(0.2)
drained = time.perf_counter() - start
ok = (len(accepted) + refused == n and not broken and len(burst_jobs) == len(accepted)
      and all(v == "successful" for v in burst_jobs.values()))
lat = sorted(a[2] for a in answers)
print(f"RESULT burst={n} accepted={len(accepted)} refused_503={refused} broken={len(broken)} "
      f"stored={len(burst_jobs)} successful={sum(v == 'successful' for v in burst_jobs.values())} "
      f"submit_wall_s={elapsed:.2f} all_done_s={drained:.2f} "
      f"answer_p50_ms={1000 * lat[n // 2]:.1f} answer_p99_ms={1000 * lat[int(n * 0.99) - 1]:.1f} "
      f"accounted={'yes' if ok else 'NO'}")
for b in broken[:5]:
    print("broken answer:", b)
sys.exit(0 if ok else 1)
