#!/usr/bin/env bash
# scripts/campaign with rounds (campaign.json "rounds": every point to the first round's taps,
# then all to the next, then each to its own): two points on one worker (so that a barrier not
# kept shows: the higher priority would run on alone), stopped by SIGTERM in round 2, resumed from a fresh clone, run to the end. No tap of a round starts before every
# point has the round before (the job folders' runs, with their times, say which ran when); the
# round is found again from the committed data; the series equal uninterrupted `edwards run`s
# byte for byte. Then: at a round's end no worker waits for its last points (the finished ones
# go on early). Also: status's round line, bad rounds refused naming the field.
# Args: BIN_DIR SOURCE_DIR
# shellcheck source=lib/campaign.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/campaign.bash"
# a plans more taps than the last round, b fewer: b ends in round 2, a goes on alone after it.
# Round 2 (a 570 taps, b 420; ~50 taps a second on an idle machine) lasts 20 s or more: the
# SIGTERM, sent when the log says it has begun (the campaign sees a round's end within 2 s),
# falls in it.
export A_TAPS=900 B_TAPS=450 R1=30 R2=600

# Two small scenes (24 grains, 0.5 s taps; b another seed and pulse), and their references.
python3 - "$src/scenes/small/negative-g.json" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
s["grains"] = [{"count": 12, "sides": 10, "circumradius": 0.009},
               {"count": 12, "sides": 10, "circumradius": 0.00636}]
s["box"]["width"] = 0.1
s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
s["protocol"].update({"period": 0.5, "pulse_accel": 15, "settle": "fixed",
                      "preparation_time": 1.0})
s["checkpoint_every"] = 10
for name, seed, pulse, taps in (("a", 1, 15, "A_TAPS"), ("b", 3, 18, "B_TAPS")):
    s.update(name=name, seed=seed)
    s["protocol"].update(pulse_accel=pulse, taps=int(os.environ[taps]))
    json.dump(s, open(f"{name}.json", "w"), indent=1)
PY
pids=()
for p in a b; do
  e run "$p.json" --csv "ref-$p.csv" > "ref-$p.log" 2>&1 &
  pids+=($!)
done
wait_all "${pids[@]}"

new_repo repo
mkdir -p repo/camp
cd repo

# Bad rounds name the field; nothing starts.
mkdir bad
for r in '[]' '[30, 30]' '[120, 30]' '[0]' '[30, "x"]' '30'; do
  echo "{\"name\": \"t\", \"rounds\": $r, \"points\": [{\"scene\": \"../../a.json\"}]}" \
    > bad/campaign.json
  rc=0
  campaign run bad --for 5m > /dev/null 2> err.txt || rc=$?
  [ $rc -eq 2 ] && grep -q 'campaign.json: rounds: ' err.txt ||
    fail "rounds $r: exit $rc: $(cat err.txt)"
done
[ ! -e bad/.work/campaign.sqlite ] || fail "bad rounds started something"
rm -rf bad err.txt

cat > camp/campaign.json << EOF
{"name": "rounds", "workers": 1, "rounds": [$R1, $R2],
 "points": [{"scene": "../../a.json", "priority": 2}, {"scene": "../../b.json", "priority": 1}]}
EOF
campaign status camp > status.txt || fail "status before the start"
grep -q "^round 1 of 3 ($R1 taps a point): 0/$((2 * R1)) taps" status.txt ||
  fail "status before the start: $(cat status.txt)"
grep -Eq "^a +0/$R1 +not started .* $A_TAPS\$" status.txt || fail "status of a: $(cat status.txt)"

# 1. Until SIGTERM in round 2 (the log says when it begins).
campaign_bg run camp --for 10m --export-every 1s --commit-every 1s
for _ in $(seq 1 600); do
  grep -q "now round 2 of 3" camp/.work/campaign.log 2> /dev/null && break
  sleep 0.1
done
grep -q "round 1 of 3 ($R1 taps a point) complete" camp/.work/campaign.log ||
  fail "round 1 did not complete"
kill -TERM $campaign_pid
rc=0
wait $campaign_pid || rc=$?
campaign_pid=""
[ $rc -eq 0 ] || fail "campaign after SIGTERM exited $rc"
# (grep -q on a pipe would end git early: pipefail would see its SIGPIPE)
grep -q "; round 2 of 3 ($R2 taps a point): [0-9]* of $((R2 + B_TAPS))$" <<< "$(git log --format=%s)" ||
  fail "no commit naming round 2: $(git log --format=%s | head -3)"

# 2. A fresh clone finds round 2 in the committed folders (at least one point short of R2), and
# runs to the end.
cd "$work"
clone_repo repo clone
cd clone
campaign status camp > status.txt || fail "status in the clone"
grep -q "^round 2 of 3 ($R2 taps a point): " status.txt || fail "status in the clone: $(cat status.txt)"
grep -q "already asked for more" status.txt && fail "status in the clone: a job ahead? $(cat status.txt)"
# A job already asked for more than the round (extended early, or by hand): status says so
# beside the round, which stays the first some point has not finished (a copy, b's job raised).
cp -r camp camp-ahead
python3 - camp-ahead/points/b/job.json <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
j["taps_total"] = int(os.environ["R2"]) + 1
json.dump(j, open(sys.argv[1], "w"))
PY
campaign status camp-ahead > status.txt || fail "status with a job ahead"
grep -q "^round 2 of 3 ($R2 taps a point): .* taps (1 of the 2 points' jobs already asked for more" \
  status.txt || fail "status with a job ahead: $(cat status.txt)"
