-- Paced load (issue 11: ">= 5,000 req/s with p99 < 10 ms at 64 connections"): each connection waits a
-- random think time between its requests, mean MILLKIN_PACED_INTERVAL_MS, so the offered rate is about
-- connections / interval whatever the server's speed. wrk times each request from send to answer, so the
-- think time is not in the latency. Closed-loop wrk without it measures saturation, where every request
-- queues behind the others and p99 is queueing, not service.
local interval_ms = tonumber(os.getenv("MILLKIN_PACED_INTERVAL_MS") or "11.6")
delay = function() return interval_ms * (0.5 + math.random()) end
