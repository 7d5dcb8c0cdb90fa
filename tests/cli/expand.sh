#!/usr/bin/env bash
# `edwards expand`: a sweep's scenes one per line, and with --facts each point's facts (the test
# square's area from the scene's own rule, checked here against the paper's geometry by hand).
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
set -euo pipefail
BIN="$1/edwards"
SRC="$2"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
field() { python3 -c "import json,sys; print(json.loads(sys.stdin.readline())[sys.argv[1]])" "$1"; }
close() { python3 -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) < 1e-12 else 1)" "$1" "$2"; }

# The 480 mm sweep: 12 points, one scene per line, the facts of each.
n=$("$BIN" expand "$SRC/scenes/paper/negative-g-480.sweep.json" | wc -l)
[ "$n" -eq 12 ] || fail "the 480 mm negative-g sweep has $n points, not 12"
"$BIN" expand "$SRC/scenes/paper/negative-g-480.sweep.json" --facts > "$TMP/facts"
[ "$(wc -l < "$TMP/facts")" -eq 12 ] || fail "--facts: not one line per point"
# The paper's 400 mm test square fits the 480 mm box.
close "$(head -1 "$TMP/facts" | field test_area)" 0.16 || fail "480 mm test area $(head -1 "$TMP/facts")"
[ "$(head -1 "$TMP/facts" | field grains)" = 1184 ] || fail "grains: $(head -1 "$TMP/facts")"
[ "$(head -1 "$TMP/facts" | field protocol)" = negative_g ] || fail "protocol: $(head -1 "$TMP/facts")"
# The 280 mm box: the square shrinks to the width less two grain diameters each side,
# 0.28 - 4 * 0.018 = 0.208 m (docs/physics.md, decision 1).
a=$("$BIN" expand "$SRC/scenes/paper/negative-g-280-a20.json" --facts | field test_area)
close "$a" 0.043264 || fail "280 mm test area $a, not 0.208^2"
# The square itself: two largest diameters (0.036 m) above the floor, centred between the walls.
v=$("$BIN" expand "$SRC/scenes/paper/negative-g-280-a20.json" --facts | field test_volume)
python3 - "$v" <<'PY' || fail "280 mm test volume $v"
import ast, sys
v = ast.literal_eval(sys.argv[1])
assert abs(v["size"] - 0.208) < 1e-12 and abs(v["y"] - 0.036) < 1e-12, v
assert abs(v["x"] - (0.28 - 0.208) / 2) < 1e-12, v
PY
# --index picks one point, with or without --facts.
[ "$("$BIN" expand "$SRC/scenes/paper/rotating-g-480.sweep.json" --index 2 --facts | wc -l)" -eq 1 ] ||
  fail "--index with --facts"
# An explicit test volume is taken as it is.
python3 - "$SRC/scenes/small/negative-g.json" > "$TMP/small.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["measure"]["test_volume"] = {"x": 0.02, "y": 0.02, "size": 0.1}
json.dump(s, sys.stdout)
PY
close "$("$BIN" expand "$TMP/small.json" --facts | field test_area)" 0.01 || fail "explicit test volume"
# A bad scene: exit 2, the key named.
python3 -c "import json; s=json.load(open('$TMP/small.json')); s['time_step']=-1; json.dump(s, open('$TMP/bad.json','w'))"
set +e
"$BIN" expand "$TMP/bad.json" --facts 2> "$TMP/err"; rc=$?
set -e
[ $rc -eq 2 ] && grep -q "time_step" "$TMP/err" || fail "bad scene: exit $rc, $(cat "$TMP/err")"
echo "expand: ok"
