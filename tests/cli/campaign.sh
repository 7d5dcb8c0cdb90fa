#!/usr/bin/env bash
# scripts/campaign in a temporary git repository: two points (a scene, and a sweep point) run
# through edwardsd and committed as they grow; the script killed with kill -9; then, in a fresh
# clone (no work folder, only the committed files), stopped by a deadline, by SIGTERM, and run
# to the end. Every point's taps.csv, in the documented columns, equals `edwards run SCENE
# --csv` byte for byte. Also: the lock, status, export -> import -> export, idempotent import,
# damaged folders refused.
# Args: BIN_DIR SOURCE_DIR
# shellcheck source=lib/campaign.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/campaign.bash"
# The points' taps (below), for the Python checks too; b's after step 5's extension.
export A_TAPS=600 B_TAPS=360
export B_MORE=$((B_TAPS + 30))

expect_error() {  # EXIT_CODE PATTERN COMMAND...: fails with that code and a line naming PATTERN
  local code=$1 pattern=$2 rc=0
  shift 2
  "$@" > /dev/null 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || fail "$*: exit $rc, expected $code: $(cat err.txt)"
  grep -q -- "$pattern" err.txt || fail "$*: no '$pattern' in: $(cat err.txt)"
}

# FILE KEY, or POINT KEY REV (in repo/): a top-level number or string of a job.json (in commit
# REV), empty when there is none (or no such commit yet). sed, not Python: a Python start costs
# up to a second on a loaded machine, and step 1 polls this. job.json's top-level keys are the
# lines indented by two.
job_field() {
  if [ $# -eq 3 ]; then
    git show "$3:camp/points/$1/job.json" 2> /dev/null || true
  else
    cat "$1"
  fi |
    sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}\$/\1/p"
}

# Point a: 24 grains in a 0.1 m box, 0.5 s taps; checkpoints only after the preparation, at
# stops and at the end, so that a kill leaves committed taps after the committed checkpoint.
# Point b: point 1 of a two-point sweep, checkpoints every 4 taps, priority 1. A_TAPS and B_TAPS
# taps (the campaign sets them; a has the more: 2 s of step 2 leave it several seconds of taps,
# so that it still runs when step 3's signal comes, ~1 s after its start; b's ~10 s, so that
# step 1's kill finds it running); ref-*.json are the same scenes written here, for the
# reference runs.
python3 - "$src/scenes/small/negative-g.json" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
s["name"] = "a"
s["grains"] = [{"count": 12, "sides": 10, "circumradius": 0.009},
               {"count": 12, "sides": 10, "circumradius": 0.00636}]
s["box"]["width"] = 0.1
s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
s["protocol"].update({"taps": 30, "period": 0.5, "pulse_accel": 15, "settle": "fixed",
                      "preparation_time": 1.0})
s["checkpoint_every"] = 1000
json.dump(s, open("a.json", "w"), indent=1)
s["protocol"]["taps"] = int(os.environ["A_TAPS"])
json.dump(s, open("ref-a.json", "w"))
s["protocol"]["taps"] = int(os.environ["B_TAPS"])
s["name"] = "sweep-base"
s["seed"] = 5
s["checkpoint_every"] = 4
json.dump({"base": s, "sweep": {"protocol.pulse_accel": [12, 18]}}, open("sweep.json", "w"))
s["name"] = "b"
s["protocol"]["pulse_accel"] = 18
json.dump(s, open("ref-b.json", "w"))
PY
pids=()
for p in a b; do
  e run "ref-$p.json" --csv "ref-$p.csv" --out "ref-$p.sqlite" > "ref-$p.log" 2>&1 &
  pids+=($!)
done
wait_all "${pids[@]}"

new_repo repo
mkdir -p repo/camp
cat > repo/camp/campaign.json << EOF
{"name": "test", "workers": 2,
 "points": [{"scene": "../../a.json", "taps": $A_TAPS},
            {"sweep": "../../sweep.json", "index": 1, "name": "b", "taps": $B_TAPS, "priority": 1}]}
