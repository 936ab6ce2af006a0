#!/usr/bin/env bash
# test_daemon_fuzz.sh: the libFuzzer targets in a bounded smoke run. Configures a separate build
# with clang (-fsanitize=fuzzer-no-link,address,undefined for every library, the targets linked
# with -fsanitize=fuzzer), builds tests/fuzz/fuzz_http (request handling without sockets) and
# tests/fuzz/fuzz_job (the daemon's body checks + lo_job_parse), seeds a corpus, and runs each
# for FUZZ_RUNS inputs (default 20000) or FUZZ_SECONDS (default 60) whichever comes first. Any
# crash, leak or sanitizer report fails the test. Skips with a reason when clang or its fuzzer
# runtime is missing. Longer by hand:
#   build-fuzz/server/fuzz_http -max_total_time=3600 corpus/
set -euo pipefail
src=${LANDOPT_SOURCE_DIR:?}
build=${LANDOPT_BUILD_DIR:?}
tmp=${LANDOPT_TEST_TMP:-/tmp/test_daemon_fuzz}
runs=${FUZZ_RUNS:-20000}
secs=${FUZZ_SECONDS:-60}
mkdir -p "$tmp"
if ! command -v clang >/dev/null; then
  echo "FAIL: clang is not installed (apt-get install clang libclang-rt-14-dev, or run scripts/setup)"; exit 1
fi
if ! echo 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n){return 0;}' |
     clang -x c -fsanitize=fuzzer - -o "$tmp/probe" 2>/dev/null; then
  echo "FAIL: clang has no libFuzzer runtime (apt-get install libclang-rt-14-dev, or run scripts/setup)"; exit 1
fi
fb=$build/fuzz
cmake -S "$src" -B "$fb" -DCMAKE_C_COMPILER=clang -DLANDOPT_FUZZ=ON -DLANDOPT_TESTS=OFF \
  -DLANDOPT_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_C_FLAGS="-g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
  >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$fb" -j2 --target fuzz_http fuzz_job >"$tmp/build.log" 2>&1 ||
  { tail -40 "$tmp/build.log"; exit 1; }

# seeds: requests of every route, and job documents of every process
c=$tmp/corpus_http; rm -rf "$c"; mkdir -p "$c"
A='Authorization: Bearer aaaaaaaaaaaaaaaa'
printf 'POST /processes/selftest/execution\n%s\nIdempotency-Key: k1\n\n{"inputs": {"solver": {"max_iter": 20}}}' "$A" >"$c/post"
printf 'POST /processes/minimize_acl/execution\n%s\n\n{"inputs": {"warm_start": {"job": "x"}, "grid": {"nodes": [[1]]}}}' "$A" >"$c/ref"
printf 'POST /processes/track/execution\n%s\n\n{"inputs": {"grid": {"t0": -0.1, "t1": 0.06, "nodes": 8}, "weights": {"effort": 10}}}' "$A" >"$c/track"
printf 'GET /jobs?status=accepted&limit=2&offset=1\nAuthorization: Bearer rrrrrrrrrrrrrrrr\n\n' >"$c/list"
printf 'DELETE /jobs/00000000-0000-4000-8000-000000000000\n%s\n\n' "$A" >"$c/del"
printf 'GET /jobs/x/results?format=csv\n%s\n\n' "$A" >"$c/res"
printf 'GET /jobs/x/events\n%s\n\n' "$A" >"$c/ev"
printf 'OPTIONS /jobs\nOrigin: http://a\n\n' >"$c/cors"
for p in / /api /metrics /healthz /readyz /processes /processes/selftest /conformance /model; do
  printf 'GET %s\nAccept: application/json\n\n' "$p" >"$c/get$(echo "$p" | tr / _)"
done
j=$tmp/corpus_job; rm -rf "$j"; mkdir -p "$j"
for f in "$src"/api/examples/*.json; do
  printf '\004' | cat - "$f" >"$j/$(basename "$f")"
done
printf '\000{"inputs": {"grid": {"nodes": 8, "t0": -0.1, "t1": 0.06}}}' >"$j/grid"
printf '\001{"inputs": {"warm_start": {"job": "abc"}, "constraints": {"initial_posture": {"job": "abc"}}}}' >"$j/refs"

status=0
for t in fuzz_http:corpus_http fuzz_job:corpus_job; do
  bin=${t%%:*}; corp=$tmp/${t##*:}
  echo "== $bin: -runs=$runs -max_total_time=$secs"
  if ! "$fb/server/$bin" -runs="$runs" -max_total_time="$secs" -max_len=4096 -timeout=10 \
       -rss_limit_mb=2048 "$corp" >"$tmp/$bin.log" 2>&1; then
    echo "FAIL: $bin found a problem:"; tail -60 "$tmp/$bin.log"; status=1
  else
    grep -E "^Done|cov:" "$tmp/$bin.log" | tail -2
  fi
done
[ $status = 0 ] && echo "test_daemon_fuzz: ok"
exit $status
