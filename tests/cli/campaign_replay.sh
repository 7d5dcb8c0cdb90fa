#!/usr/bin/env bash
# scripts/campaign replay: the committed paper study regenerates. The first two taps of a
# negative-g and a rotating-g point of data/paper-study (g_p = 6, f = 2), run again from their
# scene.json by this build, equal the stored taps.csv bit for bit; a stored value changed in its last digit is found (tap and
# column named, exit 1); bad input exits 2 naming the field. This pins the result bits of the
# whole engine to the study's data: a change that moves them fails here, on purpose.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
REPLAY=(python3 "$SRC/scripts/campaign" replay --bin "$BIN")

# A copy of what replay reads (scene, job, the first taps: they never change once committed),
# so that a campaign running in the source tree cannot race the test.
for p in negative-g-480-a6:a6 rotating-g-480-f2:f2; do
  P="$SRC/data/paper-study/points/${p%%:*}"
  mkdir -p "$TMP/study/points/${p#*:}"
  cp "$P/scene.json" "$P/job.json" "$TMP/study/points/${p#*:}/"
  head -n 4 "$P/taps.csv" > "$TMP/study/points/${p#*:}/taps.csv"
done

"${REPLAY[@]}" "$TMP/study" --taps 2 > "$TMP/ok.txt" || fail "replay: $(cat "$TMP/ok.txt")"
for p in a6 f2; do
  grep -q "^$p: taps 1-2 identical, bit for bit (stored by 0.1.0+" "$TMP/ok.txt" ||
    fail "replay output: $(cat "$TMP/ok.txt")"
done

# The same folder with tap 2's phi_right one unit in the last place off.
cp -r "$TMP/study/points/a6" "$TMP/study/points/a6-changed"
python3 - "$TMP/study/points/a6-changed/taps.csv" <<'PY'
import math, sys
lines = open(sys.argv[1]).read().splitlines()
head = lines[0].split(",")
row = lines[2].split(",")
k = head.index("phi_right")
row[k] = repr(math.nextafter(float(row[k]), 1.0))
lines[2] = ",".join(row)
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
set +e
"${REPLAY[@]}" "$TMP/study" a6-changed --taps 2 > "$TMP/bad.txt"
rc=$?
set -e
[ $rc -eq 1 ] || fail "a changed value: exit $rc, not 1: $(cat "$TMP/bad.txt")"
grep -q '^a6-changed: DIFFERS at tap 2: phi_right: stored ' "$TMP/bad.txt" ||
  fail "a changed value: $(cat "$TMP/bad.txt")"

# Bad input: exit 2, the field named, nothing run.
set +e
"${REPLAY[@]}" "$TMP/study" a6 --taps 0 2> "$TMP/e1.txt"; rc1=$?
"${REPLAY[@]}" "$TMP/study" no-such-point 2> "$TMP/e2.txt"; rc2=$?
"${REPLAY[@]}" "$TMP/empty" 2> "$TMP/e3.txt"; rc3=$?
set -e
[ $rc1 -eq 2 ] && grep -q -- '--taps' "$TMP/e1.txt" || fail "--taps 0: $rc1 $(cat "$TMP/e1.txt")"
[ $rc2 -eq 2 ] && grep -q 'POINT: no-such-point' "$TMP/e2.txt" || fail "unknown point: $rc2 $(cat "$TMP/e2.txt")"
[ $rc3 -eq 2 ] && grep -q 'DIR: no point folders' "$TMP/e3.txt" || fail "empty DIR: $rc3 $(cat "$TMP/e3.txt")"
echo "ok"