EOF
echo mine > repo/other.txt
git -C repo add other.txt  # staged by someone else: the campaign must not commit it
cd repo

# Bad input names the field.
echo '{"name": "test", "points": [{"scene": "x.json", "tap": 3}]}' > bad.json
mkdir badcamp && cp bad.json badcamp/campaign.json
expect_error 2 'points\[0\].tap: unknown key' campaign run badcamp --for 5m
expect_error 2 "'2h30' is not a duration" campaign run camp --for 2h30
rm -rf badcamp bad.json

# 1. kill -9 of the campaign once a commit holds taps of a after its checkpoint (a checkpoints
# only after its preparation, so any commit with taps of a): edwardsd gets SIGTERM from the
# kernel and checkpoints, but the last export and commit never happen.
campaign_bg run camp --for 10m --export-every 1s --commit-every 1s
# And b still running in that commit (its run lasts ~10 s), so that both resume.
ahead=0
until_time=$((SECONDS + 60))
while [ $SECONDS -lt $until_time ]; do
  a_done=$(job_field a taps_done HEAD)
  a_checkpoint=$(job_field a checkpoint_tap HEAD)
  b_done=$(job_field b taps_done HEAD)
  if [ "${a_done:-0}" -gt "${a_checkpoint:-0}" ] && [ "${b_done:-0}" -gt 0 ] &&
    [ "$b_done" -lt "$B_TAPS" ]; then
    ahead=1
    break
  fi
  sleep 0.1
done
[ $ahead -eq 1 ] ||
  fail "no commit with taps of a after its checkpoint and b running: b at $b_done; $(git log --oneline)"
server_pid=$(python3 -c 'import json; print(json.load(open("camp/.work/server.json"))["pid"])')
# Submitted highest priority first (a worker takes a job the moment it exists): b, then a.
first=$(grep -m1 -o 'queued (scene [a-z-]*' camp/.work/edwardsd.log)
[ "$first" = "queued (scene b" ] || fail "the higher priority was not submitted first: $first"
kill -9 $campaign_pid
wait $campaign_pid 2> /dev/null || true
campaign_pid=""
for _ in $(seq 1 100); do kill -0 "$server_pid" 2> /dev/null || break; sleep 0.1; done
kill -0 "$server_pid" 2> /dev/null && fail "edwardsd outlived its campaign"
grep -q 'job [0-9]*: stopped after tap' camp/.work/edwardsd.log ||
  fail "edwardsd did not stop cleanly"
# (grep -q on a pipe would end git early: pipefail would see its SIGPIPE)
grep -q '^campaign camp: ' <<< "$(git log --format=%s)" ||
  fail "no campaign commit: $(git log --oneline)"
outside=$(git log --format= --name-only | grep -v '^camp/' | grep -v '^$' || true)
[ -z "$outside" ] || fail "commits outside camp/: $outside"
# other.txt stays staged; the campaign's own files may be staged too when the kill fell between
# its `git add` and its `git commit` (the next run commits them).
staged=$(git diff --cached --name-only)
grep -qx other.txt <<< "$staged" || fail "other.txt is no longer staged"
[ -z "$(grep -v -x other.txt <<< "$staged" | grep -v '^camp/' || true)" ] ||
  fail "staged outside camp/: $staged"
grep -q '^camp/.work' <<< "$(git ls-files camp)" && fail "the work folder was committed"
declare -A committed
for p in a b; do committed[$p]=$(job_field $p taps_done HEAD); done

# The next session: a fresh clone, without the work folder, only the committed files.
cd "$work"
clone_repo repo clone
[ ! -e clone/camp/.work ] || fail "the clone has a work folder"
cd clone
campaign status camp > status.txt || fail "status in the clone"
grep -q 'not running' status.txt || fail "status: $(cat status.txt)"

