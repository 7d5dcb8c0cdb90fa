#!/usr/bin/env bash
# scripts/timestep_study.py report on the committed data/timestep-study (read only; the campaign
# may still be growing it, so only what holds at any length is checked): a reference row per
# intensity with zero differences, each other row's differences and edwards compare p-values in
# range, β_rel on the stronger intensity's rows; --into replaces only its block of a page, a
# page without the markers is refused unchanged. Args: BIN_DIR SOURCE_DIR.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
TS="$SRC/scripts/timestep_study.py"
python3 "$TS" report --edwards "$BIN/edwards" > "$TMP/r.json" || fail "report"
python3 - "$TMP/r.json" "$SRC" <<'PY' || fail "report: $(head -c 600 "$TMP/r.json")"
import json, math, sys
rows = json.load(open(sys.argv[1]))
intensities = {r["intensity"] for r in rows}
assert intensities == {"negative-g-a10", "negative-g-a20", "rotating-g-f0p5", "rotating-g-f1p5"}, intensities
for i in intensities:
    refs = [r for r in rows if r["intensity"] == i and r["reference"]]
    assert len(refs) == 1 and refs[0]["d_mean"] == 0 and refs[0]["p_values"] is None, refs
for r in rows:
    assert r["n"] >= 50 and 0.79 < r["phi_mean"] < 0.83, r
    assert r["phi_mean_ci95"][0] < r["phi_mean"] < r["phi_mean_ci95"][1], r
    assert 0 <= r["not_at_rest"] <= 1 and r["relaxation"] > 0 and r["steps_per_tap"] > 0, r
    if not r["reference"]:
        assert math.isfinite(r["d_mean"]) and math.isfinite(r["d_std"]), r
        assert all(0 <= p <= 1 for p in r["p_values"]), r
# wall s/tap: the ended runs job.json recorded, taps over milliseconds, written out again here
import os
for r in rows:
    job = json.load(open(os.path.join(sys.argv[2], "data", "timestep-study", "points",
                                      f"{r['intensity']}-{r['setting']}", "job.json")))
    ended = [u for u in job.get("runs", []) if u.get("stopped_ms")]
    taps = sum(u["last_tap"] - u["first_tap"] + 1 for u in ended)
    want = sum(u["stopped_ms"] - u["started_ms"] for u in ended) / 1000 / taps if taps else None
    assert r["wall_per_tap"] == want or abs(r["wall_per_tap"] - want) < 1e-9 * want, (r, want)
    assert want is None or want > 0, r
high = [r for r in rows if r["intensity"] in ("negative-g-a20", "rotating-g-f1p5")]
assert any(r.get("beta_rel") and r["beta_rel"][0] is not None for r in high), high
PY
printf 'head\n<!-- timestep_study.py report: begin -->\nold\n<!-- timestep_study.py report: end -->\ntail\n' \
  > "$TMP/page.md"
python3 "$TS" report --edwards "$BIN/edwards" --into "$TMP/page.md" || fail "--into"
[ "$(head -2 "$TMP/page.md")" = "head
<!-- timestep_study.py report: begin -->" ] || fail "--into: head $(head -3 "$TMP/page.md")"
[ "$(tail -2 "$TMP/page.md")" = "<!-- timestep_study.py report: end -->
tail" ] || fail "--into: tail $(tail -3 "$TMP/page.md")"
grep -q '^| negative g | negative-g-a10 | gear6-5e-06 (ref) |' "$TMP/page.md" || fail "--into: no table"
grep -q '^old$' "$TMP/page.md" && fail "--into kept the old block"
printf 'no markers\n' > "$TMP/bare.md"
python3 "$TS" report --edwards "$BIN/edwards" --into "$TMP/bare.md" 2> "$TMP/bare.err" &&
  fail "--into a page without markers"
grep -q "needs one line '<!-- timestep_study.py report: begin -->'" "$TMP/bare.err" ||
  fail "--into error: $(cat "$TMP/bare.err")"
[ "$(cat "$TMP/bare.md")" = "no markers" ] || fail "the refused page changed"
echo "timestep_study report: ok"
