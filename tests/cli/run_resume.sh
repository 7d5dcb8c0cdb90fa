#!/usr/bin/env bash
# edwards run: a run killed (kill -9) or stopped (SIGTERM) and resumed gives exactly the tap
# series of an uninterrupted run; bad scenes are refused naming the field; traces repeat.
# Args: BIN_DIR SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 60 grains, short taps: about 0.1 s of wall time per tap.
python3 - "$src/scenes/small/negative-g.json" > scene.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["grains"] = [{"count": 30, "sides": 10, "circumradius": 0.009},
               {"count": 30, "sides": 10, "circumradius": 0.00636}]
s["box"]["width"] = 0.12
s["measure"]["test_volume"] = {"x": 0.025, "y": 0.025, "size": 0.07}
s["protocol"].update({"taps": 8, "period": 0.8, "pulse_accel": 15, "settle": "fixed",
                      "preparation_time": 1.0})
s["checkpoint_every"] = 2
json.dump(s, sys.stdout)
PY

"$bin/edwards" run scene.json --out ref.sqlite --csv ref.csv > ref.log 2>&1
[ "$(wc -l < ref.csv)" -eq 9 ] || fail "reference run wrote $(wc -l < ref.csv) lines"

wait_for_taps() {  # FILE N: wait until FILE has N tap rows
  for _ in $(seq 1 600); do
    [ -f "$1" ] && [ "$(($(wc -l < "$1") - 1))" -ge "$2" ] && return 0
    sleep 0.1
  done
  fail "no $2 taps in $1"
}

# kill -9 after tap 3 (last checkpoint after tap 2: tap 3 is measured again).
"$bin/edwards" run scene.json --out killed.sqlite --csv killed.csv > killed.log 2>&1 &
pid=$!
wait_for_taps killed.csv 3
kill -9 $pid
wait $pid 2>/dev/null || true
"$bin/edwards" run --resume killed.sqlite --csv killed.csv > resumed.log 2>&1 ||
  fail "resume after kill -9: $(cat resumed.log)"
cmp ref.csv killed.csv || fail "kill -9 + resume changed the tap series"
[ "$(sqlite3 killed.sqlite 'select group_concat(phi) from taps')" = \
  "$(sqlite3 ref.sqlite 'select group_concat(phi) from taps')" ] || fail "run files differ"
[ "$(sqlite3 killed.sqlite 'select status from run')" = finished ] || fail "status not finished"

# SIGTERM: stops with a checkpoint (exit 130), resumes to the same series. 40 taps, so that the
# run cannot end before the signal (8 taps of this scene last well under a second now).
python3 -c "import json; s=json.load(open('scene.json')); s['protocol']['taps']=40; json.dump(s,open('term-scene.json','w'))"
"$bin/edwards" run term-scene.json --csv term-ref.csv > term-ref.log 2>&1 ||
  fail "40-tap reference: $(cat term-ref.log)"
"$bin/edwards" run term-scene.json --out term.sqlite --csv term.csv > term.log 2>&1 &
pid=$!
wait_for_taps term.csv 2
sleep 0.3
kill -TERM $pid
rc=0
wait $pid || rc=$?
[ $rc -eq 130 ] || fail "SIGTERM exit code $rc: $(cat term.log)"
grep -q "checkpoint saved" term.log || fail "no checkpoint message: $(cat term.log)"
"$bin/edwards" run --resume term.sqlite --csv term.csv > term2.log 2>&1 || fail "resume: $(cat term2.log)"
cmp term-ref.csv term.csv || fail "SIGTERM + resume changed the tap series"

# Bad input names the field and loses nothing stored before.
python3 -c "import json; s=json.load(open('scene.json')); s['time_step']=-1e-5; json.dump(s,open('bad.json','w'))"
rc=0
"$bin/edwards" run bad.json --out bad.sqlite > bad.log 2>&1 || rc=$?
[ $rc -eq 2 ] || fail "negative time_step: exit $rc"
grep -q "time_step" bad.log || fail "message does not name time_step: $(cat bad.log)"
[ ! -e bad.sqlite ] || fail "a refused scene created a run file"
rc=0
"$bin/edwards" run scene.json --out ref.sqlite > again.log 2>&1 || rc=$?
[ $rc -ne 0 ] || fail "--out over an existing run file was accepted"
[ "$(sqlite3 ref.sqlite 'select count(*) from taps')" -eq 8 ] || fail "the refused --out damaged ref.sqlite"