# Each stop is clean: a folder exported at the stop has its checkpoint at its last tap; a folder
# of a job still measuring again taps the folder holds is left as it was (never shrinks).
check_stop() {  # WHAT
  local p f n
  for p in a b; do
    f=camp/points/$p/job.json
    n=$(job_field "$f" taps_done)
    [ "$n" -ge "${committed[$p]}" ] || fail "$1: $p went from ${committed[$p]} to $n taps"
    if [ "$(job_field "$f" checkpoint_tap)" != "$n" ]; then
      grep -q "$p: the job has [0-9]* taps, .* $n: measuring them again" camp/.work/campaign.log ||
        fail "$1: $p: checkpoint not at the last tap and not catching up"
    fi
    committed[$p]=$n
  done
  [ -z "$(git status --porcelain -- camp)" ] ||
    fail "$1: uncommitted campaign files: $(git status --porcelain)"
}

# 2. A deadline stops it midway. The work database is built from the committed folders; a
# resumes from its checkpoint and measures again the taps after it.
start=$SECONDS
campaign run camp --for 2s --stop-margin 0s --export-every 1s --commit-every 1s ||
  fail "campaign run (deadline) exited $?"
[ $((SECONDS - start)) -le 30 ] || fail "the deadline run took $((SECONDS - start)) s"
grep -q 'stopping: the deadline' camp/.work/campaign.log || fail "no deadline stop in the log"
grep -q 'imported as jobs/' camp/.work/campaign.log || fail "the clone imported nothing"
grep -q 'job 1: resumed from tap' camp/.work/edwardsd.log || fail "a did not resume"
[ "$(job_field camp/points/a/job.json taps_done)" -lt "$A_TAPS" ] || fail "a ended before the deadline"
check_stop deadline

# 3. SIGTERM to the campaign: the same clean stop. Meanwhile a second run is refused (lock)
# and status reports the points.
campaign_bg run camp --for 10m --export-every 1s --commit-every 1s
for _ in $(seq 1 200); do
  campaign status camp > status.txt 2>&1 && grep -q 'running (pid' status.txt && break
  sleep 0.1
done
grep -q 'running (pid' status.txt || fail "status does not see the run: $(cat status.txt)"
grep -Eq "^a +[0-9]+/$A_TAPS +[A-Z]+ +[0-9-]+ " status.txt || fail "status: $(cat status.txt)"
grep -Eq "^b +[0-9]+/$B_TAPS +[A-Z]+ +[0-9-]+ " status.txt || fail "status: $(cat status.txt)"
# Without --bin status uses the binaries the run pinned (camp/.work/bin), not the environment's.
EDWARDS_BIN=/nonexistent campaign status camp > status2.txt 2>&1 ||
  fail "status without a build: $(cat status2.txt)"
grep -Eq "^a +[0-9]+/$A_TAPS " status2.txt || fail "status with the pinned copy: $(cat status2.txt)"
expect_error 2 'a campaign runs there already' campaign run camp --for 5m
kill -TERM $campaign_pid
rc=0
wait $campaign_pid || rc=$?
campaign_pid=""
[ $rc -eq 0 ] || fail "campaign after SIGTERM exited $rc"
grep -q 'stopping: received SIGTERM' camp/.work/campaign.log ||
  fail "no SIGTERM stop in the log (a at $(job_field camp/points/a/job.json taps_done) of $A_TAPS)"
check_stop SIGTERM

# 4. To the end.
campaign run camp --for 5m --export-every 1s || fail "resumed campaign exited $?"
grep -q 'stopping: every point has ended' camp/.work/campaign.log || fail "did not end"
# Each export that grew a series says so (a went from under A_TAPS to A_TAPS in the clone's runs).
grep -Eq "exported: (.*, )?a [0-9]+→$A_TAPS(,|\$)" camp/.work/campaign.log || fail "no export line of a's end"
grep -Eq 'warning|error' camp/.work/campaign.log && fail "warnings in the resumed runs"
cd "$work"
for p in a b; do
  f=clone/camp/points/$p
  [ "$(job_field "$f/job.json" state)" = SUCCEEDED ] || fail "$p did not succeed"
  cut -d, -f1-10 "$f/taps.csv" > "$p.csv"
  cmp -s "$p.csv" "ref-$p.csv" ||
    fail "$p: taps.csv differs from edwards run: $(diff "$p.csv" "ref-$p.csv" | head -5)"
  # The runs cover all taps without a gap, each with its code version.
  python3 - "$f/job.json" <<'PY' || fail "$p: runs do not cover the taps: $(cat "$f/job.json")"
