#!/usr/bin/env bash
# Whole-run load benchmark of edwardsd's HTTP gateway while a worker simulates: wrk clients
# read one job, its taps, the job list and the metrics; the simulation's particle-steps per
# second are read off /metrics before and during each load, so the table shows both what the
# server answers and what serving costs the simulation.
# Usage: bench/load_http.sh [BIN_DIR] [SECONDS per phase] [CONNECTIONS]
# Installs wrk with apt-get if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin}
seconds=${2:-15}
connections=${3:-16}
command -v wrk > /dev/null || apt-get install -y wrk > /dev/null
work=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ]; then
    kill -9 "$pid" 2> /dev/null || true
    wait "$pid" 2> /dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# The small negative-g scene, long enough to keep one worker busy through every phase.
python3 - scenes/small/negative-g.json "$work/scene.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["protocol"]["taps"] = 100000
s["measure"]["stress"] = False
s["measure"]["segregation"] = False
json.dump(s, open(sys.argv[2], "w"))
PY
"$bin/edwardsd" --db "$work/load.sqlite" --grpc 127.0.0.1:0 --http 127.0.0.1:0 --workers 1 \
  2> "$work/server.log" &
pid=$!
http=""
for _ in $(seq 1 200); do
  http=$(grep -o 'HTTP listening on [0-9.:]*' "$work/server.log" | awk '{print $4}' || true)
  [ -n "$http" ] && break
  sleep 0.05
done
[ -n "$http" ] || { cat "$work/server.log" >&2; exit 1; }
curl -fsS -X POST --data-binary @"$work/scene.json" "http://$http/v1/jobs" > /dev/null
# Wait for the first taps, so that the taps endpoint has rows to return.
for _ in $(seq 1 600); do
  done_taps=$(curl -fsS "http://$http/v1/jobs/1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["taps_done"])')
  [ "$done_taps" -ge 5 ] && break
  sleep 0.5
done

particle_steps() {
  curl -fsS "http://$http/metrics" | awk '$1 == "edwards_particle_steps_total" {print $2}'
}
rate_over() {  # SECONDS: particle-steps/s of the running job over that many seconds
  local a b
  a=$(particle_steps)
  sleep "$1"
  b=$(particle_steps)
  python3 -c "print(($b - $a) / $1)"
}

printf '%-28s %12s %10s %10s %8s %22s\n' endpoint "requests/s" "p50 ms" "p99 ms" errors \
  "particle-steps/s"
printf '%-28s %12s %10s %10s %8s %22.0f\n' "(no load)" - - - - "$(rate_over "$seconds")"
for path in /v1/jobs/1 "/v1/jobs/1/taps?page_size=100" "/v1/jobs?page_size=50" /metrics /healthz; do
  a=$(particle_steps)
  wrk -t2 -c"$connections" -d"${seconds}s" --latency "http://$http$path" > "$work/wrk.txt"
  b=$(particle_steps)
  python3 - "$work/wrk.txt" "$path" "$a" "$b" "$seconds" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
path, a, b, seconds = sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
def ms(label):
    m = re.search(rf"{label}\s+([\d.]+)(us|ms|s)", text)
    if not m:
        return float("nan")
    return float(m.group(1)) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(2)]
rps = float(re.search(r"Requests/sec:\s+([\d.]+)", text).group(1))
errors = 0
for pattern in (r"Non-2xx or 3xx responses:\s+(\d+)", r"Socket errors:.*?(\d+)"):
    for m in re.finditer(pattern, text):
        errors += int(m.group(1))
timeouts = re.search(r"timeout (\d+)", text)
print(f"{path:28} {rps:12.0f} {ms('50%'):10.2f} {ms('99%'):10.2f} {errors:8d} {(b - a) / seconds:22.0f}")
PY
done
taps=$(curl -fsS "http://$http/v1/jobs/1" | python3 -c 'import json,sys; print(json.load(sys.stdin)["taps_done"])')
echo "($connections connections, 2 wrk threads, ${seconds} s per phase, 1 worker; the job had $taps taps at the end)"