# Same plain scene and seed: identical trace, twice.
python3 -c "
import json; s=json.load(open('scene.json')); s['protocol']={'kind':'none','duration':0.2}; json.dump(s,open('plain.json','w'))"
"$bin/edwards" run plain.json --trace t1.csv --trace-every 50 > /dev/null 2>&1
"$bin/edwards" run plain.json --trace t2.csv --trace-every 50 > /dev/null 2>&1
cmp t1.csv t2.csv || fail "traces differ"
head -1 t1.csv | grep -qx "t,id,x,y,angle,vx,vy,omega" || fail "trace header"

# More taps for a finished run (--resume --taps): a 5-tap run extended to 8 gives the 8-tap
# reference's series; fewer taps are refused naming the flag and the key, and change nothing.
python3 - scene.json > scene5.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["protocol"]["taps"] = 5; json.dump(s, sys.stdout)
PY
"$bin/edwards" run scene5.json --out ext.sqlite --csv ext.csv > ext.log 2>&1 || fail "5-tap run"
set +e
"$bin/edwards" run --resume ext.sqlite --taps 4 > ext_bad.log 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "--taps 4 on a 5-tap run: exit $rc"
grep -q -- "--taps: protocol.taps: 4 is not more than the run's 5 taps" ext_bad.log ||
  fail "--taps 4: $(cat ext_bad.log)"
[ "$(sqlite3 ext.sqlite 'select count(*) from taps')" = 5 ] || fail "refused extension lost taps"
"$bin/edwards" run --resume ext.sqlite --taps 8 --csv ext.csv > ext8.log 2>&1 ||
  fail "extension: $(cat ext8.log)"
cmp ref.csv ext.csv || fail "the extended series differs from the 8-tap run's"
[ "$(sqlite3 ext.sqlite 'select json_extract(scene, "$.protocol.taps") from run')" = 8 ] ||
  fail "the stored scene does not say 8 taps"

# Snapshot of the finished run.
"$bin/edwards" snapshot ref.sqlite --out final.vtp > /dev/null || fail "snapshot"
grep -q "<PolyData>" final.vtp || fail "snapshot is not PolyData"

# The segregation profile of a run file's last checkpoint (edwards snapshot --segregation)
# equals the one the run measured at that tap (measure.segregation), and counts every grain.
python3 - scene.json > seg_scene.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["measure"]["segregation"] = True
s["protocol"]["taps"] = 4
json.dump(s, sys.stdout)
PY
"$bin/edwards" run seg_scene.json --out seg.sqlite > seg.log 2>&1 || fail "segregation run"
"$bin/edwards" snapshot seg.sqlite --segregation run_profile.json --out seg.vtp > /dev/null ||
  fail "snapshot --segregation of a run file"
grep -q "<PolyData>" seg.vtp || fail "the snapshot with --segregation is not PolyData"
sqlite3 seg.sqlite 'select segregation from taps where tap = 4' > tap4.json
python3 - run_profile.json tap4.json <<'PY' || fail "segregation profile: $(cat run_profile.json)"
import json, sys
run, tap = (json.load(open(f)) for f in sys.argv[1:])
assert run["taps_done"] == 4 and run["at_tap_boundary"] is True, run
for k in ("heights", "small_below", "large_below"):
    assert run[k] == tap[k], k
assert run["small_below"][-1] == 30 and run["large_below"][-1] == 30, run
PY
# --prepared: the scene poured and settled as before its first tap, the configuration of the
# run's tap-0 checkpoint (the later ones deleted so that snapshot restores it).
"$bin/edwards" snapshot seg_scene.json --prepared --segregation prepared.json > prep.log 2>&1 ||
  fail "snapshot --prepared: $(cat prep.log)"
python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); s["protocol"]["taps"] = 1
json.dump(s, sys.stdout)' seg_scene.json > seg1_scene.json
"$bin/edwards" run seg1_scene.json --out seg0.sqlite > /dev/null 2>&1 || fail "one-tap run"
sqlite3 seg0.sqlite 'delete from checkpoints where tap > 0'
"$bin/edwards" snapshot seg0.sqlite --segregation tap0.json > /dev/null || fail "snapshot of tap 0"
python3 - prepared.json tap0.json <<'PY' || fail "prepared profile: $(cat prepared.json)"
import json, sys
prepared, tap0 = (json.load(open(f)) for f in sys.argv[1:])
assert prepared["taps_done"] == 0 and prepared["at_tap_boundary"] is True, prepared
assert prepared == tap0, (prepared, tap0)
PY
"$bin/edwards" snapshot seg.sqlite --prepared --segregation x.json > prep_bad.log 2>&1 &&
  fail "--prepared of a run file"
grep -q -- "--prepared" prep_bad.log || fail "--prepared of a run file: $(cat prep_bad.log)"
"$bin/edwards" snapshot seg.sqlite > none.log 2>&1 && fail "snapshot without an output"
grep -q -- "--out or --segregation" none.log || fail "no output: $(cat none.log)"
echo "run_resume: ok"
