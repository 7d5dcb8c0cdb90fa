#!/usr/bin/env bash
# `edwards analyze` on generated tap CSVs: JSON keys, bad input messages, exit codes.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
set -euo pipefail
BIN="$1/edwards"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two Gaussian-ish series (sum of 12 uniforms, awk's generator with fixed seeds).
gen() {  # seed mean sd taps
  awk -v seed="$1" -v m="$2" -v s="$3" -v n="$4" 'BEGIN {
    srand(seed); print "tap,phi,phi_left,phi_right,kinetic_energy,at_rest";
    for (t = 1; t <= n; t++) { z = -6; for (k = 0; k < 12; k++) z += rand();
      printf "%d,%.17g,0,0,0,1\n", t, m + s * z } }'
}
gen 1 0.818 0.0029 1500 > "$TMP/ref.csv"
gen 2 0.8195 0.0029 1500 > "$TMP/a.csv"
gen 3 0.821 0.0029 1500 > "$TMP/b.csv"
printf 'tap,density\n1,0.8\n' > "$TMP/nophi.csv"
{ echo "tap,phi"; for i in $(seq 1 60); do echo "$i,0.81"; done; echo "61,nan"; } > "$TMP/bad_value.csv"

out="$TMP/out.json"
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --series b="$TMP/b.csv" \
  --series bad="$TMP/nophi.csv" --series notnum="$TMP/bad_value.csv" --reference ref \
  --grain-area 0.131 --bootstrap 20 --curves --json > "$out" 2> "$TMP/err" \
  || fail "exit code $? with one bad series"
grep -q "no 'phi' column" "$TMP/err" || fail "no message for the missing phi column"
grep -q "bad_value.csv, line 62, field 'phi'" "$TMP/err" || fail "no message for the nan"
for key in '"reference": "ref"' '"grain_area": 0.131' '"phi_mean_ci95"' '"phi_std_ci95"' \
  '"normality"' '"rejected_at_5pct"' '"slope_stderr"' '"intercept_stderr"' '"r2"' \
  '"v_range"' '"points"' '"beta_rel"' '"ln_z_rel"' '"ideal_quadron"' '"nz_over_vg"' \
  '"beta0_stderr"' '"residual_rms"' '"density"' '"q_curve"' '"pdf"'; do
  grep -q "$key" "$out" || fail "missing $key"
done
if grep -qiE 'nan|infinity' <(grep -v '"path"' "$out" | grep -v '"error"'); then
  fail "non-finite number printed"
fi

# Several references and the joint logistic fit.
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --series b="$TMP/b.csv" \
  --reference ref --references a,b --grain-area 0.131 --method logistic --bootstrap 20 --json \
  > "$TMP/refs.json" 2>/dev/null || fail "--references"
for key in '"reference_consistency"' '"offset"' '"offset_stderr"' '"rms_deviation_sigma"' \
  '"max_deviation_sigma"' '"chi2"' '"p_value"' '"consistent_at_5pct"' '"skipped"' \
  '"method": "logistic-pairwise"' '"method": "logistic"' '"phi_mean_ci95_blocking"' \
  '"phi_std_ci95_blocking"' '"blocking"'; do
  grep -q "$key" "$TMP/refs.json" || fail "missing $key with --references"
done
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref \
  --grain-area 0.131 --method logistic-pairwise --bootstrap 10 --json > /dev/null 2>&1 \
  || fail "--method logistic-pairwise"

# Same seed, same output.
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref \
  --grain-area 0.131 --bootstrap 20 --json > "$TMP/o1.json" 2>/dev/null
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref \
  --grain-area 0.131 --bootstrap 20 --json > "$TMP/o2.json" 2>/dev/null
cmp -s "$TMP/o1.json" "$TMP/o2.json" || fail "not reproducible"