import json, sys
j = json.load(open(sys.argv[1]))
runs, expect = j["runs"], 1
assert len(runs) >= 2, runs
for r in runs:
    assert r["first_tap"] == expect and r["code_version"], r
    expect = r["last_tap"] + 1
assert expect == j["taps_total"] + 1, expect
PY
done

# Export -> import -> export gives the same folder; importing again adds nothing.
e import --db rt.sqlite clone/camp/points/a > import.txt || fail "import"
grep -q "imported as jobs/1 SUCCEEDED, $A_TAPS taps" import.txt || fail "import: $(cat import.txt)"
e import --db rt.sqlite clone/camp/points/a > import.txt || fail "import again"
grep -q 'already imported as jobs/1' import.txt || fail "import again: $(cat import.txt)"
[ "$(sqlite3 rt.sqlite 'select count(*) from jobs')" = 1 ] || fail "import is not idempotent"
e export --db rt.sqlite --job 1 --dir rt-a > /dev/null || fail "export"
diff -r clone/camp/points/a rt-a > /dev/null ||
  fail "round trip differs: $(diff -r clone/camp/points/a rt-a | head)"

# The last configuration of a point folder (edwards snapshot): the same segregation profile as
# the uninterrupted run's last checkpoint, every grain counted.
e snapshot clone/camp/points/a --segregation a-seg.json > /dev/null || fail "snapshot of folder a"
e snapshot ref-a.sqlite --segregation ref-a-seg.json > /dev/null || fail "snapshot of ref-a"
python3 - a-seg.json ref-a-seg.json <<'PY' || fail "segregation of folder a: $(cat a-seg.json)"
import json, os, sys
a, ref = (json.load(open(f)) for f in sys.argv[1:])
end = int(os.environ["A_TAPS"])
assert a["taps_done"] == ref["taps_done"] == end, (a["taps_done"], ref["taps_done"])
assert a == ref, (a, ref)
assert a["small_below"][-1] == 12 and a["large_below"][-1] == 12, a
assert a["at_tap_boundary"] is True, a  # a finished point's checkpoint is its last tap's
PY

# segregation/NAME.csv: the prepared pile (taps_done 0, what `edwards snapshot SCENE --prepared`
# writes) and each exported configuration at a tap's end, the last one the folder's; sorted,
# no taps_done twice, each configuration counting every grain; committed with the points.
e snapshot clone/camp/points/a/scene.json --prepared --segregation a-prep.json > /dev/null ||
  fail "snapshot --prepared of a"
python3 - clone/camp/segregation/a.csv a-prep.json a-seg.json <<'PY' ||
import csv, json, os, sys
rows = list(csv.DictReader(open(sys.argv[1])))
end = int(os.environ["A_TAPS"])
prep, last = (json.load(open(f)) for f in sys.argv[2:])
by = {}
for r in rows:
    by.setdefault(int(r["taps_done"]), []).append(r)
taps = [int(r["taps_done"]) for r in rows]
assert taps == sorted(taps), taps
assert 0 in by and end in by, sorted(by)  # and whatever the exports between them caught
for t, doc in ((0, prep), (end, last)):
    got = by[t]
    assert [float(r["height"]) for r in got] == doc["heights"], t
    assert [int(r["small_below"]) for r in got] == doc["small_below"], t
    assert [int(r["large_below"]) for r in got] == doc["large_below"], t
    assert float(got[0]["time"]) == doc["time"], t
