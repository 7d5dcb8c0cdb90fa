#!/usr/bin/env bash
# scripts/make_paper_study.py in a copy: the 24 points from scenes/paper with only the study's
# decisions changed, the pilot kept, --rounds for the rounds; the campaign file it writes is one
# that scripts/campaign accepts (and shows the first round of).
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
cd "$TMP"
mkdir -p data/paper-study
cp -r "$SRC/scenes" scenes
cp -r "$SRC/data/paper-study/pilot" data/paper-study/pilot
cp "$SRC/data/paper-study/campaign.json" data/paper-study/
python3 "$SRC/scripts/make_paper_study.py" --integrator verlet --time-step 5e-5 \
  --max-relaxation 6 --rounds 150,400,1000 > out.txt || fail "make_paper_study: $(cat out.txt)"
python3 - "$SRC" "$BIN" <<'PY' || fail "the points"
import json, os, sys
src = sys.argv[1]
c = json.load(open("data/paper-study/campaign.json"))
assert list(c) == ["name", "workers", "rounds", "points"], list(c)
assert c["rounds"] == [150, 400, 1000], c["rounds"]
pts = c["points"]
assert len([p for p in pts if p["scene"].startswith("pilot/")]) == 2, "the pilot is kept"
study = [p for p in pts if p["scene"].startswith("scenes/")]
assert len(study) == 24, len(study)
for p in study:
    s = json.load(open(os.path.join("data/paper-study", p["scene"])))
    assert s["integrator"] == "verlet" and s["protocol"]["settle"] == "adaptive", s["name"]
    assert s["protocol"]["max_relaxation"] == 6
    assert "taps" not in p, p  # the rounds, not per-point caps
    base = s["name"].split("-dt")[0].removesuffix("-clockwise")
    ref = json.load(open(os.path.join(src, "scenes/paper", base + ".json")))
    # Only the study's decisions differ from scenes/paper.
    for k in set(ref) | set(s):
        if k in ("integrator", "time_step", "protocol", "name"):
            continue
        assert ref.get(k) == s.get(k), (s["name"], k)
    for k in set(ref["protocol"]) | set(s["protocol"]):
        if k in ("taps", "settle", "max_relaxation"):
            continue
        if k == "sense" and s["name"].endswith("-clockwise"):
            assert s["protocol"]["sense"] == "clockwise" and "sense" not in ref["protocol"]
            continue
        assert ref["protocol"].get(k) == s["protocol"].get(k), (s["name"], k)
taps = {json.load(open(os.path.join("data/paper-study", p["scene"])))["protocol"]["taps"] for p in study}
assert taps == {300, 1000, 3000}, taps
dt = [json.load(open(os.path.join("data/paper-study", p["scene"])))["time_step"] for p in study]
assert sorted(set(dt)) == [2.5e-5, 5e-5], dt
mirrored = [p["scene"] for p in study if p["scene"].endswith("-clockwise.json")]
assert mirrored == ["scenes/rotating-g-480-f1p5-clockwise.json",
                    "scenes/rotating-g-480-f2-clockwise.json"], mirrored
for m in mirrored:  # scenes the engine accepts
    assert os.system(f"{sys.argv[2]}/edwards expand data/paper-study/{m} --facts > /dev/null") == 0, m
PY
python3 "$SRC/scripts/campaign" status data/paper-study --bin "$BIN" > status.txt 2>&1 ||
  fail "campaign status refuses the campaign file: $(cat status.txt)"
grep -q "negative-g-480-a20 " status.txt || fail "status: $(cat status.txt)"
grep -q "^round 1 of 4 (150 taps a point): 0/" status.txt || fail "status: $(cat status.txt)"
grep -q "^total 0/29400 taps" status.txt || fail "status: $(cat status.txt)"
# --mirror-taps raises the two mirror points in campaign.json only: the scenes stay as they were.
cp -r data/paper-study/scenes scenes-before
python3 "$SRC/scripts/make_paper_study.py" --integrator verlet --time-step 5e-5 \
  --max-relaxation 6 --rounds 150,400,1000 --mirror-taps 1000 > out.txt ||
  fail "make_paper_study --mirror-taps: $(cat out.txt)"
diff -r scenes-before data/paper-study/scenes > /dev/null || fail "--mirror-taps changed a scene"
python3 - <<'PY' || fail "--mirror-taps: the points"
import json
c = json.load(open("data/paper-study/campaign.json"))
raised = {p["scene"]: p["taps"] for p in c["points"] if "taps" in p}
assert raised == {"scenes/rotating-g-480-f1p5-clockwise.json": 1000,
                  "scenes/rotating-g-480-f2-clockwise.json": 1000}, raised
PY
python3 "$SRC/scripts/campaign" status data/paper-study --bin "$BIN" > status.txt 2>&1 ||
  fail "campaign status refuses the raised campaign file: $(cat status.txt)"
grep -q "^total 0/30800 taps" status.txt || fail "status with --mirror-taps: $(cat status.txt)"
rc=0
python3 "$SRC/scripts/make_paper_study.py" --integrator verlet --time-step 5e-5 \
  --mirror-taps 200 > out.txt 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q -- "--mirror-taps: 200 is below" out.txt || fail "--mirror-taps 200: exit $rc: $(cat out.txt)"
for bad in 400,150 150,x 0; do
  rc=0
  python3 "$SRC/scripts/make_paper_study.py" --integrator verlet --time-step 5e-5 \
    --rounds "$bad" > out.txt 2>&1 || rc=$?
  [ $rc -eq 2 ] && grep -q -- "--rounds: '$bad'" out.txt || fail "--rounds $bad: exit $rc: $(cat out.txt)"
done
echo "make_paper_study: ok"
