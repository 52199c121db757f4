-- wrk script: POST a distinct echo spec per request (distinct, so result reuse never short-cuts a job).
local counter = 0
local tag = tostring(math.random(1, 1000000000))
request = function()
  counter = counter + 1
  local body = string.format('{"values": [%d], "note": "wrk-%s-%d"}', counter, tag, counter)
  return wrk.format("POST", "/processes/echo/execution", {["Content-Type"] = "application/json"}, body)
end