for t, got in by.items():
    assert int(got[-1]["small_below"]) == 12 and int(got[-1]["large_below"]) == 12, t
PY
  fail "segregation/a.csv: $(head -3 clone/camp/segregation/a.csv)"
git -C clone ls-files --error-unmatch camp/segregation/a.csv camp/segregation/b.csv > /dev/null ||
  fail "the profiles are not committed"

# Damaged folders: refused naming the file, nothing written (not even a new database).
cp -r rt-a bad
python3 - bad/checkpoint.bin <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read())
b[len(b) // 2] ^= 0x10
open(sys.argv[1], "wb").write(b)
PY
expect_error 2 'bad/checkpoint.bin: ' e import --db new.sqlite bad
[ ! -e new.sqlite ] || fail "a refused import created the database"
expect_error 2 'bad/checkpoint.bin: ' e import --db rt.sqlite bad
cp rt-a/checkpoint.bin bad/
sed -i '7s/^6,0\./6,x0./' bad/taps.csv
expect_error 2 'bad/taps.csv: line 7, column phi: not a number' e import --db new.sqlite bad
[ ! -e new.sqlite ] || fail "a refused import created the database"
[ "$(sqlite3 rt.sqlite 'select count(*) from jobs')" = 1 ] || fail "a refused import added a job"
# 5. More taps: campaign.json raises b from B_TAPS to B_MORE and a by 4 taps. The finished jobs
# are extended (their scene's protocol.taps, nothing else), highest priority first (b, though a
# comes first in the file: a worker takes an extended job at once), go on from their last tap,
# and b's folder equals a B_MORE-tap `edwards run` byte for byte.
python3 - ref-b.json > ref-b-more.json <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1])); s["protocol"]["taps"] = int(os.environ["B_MORE"])
json.dump(s, sys.stdout)
PY
e run ref-b-more.json --csv ref-b-more.csv > ref-b-more.log 2>&1 || fail "reference b-more: $(cat ref-b-more.log)"
python3 - clone/camp/campaign.json <<'PY'
import json, os, sys
c = json.load(open(sys.argv[1])); c["points"][1]["taps"] = int(os.environ["B_MORE"])
c["points"][0]["taps"] = int(os.environ["A_TAPS"]) + 4
json.dump(c, open(sys.argv[1], "w"))
PY
(cd clone && campaign run camp --for 5m --export-every 1s) || fail "extended campaign exited $?"
order=$(grep -o '^[0-9: -]* [ab]: extended from [0-9]* to [0-9]* taps' clone/camp/.work/campaign.log |
  sed 's/^[0-9: -]* //' | tr '\n' ';')
[ "$order" = "b: extended from $B_TAPS to $B_MORE taps;a: extended from $A_TAPS to $((A_TAPS + 4)) taps;" ] ||
  fail "extensions (b, the higher priority, first): '$order' $(tail -5 clone/camp/.work/campaign.log)"
[ "$(job_field clone/camp/points/a/job.json taps_done)" = $((A_TAPS + 4)) ] || fail "extended a: taps_done"
grep -q 'another scene' clone/camp/.work/campaign.log && fail "more taps were taken for another scene"
f=clone/camp/points/b
[ "$(job_field "$f/job.json" state)" = SUCCEEDED ] || fail "extended b did not succeed"
[ "$(job_field "$f/job.json" taps_total)" = "$B_MORE" ] || fail "extended b: taps_total"
[ "$(python3 -c "import json; print(json.load(open('$f/scene.json'))['protocol']['taps'])")" = "$B_MORE" ] ||
  fail "extended b: the folder's scene does not say $B_MORE taps"
cut -d, -f1-10 "$f/taps.csv" > b-more.csv
cmp -s b-more.csv ref-b-more.csv || fail "extended b differs from a $B_MORE-tap run: $(diff b-more.csv ref-b-more.csv | head -5)"
echo "campaign: ok"
