#!/usr/bin/env bash
# `edwards convergence` on the drop scene: table and CSV, errors shrinking with dt, refused
# rows, bad scenes and options. Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
set -euo pipefail
BIN="$1/edwards"
SRC="$2"
DROP="$SRC/scenes/convergence/drop.json"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$BIN" convergence "$DROP" --reference-time-step 1e-7 --csv "$TMP/drop.csv" --quiet \
  > "$TMP/table" 2> "$TMP/err" || fail "exit code $? on drop.json: $(cat "$TMP/err")"
head -2 "$TMP/table" | grep -q "pos_rms" || fail "no table header"
header=$(head -1 "$TMP/drop.csv")
[ "$header" = "role,integrator,time_step,steps,steps_per_contact,damping_number,wall_seconds,position_rms,position_max,angle_rms,angle_max,kinetic_energy_per_grain,kinetic_energy_error,restitution,restitution_error,status" ] \
  || fail "CSV header: $header"
# reference + check + 2 integrators x 5 time steps
[ "$(wc -l < "$TMP/drop.csv")" -eq 13 ] || fail "expected 12 rows"
grep -q '^reference,gear6,1e-07,100000,' "$TMP/drop.csv" || fail "reference row"
# 1e-4 resolves a contact with fewer than 10 steps: refused, with empty numbers.
grep -q '^run,gear6,1e-04,0,[0-9.e-]*,[0-9.e-]*,,,,,,,,,,"refused: time step' "$TMP/drop.csv" \
  || fail "1e-4 not refused with empty fields"
grep -qiE 'nan|inf' <(cut -d, -f1-15 "$TMP/drop.csv") && fail "non-finite number in the CSV"

# The restitution is that of the model (about 0.566 at 0.5 m/s), and gear6's errors shrink.
awk -F, '$1 == "reference" { if ($14 < 0.55 || $14 > 0.58) exit 1 }' "$TMP/drop.csv" \
  || fail "reference restitution out of range"
awk -F, '$1 == "run" && $2 == "gear6" && $16 == "ok" {
    n++; if (n > 1 && !($15 < prev_e && $8 < prev_p)) bad = 1; prev_e = $15; prev_p = $8 }
  END { if (n < 3 || bad) exit 1 }' "$TMP/drop.csv" \
  || fail "gear6 errors do not shrink with dt: $(grep '^run,gear6' "$TMP/drop.csv")"

# --allow-unstable runs gear6 at 5e-5 (refused by the 6-contact stability check otherwise)
# but still refuses 1e-4.
grep -q '^run,gear6,5e-05,0,.*"refused: time step 5e-05 s is unstable' "$TMP/drop.csv" \
  || fail "gear6 5e-5 not refused as unstable"
"$BIN" convergence "$DROP" --time-steps 1e-4,5e-5 --integrators gear6 --allow-unstable \
  --no-reference-check --csv "$TMP/unstable.csv" --quiet > /dev/null || fail "--allow-unstable"
grep -q '^run,gear6,5e-05,200,.*,ok$' "$TMP/unstable.csv" || fail "gear6 5e-5 did not run"
grep -q '^run,gear6,1e-04,0,.*refused' "$TMP/unstable.csv" || fail "1e-4 ran"
[ "$(wc -l < "$TMP/unstable.csv")" -eq 4 ] || fail "--no-reference-check still checked"

# A time step that does not divide the duration is a refused row, not a wrong comparison.
"$BIN" convergence "$DROP" --time-steps 3e-5 --integrators verlet --reference-time-step 1e-6 --quiet > "$TMP/t3" \
  || fail "3e-5"
grep -q "refused: the duration 0.01 s is not a whole number of steps" "$TMP/t3" \
  || fail "no message for 3e-5"

# Bad scenes and options: a clear message and a non-zero exit.
expect_fail() {  # message, then arguments
  local message="$1"
  shift
  if "$BIN" convergence "$@" > /dev/null 2> "$TMP/e"; then fail "accepted: $*"; fi
  grep -qF -- "$message" "$TMP/e" || fail "no '$message' for $*: $(cat "$TMP/e")"
}
sed 's/"kind": "none", "duration": 0.01/"kind": "negative_g", "pulse_accel": 20, "taps": 2/' \
  "$DROP" > "$TMP/tapped.json"
expect_fail 'needs protocol "none"' "$TMP/tapped.json"
expect_fail "cannot open" "$TMP/missing.json"
expect_fail "unknown integrator 'rk4'" "$DROP" --integrators gear6,rk4
expect_fail "--time-steps" "$DROP" --time-steps 1e-5,-1e-5
expect_fail "10 steps per contact" "$DROP" --reference-time-step 1e-3
expect_fail "not a whole number of reference time steps" "$DROP" --reference-time-step 3e-7
expect_fail "--duration: must be a positive" "$DROP" --duration 0
sed 's/"young_modulus": 1000/"young_modulus": -5/' "$DROP" > "$TMP/bad_material.json"
expect_fail "material.young_modulus" "$TMP/bad_material.json"
echo "ok"
