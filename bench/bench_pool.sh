#!/usr/bin/env bash
# bench_pool.sh: worker-pool throughput on small jobs, 1 worker against 2. For each pool size,
# starts landoptd on a fresh data dir, submits N selftest jobs (a real IPOPT solve each, about
# 0.1 s) at once and times the first submission to the last finish; prints jobs/s and the
# speed-up of 2 workers over 1 (aim: >= 1.8 on 2 idle cores), and how many solves ran on average
# (the sum of the jobs' run times over the wall time: the pool's own parallelism, whatever the
# machine's load).
# Usage: bench/bench_pool.sh [BUILD_DIR] [N]
set -euo pipefail
build=${1:-${LANDOPT_BUILD_DIR:-build}}
n=${2:-60}
d=$build/server/landoptd
[[ -x $d ]] || { echo "build landoptd first ($d)"; exit 1; }
tmp=$(mktemp -d)
pid=
trap '[[ -n $pid ]] && kill $pid 2>/dev/null; rm -rf "$tmp"' EXIT
run() { # workers -> prints seconds
  local w=$1 port
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$d" --port "$port" --data "$tmp/data$w" --workers "$w" --log-level warn --max-queued-per-owner 100000 2>"$tmp/log$w" &
  pid=$!
  for _ in $(seq 100); do curl -fs "http://127.0.0.1:$port/readyz" >/dev/null && break; sleep 0.1; done
  python3 - "$port" "$n" <<'PY'
import http.client, json, sys, time
port, n = int(sys.argv[1]), int(sys.argv[2])
c = http.client.HTTPConnection("127.0.0.1", port)
def req(m, p, b=None):
    c.request(m, p, body=b)
    r = c.getresponse()
    return r.status, json.loads(r.read())
t0 = time.time()
for _ in range(n):
    st, _ = req("POST", "/processes/selftest/execution", '{"inputs": {}}')
    assert st == 201, st
while True:
    st, d = req("GET", "/jobs?status=successful&limit=1")
    if d["numberMatched"] == n:
        break
    st, f = req("GET", "/jobs?status=failed&limit=1")
    assert f["numberMatched"] == 0, f
    time.sleep(0.02)
wall = time.time() - t0
from datetime import datetime
def ts(x):
    return datetime.strptime(x, "%Y-%m-%dT%H:%M:%S.%fZ").timestamp()
st, d = req("GET", "/jobs?limit=1000")
busy = sum(ts(j["finished"]) - ts(j["started"]) for j in d["jobs"])
print("%.3f %.3f" % (wall, busy))
PY
  kill $pid; wait $pid 2>/dev/null || true; pid=
}
r1=$(run 1)
r2=$(run 2)
python3 - "$n" $r1 $r2 "$(cut -d' ' -f1-3 /proc/loadavg)" <<'PY'
import sys
n = int(sys.argv[1])
t1, b1, t2, b2 = map(float, sys.argv[2:6])
print("pool throughput, %d selftest jobs (load average at the end: %s):" % (n, sys.argv[6]))
print("  1 worker : %6.2f s  %6.1f jobs/s  solves running on average %.2f" % (t1, n / t1, b1 / t1))
print("  2 workers: %6.2f s  %6.1f jobs/s  solves running on average %.2f" % (t2, n / t2, b2 / t2))
print("  speed-up : %.2fx (bounded by free cores: on a busy machine two solves share them)" % (t1 / t2))
PY
