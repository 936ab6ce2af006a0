#!/usr/bin/env bash
# bench_pool.sh: worker-pool throughput on small jobs, 1 worker against 2. For each pool size,
# starts landoptd on a fresh data dir, submits N selftest jobs (a real IPOPT solve each, about
# 0.1 s) at once and times the first submission to the last finish; prints jobs/s and the
# speed-up of 2 workers over 1 (aim: >= 1.8 on 2 idle cores).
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
print("%.3f" % (time.time() - t0))
PY
  kill $pid; wait $pid 2>/dev/null || true; pid=
}
t1=$(run 1)
t2=$(run 2)
python3 - "$n" "$t1" "$t2" <<'PY'
import sys
n, t1, t2 = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
print("pool throughput, %d selftest jobs:" % n)
print("  1 worker : %6.2f s  %6.1f jobs/s" % (t1, n / t1))
print("  2 workers: %6.2f s  %6.1f jobs/s" % (t2, n / t2))
print("  speed-up : %.2fx" % (t1 / t2))
PY
