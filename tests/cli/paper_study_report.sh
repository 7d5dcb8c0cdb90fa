#!/usr/bin/env bash
# scripts/paper_study.py report on committed job folders (copied): one row per point with the
# MSER-5 transient, the halves (with the paired interval of their difference) and the cost; a
# -clockwise image gives a mirror check; a point and its -dtX twin give a time-step check
# whose p-values are edwards compare's.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
P="$SRC/data/timestep-study/points"
mkdir -p "$TMP/study/points"
cp -r "$P/negative-g-a10-verlet-5e-05" "$TMP/study/points/a10"
cp -r "$P/negative-g-a10-gear6-1e-05" "$TMP/study/points/a10-dt1e-05"
cp -r "$P/rotating-g-f1p5-verlet-5e-05" "$TMP/study/points/f1p5"
cp -r "$P/rotating-g-f1p5-verlet-5e-05" "$TMP/study/points/f1p5-clockwise"  # its mirror check

python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" > "$TMP/r.json" ||
  fail "report failed"
python3 - "$TMP/r.json" "$BIN/edwards" "$TMP/study/points" <<'PY' || fail "report: $(head -c 600 "$TMP/r.json")"
import json, subprocess, sys
d = json.load(open(sys.argv[1]))
rows = {r["point"]: r for r in d["points"]}
assert set(rows) == {"a10", "a10-dt1e-05", "f1p5", "f1p5-clockwise"}, rows.keys()
(m,) = d["mirror_checks"]  # a copy as the mirror: the same series, so every p is 1
assert m["point"] == "f1p5" and m["mirror"] == "f1p5-clockwise", m
assert m["p_mean"] == m["p_variance"] == m["p_shape"] == 1.0, m
assert m["halves_difference_ci95"][0] == m["halves_difference_ci95"][1], m
for r in rows.values():
    assert r["taps"] == 210 and r["n"] == 210 - r["discarded"], r
    assert 0.8 < r["phi_mean"] < 0.83 and r["phi_mean_ci95"][0] < r["phi_mean"] < r["phi_mean_ci95"][1]
    assert abs(r["halves_mean_rel"]) < 0.01 and 0.8 < r["halves_std_ratio"] < 1.3, r
    assert r["steps_per_tap"] > 0 and r["relaxation_max"] >= r["relaxation_mean"]
    lo, hi = r["halves_difference_ci95"]
    assert lo < r["halves_mean_rel"] < hi and hi - lo < 0.01, r
assert rows["a10"]["protocol"] == "negative_g" and rows["a10"]["parameter"] == 10
assert rows["f1p5"]["protocol"] == "rotating_g" and rows["f1p5"]["parameter"] == 1.5
(c,) = d["time_step_checks"]
assert c["point"] == "a10" and c["twin"] == "a10-dt1e-05", c
p = sys.argv[3]
out = json.loads(subprocess.run([sys.argv[2], "compare", f"{p}/a10/taps.csv",
                                 f"{p}/a10-dt1e-05/taps.csv", "--discard", "auto", "--json"],
                                check=True, capture_output=True, text=True).stdout)
assert c["p_mean"] == out["mean"]["p_value"] and c["p_shape"] == out["shape"]["p_value"], (c, out)
PY
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" --markdown \
  > "$TMP/r.md" || fail "markdown report failed"
grep -q "^| a10 | 210 |" "$TMP/r.md" || fail "markdown table: $(head -3 "$TMP/r.md")"
grep -q "^Compute: 840 taps stored; " "$TMP/r.md" || fail "compute line: $(tail -1 "$TMP/r.md")"
# --into PAGE: the same markdown between the page's markers, the rest of the page unchanged;
# a page without them is refused, unchanged.
printf 'head\n<!-- paper_study.py report: begin -->\nold\n<!-- paper_study.py report: end -->\ntail\n' \
  > "$TMP/page.md"
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" \
  --into "$TMP/page.md" || fail "--into failed"
{ printf 'head\n<!-- paper_study.py report: begin -->\n'; sed -e :a -e '/^\n*$/{$d;N;ba' -e '}' "$TMP/r.md"
  printf '<!-- paper_study.py report: end -->\ntail\n'; } > "$TMP/want.md"
cmp "$TMP/page.md" "$TMP/want.md" || fail "--into: $(diff "$TMP/page.md" "$TMP/want.md" | head -5)"
# --block NAME: the block of that name, the command's unnamed block untouched.
printf 'head\n<!-- paper_study.py report: begin -->\nold\n<!-- paper_study.py report: end -->\n<!-- paper_study.py report b2: begin -->\nold2\n<!-- paper_study.py report b2: end -->\ntail\n' \
  > "$TMP/page2.md"
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" \
  --into "$TMP/page2.md" --block b2 || fail "--into --block failed"
{ printf 'head\n<!-- paper_study.py report: begin -->\nold\n<!-- paper_study.py report: end -->\n<!-- paper_study.py report b2: begin -->\n'
  sed -e :a -e '/^\n*$/{$d;N;ba' -e '}' "$TMP/r.md"
  printf '<!-- paper_study.py report b2: end -->\ntail\n'; } > "$TMP/want2.md"
cmp "$TMP/page2.md" "$TMP/want2.md" || fail "--block: $(diff "$TMP/page2.md" "$TMP/want2.md" | head -5)"
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" \
  --block 'b 2' --into "$TMP/page2.md" 2> "$TMP/block.err" && fail "--block with a space"
grep -q -- "--block: a name" "$TMP/block.err" || fail "--block 'b 2': $(cat "$TMP/block.err")"
printf 'no markers\n' > "$TMP/bare.md"
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" \
  --into "$TMP/bare.md" 2> "$TMP/bare.err" && fail "--into a page without markers"
grep -q "needs one line '<!-- paper_study.py report: begin -->'" "$TMP/bare.err" ||
  fail "--into without markers: $(cat "$TMP/bare.err")"
[ "$(cat "$TMP/bare.md")" = "no markers" ] || fail "--into changed a page without markers"

# A left column denser than the right by 0.003 ± 0.0002 in every tap: the paired interval is
# about that difference (the taps' own scatter cancels), beyond the paper's 0.01 %.
python3 - "$TMP/study/points/a10/taps.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for k, r in enumerate(rows):
    r["phi_left"] = repr(float(r["phi_right"]) + 0.003 + (0.0002 if k % 2 else -0.0002))
w = csv.DictWriter(open(sys.argv[1], "w", newline=""), fieldnames=list(rows[0]))
w.writeheader()
w.writerows(rows)
PY
python3 "$SRC/scripts/paper_study.py" report "$TMP/study" --edwards "$BIN/edwards" > "$TMP/r2.json" ||
  fail "report of the shifted halves failed"
python3 - "$TMP/r2.json" <<'PY' || fail "shifted halves: $(head -c 600 "$TMP/r2.json")"
import json, sys
r = {r["point"]: r for r in json.load(open(sys.argv[1]))["points"]}["a10"]
lo, hi = r["halves_difference_ci95"]
d = 0.003 / r["phi_mean"]
assert lo < d < hi and hi - lo < 0.0002, (lo, hi, d)
PY
echo "paper_study_report: ok"