rm -r camp-ahead
campaign run camp --for 5m --export-every 1s --commit-every 1s || fail "resumed campaign exited $?"
grep -q 'stopping: every point has ended' camp/.work/campaign.log || fail "did not end"
grep -q "round 2 of 3 ($R2 taps a point) complete" camp/.work/campaign.log ||
  fail "the clone did not complete round 2"
grep -Eq 'warning|error' camp/.work/campaign.log && fail "warnings in the resumed run"
campaign status camp > status.txt || fail "status at the end"
grep -q "^last round (3 of 3: every point to its taps): " status.txt ||
  fail "status at the end: $(cat status.txt)"
grep -q "^total $((A_TAPS + B_TAPS))/$((A_TAPS + B_TAPS)) taps: done" status.txt ||
  fail "status at the end: $(cat status.txt)"
# The campaign's own rate: every tap of both points in its runs, over the time they ran.
grep -Eq "^so far $((A_TAPS + B_TAPS)) taps in [0-9.]+ h of running, [0-9]+ taps/h over all workers\$" \
  status.txt || fail "status at the end: $(cat status.txt)"

# Every run (a stretch of taps one worker measured without a stop) that goes beyond a round's
# taps starts only once every point has measured that round's: the rounds are barriers.
python3 - camp/points/a/job.json camp/points/b/job.json <<'PY' || fail "the rounds were not kept"
import json, os, sys
caps = [int(os.environ["R1"]), int(os.environ["R2"])]
planned = {"a": int(os.environ["A_TAPS"]), "b": int(os.environ["B_TAPS"])}
runs = {n: json.load(open(f))["runs"] for n, f in zip("ab", sys.argv[1:])}
for n in "ab":
    assert runs[n][-1]["last_tap"] == planned[n], (n, runs[n])
def reached(n, t):  # taps of n measured by time t
    return max([r["last_tap"] for r in runs[n] if r["stopped_ms"] <= t], default=0)
checked = 0
for n in "ab":
    for r in runs[n]:
        for c in caps:
            # A run that measures taps past round c's (first tap beyond c's share of n).
            if r["last_tap"] > min(planned[n], c):
                for m in "ab":
                    assert reached(m, r["started_ms"]) >= min(planned[m], c) or \
                        r["first_tap"] <= min(planned[n], c), (n, r, c, m, runs)
                checked += 1
assert checked >= 3, checked
# The stretches: a point never runs past a round's taps in the run that reaches them (the job
# ends there and is extended), so no run crosses a round's boundary.
for n in "ab":
    for r in runs[n]:
        for c in caps:
            assert not (r["first_tap"] <= min(planned[n], c) < r["last_tap"]), (n, r, c)
PY
order=$(grep -o '[ab]: extended from [0-9]* to [0-9]* taps' camp/.work/campaign.log | tr '\n' ';')
[ "$order" = "a: extended from $R2 to $A_TAPS taps;" ] ||
  fail "the clone's extensions: '$order' (expected only a's to its $A_TAPS)"
cd "$work"
for p in a b; do
  cut -d, -f1-10 "clone/camp/points/$p/taps.csv" > "$p.csv"
  cmp -s "$p.csv" "ref-$p.csv" ||
    fail "$p: taps.csv differs from edwards run: $(diff "$p.csv" "ref-$p.csv" | head -5)"
done

# 3. No worker waits for a round's last point: three points on two workers, rounds [300], 400
# planned. c1 and c2 run round 1 together, then c3 runs it alone; meanwhile c1, then c2, go on
# into the last round early (highest priority first), and c3 after the round.
mkdir clone/camp2
cat > clone/camp2/campaign.json << EOF
{"name": "early", "workers": 2, "rounds": [300],
 "points": [{"scene": "../../a.json", "name": "c1", "taps": 400, "priority": 3},
            {"scene": "../../a.json", "name": "c2", "taps": 400, "priority": 2},
            {"scene": "../../a.json", "name": "c3", "taps": 400, "priority": 1}]}
EOF
(cd clone && campaign run camp2 --for 5m --export-every 1s) || fail "the early campaign exited $?"
log=clone/camp2/.work/campaign.log
grep -q 'stopping: every point has ended' $log || fail "the early campaign did not end"
order=$(grep -o 'c[123]: extended from 300 to 400 taps.*\|round 1 of 2 (300 taps a point) complete' \
  $log | tr '\n' ';')
expect="c1: extended from 300 to 400 taps, early (a worker would wait);"
expect+="c2: extended from 300 to 400 taps, early (a worker would wait);"
expect+="round 1 of 2 (300 taps a point) complete;c3: extended from 300 to 400 taps;"
[ "$order" = "$expect" ] || fail "early extensions: '$order'"
for p in c1 c2 c3; do
  grep -q '"taps_done": 400,' clone/camp2/points/$p/job.json || fail "$p did not reach 400 taps"
done
echo "campaign_rounds: ok"
