#!/usr/bin/env bash
# scripts/demo, the README's main job, end to end on the suite's build (EDWARDS_BIN: nothing
# installed or built): edwardsd on a fresh database, both protocols' sweeps through the server,
# the Python client following them, the server's compactivity table, the figures, the HTTP
# endpoints, a clean stop. 60 taps a job (the analysis needs 50 after the transient; the
# README's default is 80), two to three minutes of both cores. Then: a DEMO_OUT that holds a database
# is refused before anything starts, and so is an EDWARDS_BIN without the programs.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
cd "$TMP"
out=$TMP/out
rc=0
EDWARDS_BIN=$BIN DEMO_TAPS=60 DEMO_OUT=$out bash "$SRC/scripts/demo" > demo.log 2>&1 || rc=$?
[ $rc -eq 0 ] || fail "scripts/demo exited $rc: $(tail -30 demo.log)"
for step in "== 1. edwardsd on a fresh database" "== 3. progress" "== 4. compactivity table" \
  "== 5. figures" "== 6. the same results over HTTP" "edwardsd exited with status 0"; do
  grep -qF "$step" demo.log || fail "no '$step' in: $(cat demo.log)"
done
grep -q 'edwards_jobs{state="SUCCEEDED"} 4' demo.log || fail "not 4 jobs succeeded: $(cat demo.log)"
grep -q 'edwards_taps_total 240' demo.log || fail "not 240 taps: $(cat demo.log)"
# The table: the reference and three beta_rel with errors; the quadron fit and the protocols.
grep -Eq '^jobs/1 negative-g-pulse_accel=8\.0 +55 .* reference' demo.log || fail "table: $(cat demo.log)"
[ "$(grep -Ec '^jobs/[234] .* -?[0-9]+ \+- [0-9]+ ' demo.log)" = 3 ] || fail "table: $(cat demo.log)"
grep -q '^ideal quadron fit: N z/V_g = [0-9]* +- [0-9]* 1/m^2' demo.log || fail "fit: $(cat demo.log)"
grep -q 'protocol independence negative_g vs rotating_g: ' demo.log || fail "protocols: $(cat demo.log)"
# The server's analysis document, as the table read it: every number finite, 55 taps a series.
python3 - "$out/analysis.json" <<'PY' || fail "analysis.json: $(head -c 600 "$out/analysis.json")"
import json, math, sys
a = json.load(open(sys.argv[1]))
assert [s["name"] for s in a["series"]] == ["jobs/1", "jobs/2", "jobs/3", "jobs/4"], a["series"]
for s in a["series"]:
    assert s["n"] == 55 and 0.7 < s["phi_mean"] < 0.9, s
    assert math.isfinite(s["beta_rel"]) and (s["name"] == "jobs/1") == (s["beta_rel"] == 0), s
assert math.isfinite(a["ideal_quadron"]["nz_over_vg"]), a["ideal_quadron"]
PY
for f in phi_tap phi_parameter densities q_v beta_phi ln_z sigma_phi stress segregation; do
  for ext in png svg json; do
    [ -s "$out/figures/$f.$ext" ] || fail "no figure $f.$ext: $(ls "$out/figures")"
  done
done
[ "$(head -c 8 "$out/figures/phi_tap.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
  fail "phi_tap.png is not a PNG"
for f in edwards.sqlite server.log negative-g.sweep.json rotating-g.sweep.json; do
  [ -s "$out/$f" ] || fail "no $f in DEMO_OUT"
done

# A second demonstration into the same DEMO_OUT: refused (exit 2), the database untouched.
before=$(sha256sum "$out/edwards.sqlite")
rc=0
EDWARDS_BIN=$BIN DEMO_TAPS=60 DEMO_OUT=$out bash "$SRC/scripts/demo" > again.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "edwards.sqlite exists" again.log || fail "a second demo: exit $rc: $(cat again.log)"
[ "$(sha256sum "$out/edwards.sqlite")" = "$before" ] || fail "the refused demo changed the database"
rc=0
EDWARDS_BIN=$TMP DEMO_OUT=$TMP/other bash "$SRC/scripts/demo" > nobin.log 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "EDWARDS_BIN: no edwards in" nobin.log || fail "EDWARDS_BIN without programs: exit $rc: $(cat nobin.log)"
echo "demo: ok"
