#!/usr/bin/env bash
# edwards submit/status/watch/list/cancel/taps/analyze --jobs against a real edwardsd: the
# taps of a job are the CSV of `edwards run` byte for byte; errors are one line with a
# non-zero exit. Args: BIN_DIR SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill -9 "$pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; cat server.log >&2 || true; exit 1; }

# 30 grains in a 0.1 m box, 0.5 s taps: a fraction of a second per tap.
python3 - "$src/scenes/small/negative-g.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
               {"count": 15, "sides": 10, "circumradius": 0.00636}]
s["box"]["width"] = 0.1
s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
s["protocol"].update({"taps": 4, "period": 0.5, "pulse_accel": 15, "settle": "fixed",
                      "preparation_time": 1.0})
json.dump(s, open("scene.json", "w"))
s["protocol"]["taps"] = 50
json.dump(s, open("fifty.json", "w"))
s["protocol"]["taps"] = 500
json.dump(s, open("long.json", "w"))
s["protocol"]["taps"] = 4
s["time_step"] = -1e-5
json.dump(s, open("bad.json", "w"))
PY

echo s3cret > token
source "$src/tests/cli/lib.bash"
start_edwardsd server.log --db server.sqlite --grpc 127.0.0.1:0 --workers 1 --token-file token
addr=$grpc_addr
e() { "$bin/edwards" --server "$addr" "$@"; }

expect_error() {  # EXIT_CODE PATTERN COMMAND...: fails with that code and one line naming PATTERN
  local code=$1 pattern=$2 rc=0
  shift 2
  "$@" > /dev/null 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || fail "$*: exit $rc, expected $code: $(cat err.txt)"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$*: more than one line: $(cat err.txt)"
  grep -q -- "$pattern" err.txt || fail "$*: no '$pattern' in: $(cat err.txt)"
}

expect_error 1 UNAUTHENTICATED e submit scene.json
expect_error 1 UNAUTHENTICATED e --token wrong submit scene.json
export EDWARDS_TOKEN=s3cret
id=$(e submit scene.json --label sweep=a --request-id first)
[ "$(e submit scene.json --request-id first)" = "$id" ] || fail "a retried submit made a new job"
e watch "$id" 2> watch.log || fail "watch: $(cat watch.log)"
grep -q "SUCCEEDED" watch.log || fail "watch did not report SUCCEEDED: $(cat watch.log)"
grep -q "tap 4/4" watch.log || fail "watch did not show the taps: $(cat watch.log)"
e status "$id" | grep -q "jobs/$id  small-negative-g  SUCCEEDED  4/4 taps  phi" ||
  fail "status: $(e status "$id")"

# The stored taps are the CSV of a local run of the same scene, byte for byte.
"$bin/edwards" run scene.json --csv ref.csv > /dev/null 2>&1
e taps "$id" --csv > server.csv
cmp ref.csv server.csv || fail "edwards taps --csv differs from edwards run --csv"
e taps "$id" | python3 -c "import json, sys; assert len(json.load(sys.stdin)['taps']) == 4" ||
  fail "taps JSON"
e status "$id" --json | python3 -c "import json, sys; assert json.load(sys.stdin)['taps_done'] == 4" ||
  fail "status --json"

long=$(e submit long.json)
[ "$(e list --label sweep=a | wc -l)" -eq 1 ] || fail "list --label: $(e list --label sweep=a)"
[ "$(e list | wc -l)" -eq 2 ] || fail "list: $(e list)"
[ "$(e list --json | head -1 | python3 -c 'import json, sys; print(json.load(sys.stdin)["id"])')" = "$id" ] ||
  fail "list --json"
e cancel "$long" > /dev/null
rc=0
e watch "$long" 2> /dev/null || rc=$?
[ $rc -eq 1 ] || fail "watch of a cancelled job: exit $rc"
e status "$long" | grep -q CANCELLED || fail "not cancelled: $(e status "$long")"
[ "$(e list --state CANCELLED | wc -l)" -eq 1 ] || fail "list --state"
expect_error 1 FAILED_PRECONDITION e cancel "$long"
expect_error 1 "NOT_FOUND: jobs/999 not found" e status 999
expect_error 2 "time_step" e submit bad.json
expect_error 1 "cannot reach edwardsd" "$bin/edwards" --server 127.0.0.1:1 status 1

# A sweep file: one job per value, named after it.
python3 -c "
import json; s = json.load(open('scene.json'))
json.dump({'base': s, 'sweep': {'protocol.pulse_accel': [12, 15]}}, open('sweep.json', 'w'))"
mapfile -t swept < <(e submit --label sweep=b --label demo sweep.json)  # options before SCENE
[ "${#swept[@]}" -eq 2 ] || fail "sweep submit printed ${#swept[@]} ids"
e watch "${swept[1]}" 2> /dev/null || fail "watch the sweep's second job"
[ "$(e list --label sweep=b | wc -l)" -eq 2 ] || fail "labels of the sweep: $(e list --label sweep=b)"
e status "${swept[1]}" | grep -q "small-negative-g-pulse_accel=15  SUCCEEDED" ||
  fail "sweep job name: $(e status "${swept[1]}")"
e taps "${swept[1]}" --csv | cmp - ref.csv || fail "the pulse_accel=15 job differs from scene.json"
echo '{"base": {}, "sweep": {"seed": 3}}' > badsweep.json
expect_error 2 "sweep.seed" e submit badsweep.json

# analyze --jobs: the edwards analyze document, computed by the server on the stored taps
# (50 taps, the fewest it analyses); a job with fewer is not ready.
fifty=$(e submit fifty.json)
e watch "$fifty" 2> /dev/null || fail "watch the 50-tap job"
e analyze --jobs "$fifty" --reference "$fifty" --bootstrap 20 --json > analysis.json 2> err.txt ||
  fail "analyze --jobs: $(cat err.txt)"
python3 -c "
import json; d = json.load(open('analysis.json'))
assert d['series'][0]['name'] == 'jobs/$fifty' and d['series'][0]['n'] == 50, d" ||
  fail "analyze --jobs: $(cat analysis.json)"
expect_error 1 "FAILED_PRECONDITION: series 'jobs/$id'.*at least 50" \
  e analyze --jobs "$id" --reference "$id"
rc=0
e analyze --jobs "$id" --reference "$id" --test-area 0.01 > /dev/null 2> err.txt || rc=$?
[ $rc -ne 0 ] && grep -q "not available with --jobs" err.txt || fail "analyze --jobs --test-area"

kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[ $rc -eq 0 ] || fail "edwardsd exit $rc after SIGTERM"
echo "server_client: ok"
