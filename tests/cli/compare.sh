#!/usr/bin/env bash
# `edwards compare A B`: each test sees only its own difference; bad input names the flag.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
set -euo pipefail
BIN="$1/edwards"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

gen() {  # seed mean sd taps: sums of 12 uniforms (awk's generator, fixed seeds)
  awk -v seed="$1" -v m="$2" -v s="$3" -v n="$4" 'BEGIN {
    srand(seed); print "tap,phi,at_rest";
    for (t = 1; t <= n; t++) { z = -6; for (k = 0; k < 12; k++) z += rand();
      printf "%d,%.17g,1\n", t, m + s * z } }'
}
gen 1 0.818 0.003 400 > "$TMP/a.csv"
# The same taps shifted by 0.002 (five standard errors... of 0.003/sqrt(400) = 1.5e-4: 13):
# the mean test must see it, the variance and shape tests must not (identical spread, shape).
awk -F, 'NR == 1 { print; next } { printf "%s,%.17g,%s\n", $1, $2 + 0.002, $3 }' "$TMP/a.csv" > "$TMP/shifted.csv"
# The same taps stretched about their mean: only the variance differs.
awk -F, 'NR == 1 { print; next } { printf "%s,%.17g,%s\n", $1, 0.818 + 1.5 * ($2 - 0.818), $3 }' \
  "$TMP/a.csv" > "$TMP/wide.csv"

p() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d[sys.argv[2]]['p_value'])" "$@"; }
below() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$1" "$2"; }

"$BIN" compare "$TMP/a.csv" "$TMP/a.csv" --json > "$TMP/self.json"
for t in mean variance shape; do
  [ "$(p "$TMP/self.json" $t)" = "1.0" ] || fail "a series against itself: $t p = $(p "$TMP/self.json" $t), not 1"
done

"$BIN" compare "$TMP/a.csv" "$TMP/shifted.csv" --json > "$TMP/shift.json"
below "$(p "$TMP/shift.json" mean)" 1e-6 || fail "the shift was not found: $(p "$TMP/shift.json" mean)"
below 0.99 "$(p "$TMP/shift.json" variance)" || fail "variance p $(p "$TMP/shift.json" variance) for a shift"
below 0.99 "$(p "$TMP/shift.json" shape)" || fail "shape p $(p "$TMP/shift.json" shape) for a shift"

"$BIN" compare "$TMP/a.csv" "$TMP/wide.csv" --json > "$TMP/wide.json"
below "$(p "$TMP/wide.json" variance)" 1e-6 || fail "the width was not found"
below 0.99 "$(p "$TMP/wide.json" shape)" || fail "shape p $(p "$TMP/wide.json" shape) for a stretch"

# --discard auto: MSER-5 per series, reported with the rule.
"$BIN" compare "$TMP/a.csv" "$TMP/shifted.csv" --discard auto --json > "$TMP/auto.json"
grep -q '"discard_rule": "mser-5"' "$TMP/auto.json" || fail "no discard rule in the JSON"
# (Into a file first: `| grep -q` under pipefail fails if grep's early exit ends the writer.)
"$BIN" compare "$TMP/a.csv" "$TMP/shifted.csv" --discard 7 --json > "$TMP/seven.json"
grep -q '"discarded": 7' "$TMP/seven.json" || fail "--discard 7 not applied"
"$BIN" compare "$TMP/a.csv" "$TMP/shifted.csv" > "$TMP/text.txt"
grep -q "Welch t" "$TMP/text.txt" || fail "no text output"

# Bad input: exit 2, the flag or file named.
set +e
"$BIN" compare "$TMP/a.csv" "$TMP/a.csv" --discard some 2> "$TMP/err"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--discard: 'some'" "$TMP/err" || fail "bad --discard: exit $rc, $(cat "$TMP/err")"
"$BIN" compare "$TMP/a.csv" "$TMP/a.csv" --discard 390 2> "$TMP/err"; rc=$?
[ $rc -eq 2 ] && grep -q "10 taps, the comparison needs at least 20" "$TMP/err" || fail "too few taps: exit $rc, $(cat "$TMP/err")"
"$BIN" compare "$TMP/a.csv" "$TMP/missing.csv" 2> "$TMP/err"; rc=$?
[ $rc -eq 2 ] && grep -q "missing.csv" "$TMP/err" || fail "missing file: exit $rc, $(cat "$TMP/err")"
set -e
echo "compare: ok"