# Command-line errors exit non-zero.
expect_fail() { if "$BIN" analyze "$@" > /dev/null 2> "$TMP/e"; then fail "accepted: $*"; fi; }
expect_fail --series ref="$TMP/ref.csv" --reference ref --grain-area 0.1 --kernel cauchy --json
grep -q "unknown kernel 'cauchy'" "$TMP/e" || fail "kernel message"
expect_fail --series ref="$TMP/ref.csv" --reference ref --grain-area 0.1 --method foo --json
grep -q "unknown method 'foo'" "$TMP/e" || fail "method message"
expect_fail --series ref="$TMP/ref.csv" --reference ref --json
expect_fail --series ref="$TMP/ref.csv" --reference ref --grain-area 0.1 --test-area 0.16 --json
# The analysis names the option, the command line its flag: each message begins with it.
expect_message() {  # expected-stderr-line args...
  local want="$1"; shift
  expect_fail "$@"
  [ "$(cat "$TMP/e")" = "$want" ] || fail "message: got '$(cat "$TMP/e")', want '$want'"
}
expect_message "edwards analyze: --reference: no series is named 'other'" \
  --series ref="$TMP/ref.csv" --reference other --grain-area 0.1 --json
expect_message "edwards analyze: --references: no series is named 'x'" \
  --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref --references x \
  --grain-area 0.1 --json
expect_message "edwards analyze: --references: 'ref' is the primary reference; give the others" \
  --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref --references ref \
  --grain-area 0.1 --json
expect_message "edwards analyze: --series: the name 'ref' is given twice" \
  --series ref="$TMP/ref.csv" --series ref="$TMP/a.csv" --reference ref --grain-area 0.1 --json
expect_message "edwards analyze: --grain-area: must be a positive number" \
  --series ref="$TMP/ref.csv" --reference ref --grain-area 0 --json
expect_message "edwards analyze: --test-area: must be a positive number" \
  --series ref="$TMP/ref.csv" --reference ref --test-area -1 --json
expect_message "edwards analyze: --rlp and --rcp: need 0 < phi_rlp < phi_rcp" \
  --series ref="$TMP/ref.csv" --reference ref --grain-area 0.1 --rlp 0.9 --rcp 0.85 --json
expect_fail --series ref="$TMP/nophi.csv" --reference ref --grain-area 0.1 --json
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --reference ref \
  --test-area 0.16 --method logistic --bootstrap 10 > "$TMP/text" 2>/dev/null \
  || fail "text output"
grep -q "ideal quadron" "$TMP/text" || fail "text output has no quadron line"
"$BIN" analyze --series ref="$TMP/ref.csv" --series a="$TMP/a.csv" --series b="$TMP/b.csv" \
  --reference ref --references b --grain-area 0.131 --bootstrap 20 > "$TMP/text2" 2>/dev/null \
  || fail "text output with --references"
grep -q "^reference b: offset" "$TMP/text2" || fail "text output has no reference line"
# --discard auto: each series its own MSER-5 transient. A copy of ref with a transient of
# 30 sigma over its first ~40 taps drops at least 30 of them; the steady ref drops few.
awk -F, 'NR == 1 { print; next } { t = NR - 1; printf "%s,%.17g,%s,%s,%s,%s\n", $1,
  $2 - 30 * 0.0029 * exp(-t / 10), $3, $4, $5, $6 }' "$TMP/ref.csv" > "$TMP/transient.csv"
"$BIN" analyze --series ref="$TMP/ref.csv" --series tr="$TMP/transient.csv" --reference ref \
  --grain-area 0.131 --bootstrap 10 --discard auto --json > "$TMP/auto.json" 2>/dev/null ||
  fail "--discard auto"
python3 - "$TMP/auto.json" <<'PY' || fail "--discard auto: $(head -c 400 "$TMP/auto.json")"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["discard_rule"] == "mser-5", d["discard_rule"]
by = {s["name"]: s for s in d["series"]}
assert by["tr"]["discarded"] >= 30, by["tr"]["discarded"]
assert by["ref"]["discarded"] <= 150, by["ref"]["discarded"]
assert by["tr"]["n"] == 1500 - by["tr"]["discarded"]
PY
expect_fail --series ref="$TMP/ref.csv" --reference ref --grain-area 0.1 --discard some --json
grep -q -- "--discard: 'some' is neither a number of taps nor 'auto'" "$TMP/e" ||
  fail "bad --discard: $(cat "$TMP/e")"
echo "ok"
