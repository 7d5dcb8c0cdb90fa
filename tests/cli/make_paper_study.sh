#!/usr/bin/env bash
# scripts/make_paper_study.py in a copy: the 24 points from scenes/paper with only the study's
# decisions changed, the pilot kept, --taps-now for rounds; the campaign file it writes is one
# that scripts/campaign accepts.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
cd "$TMP"
mkdir -p data/paper-study
cp -r "$SRC/scenes" scenes
cp -r "$SRC/data/paper-study/pilot" data/paper-study/pilot
cp "$SRC/data/paper-study/campaign.json" data/paper-study/
python3 "$SRC/scripts/make_paper_study.py" --integrator verlet --time-step 5e-5 \
  --max-relaxation 6 --taps-now 150 > out.txt || fail "make_paper_study: $(cat out.txt)"
python3 - "$SRC" "$BIN" <<'PY' || fail "the points"
import json, os, sys
src = sys.argv[1]
c = json.load(open("data/paper-study/campaign.json"))
pts = c["points"]
assert len([p for p in pts if p["scene"].startswith("pilot/")]) == 2, "the pilot is kept"
study = [p for p in pts if p["scene"].startswith("scenes/")]
assert len(study) == 24, len(study)
for p in study:
    s = json.load(open(os.path.join("data/paper-study", p["scene"])))
    assert s["integrator"] == "verlet" and s["protocol"]["settle"] == "adaptive", s["name"]
    assert s["protocol"]["max_relaxation"] == 6
    assert p.get("taps") == 150 or s["protocol"]["taps"] <= 150, p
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
echo "make_paper_study: ok"
