#!/usr/bin/env bash
# scripts/paper_study.py findings on committed job folders (copied; some scenes edited to give
# three points per protocol, so the numbers are not physics): every finding has its row, a point
# below --min-taps is listed as not analysed, pilots and -dtX twins are left out, the β, fit and
# protocol p-value are those of a direct `edwards analyze` of the same series, the figures exist.
# Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"
T="$SRC/data/timestep-study/points"
P="$TMP/study/points"
mkdir -p "$P"
cp -r "$T/negative-g-a10-verlet-5e-05" "$P/negative-g-a10"
cp -r "$T/negative-g-a20-verlet-5e-05" "$P/negative-g-a20"
cp -r "$T/negative-g-a10-gear6-5e-06" "$P/negative-g-a15"
cp -r "$T/rotating-g-f0p5-verlet-5e-05" "$P/rotating-g-f0p5"
cp -r "$T/rotating-g-f1p5-verlet-5e-05" "$P/rotating-g-f1p5"
cp -r "$T/rotating-g-f0p5-gear6-1e-05" "$P/rotating-g-f1"
# 90 taps: below --min-taps (cut: the time-step campaign's folder grows).
cp -r "$T/rotating-g-f0p5-gear6-5e-06" "$P/rotating-g-f2"
head -91 "$P/rotating-g-f2/taps.csv" > "$P/taps.tmp" && mv "$P/taps.tmp" "$P/rotating-g-f2/taps.csv"
rm -f "$P/rotating-g-f2/checkpoint.bin"
cp -r "$T/negative-g-a10-gear6-1e-05" "$P/pilot-negative-g-a10"
cp -r "$T/negative-g-a20-gear6-1e-05" "$P/negative-g-a20-dt1e-05"
# Another test area; its taps cut away (the campaign's folder grows: the test must not depend
# on how far it got), so it is a comparison point not analysed yet.
cp -r "$SRC/data/paper-study/points/negative-g-280-a20" "$P/"
head -1 "$P/negative-g-280-a20/taps.csv" > "$P/taps.tmp" && mv "$P/taps.tmp" "$P/negative-g-280-a20/taps.csv"
rm -f "$P/negative-g-280-a20/checkpoint.bin"
cp -r "$T/rotating-g-f0p5-gear6-1e-05" "$P/rotating-g-f1p5-clockwise"  # a mirror point (by name)
python3 - "$P" <<'PY'
import json, sys
def edit(point, key, value):
    path = f"{sys.argv[1]}/{point}/scene.json"
    s = json.load(open(path))
    s["protocol"][key] = value
    json.dump(s, open(path, "w"))
edit("negative-g-a15", "pulse_accel", 15)
edit("rotating-g-f1", "frequency", 1.0)
edit("rotating-g-f2", "frequency", 2.0)
# negative-g-a15's φ smoothed over 8 taps: correlated taps (τ_int ≈ 4), which analyze warns of
# (block_bootstrap_bias) and the findings list.
import csv
path = f"{sys.argv[1]}/negative-g-a15/taps.csv"
rows = list(csv.reader(open(path)))
col = rows[0].index("phi")
phi = [float(r[col]) for r in rows[1:]]
for i, r in enumerate(rows[1:]):
    window = phi[max(0, i - 7):i + 1]
    r[col] = repr(sum(window) / len(window))
csv.writer(open(path, "w", newline=""), lineterminator="\n").writerows(rows)
PY

# Segregation profiles as a campaign keeps them (segregation/POINT.csv, docs/campaign.md) for
# two points: the prepared pile (taps_done 0) and the folder's configuration; rotating-g-f1p5's
# last one replaced by a sorted pile (small grains below), which its protocol's pooled test must
# find. The other points fall back to their folder's checkpoint.
mkdir -p "$TMP/study/segregation"
for pt in negative-g-a10 rotating-g-f1p5; do
  "$BIN/edwards" snapshot "$P/$pt/scene.json" --prepared --segregation "$TMP/$pt-0.json" >/dev/null
  "$BIN/edwards" snapshot "$P/$pt" --segregation "$TMP/$pt-n.json" > /dev/null
  python3 - "$TMP/$pt-0.json" "$TMP/$pt-n.json" "$pt" > "$TMP/study/segregation/$pt.csv" <<'PY'
import json, sys
print("taps_done,time,height,small_below,large_below")
for path in sys.argv[1:3]:
    d = json.load(open(path))
    if sys.argv[3] == "rotating-g-f1p5" and d["taps_done"]:
        n, m, k = d["small_below"][-1], d["large_below"][-1], len(d["heights"])
        d["small_below"] = [min(n, round(2 * n * i / k)) for i in range(k)]  # all in the lower half
        d["large_below"] = [max(0, round(m * (2 * i / k - 1))) for i in range(k)]
        d["small_below"][-1], d["large_below"][-1] = n, m
    for h, a, b in zip(d["heights"], d["small_below"], d["large_below"]):
        print(f"{d['taps_done']},{d['time']!r},{h!r},{a},{b}")
PY
done

python3 "$SRC/scripts/paper_study.py" findings "$TMP/study" --edwards "$BIN/edwards" \
  --json "$TMP/f.json" --figures "$TMP/fig" --markdown > "$TMP/f.md" 2> "$TMP/err" ||
  fail "findings failed: $(cat "$TMP/err")"
for n in 1 2 3 4 5 6a 6b 6c 6d 7 8 9 10; do
  grep -q "^| $n | " "$TMP/f.md" || fail "markdown: no row for finding $n"
done
grep -q "^Bootstrap errors (docs/analysis.md.*negative-g-a15: tau_int" "$TMP/f.md" ||
  fail "markdown: no bootstrap-bias paragraph: $(grep -A1 'Bootstrap' "$TMP/f.md")"
grep -q "^- Not analysed yet: .*rotating-g-f2 (90 taps" "$TMP/f.md" ||
  fail "markdown: rotating-g-f2 not listed as not analysed: $(grep 'Not analysed' "$TMP/f.md")"
for f in phi_parameter-negative_g phi_parameter-rotating_g q_v beta_phi ln_z sigma_phi stress; do
  for ext in png svg json; do
    [ -s "$TMP/fig/$f.$ext" ] || fail "figure $f.$ext missing"
  done
  grep -q "^!\[$f\](.*$f.png)" "$TMP/f.md" || fail "markdown does not embed $f.png"
done
python3 - "$TMP/f.json" "$BIN/edwards" "$P" <<'PY' || fail "findings JSON: $(head -c 600 "$TMP/f.json")"
import json, subprocess, sys
def no_nan(x):
    raise AssertionError(f"{x} in the JSON")
d = json.load(open(sys.argv[1]), parse_constant=no_nan)
ex = {e["point"] for e in d["excluded"]}
assert ex == {"pilot-negative-g-a10", "negative-g-a20-dt1e-05", "rotating-g-f1p5-clockwise"}, ex
(mirror,) = d["findings"]["9"]["mirrors"]
assert mirror["point"] == "rotating-g-f1p5" and mirror["mirror"] == "rotating-g-f1p5-clockwise"
assert mirror["reading"] in ("sign flipped", "same sign") or mirror["reading"].startswith(
    "not resolved"), mirror
assert d["comparison_points"] == ["negative-g-280-a20"], d["comparison_points"]
assert [w["point"] for w in d["not_analysed"]] == ["rotating-g-f2"], d["not_analysed"]
analysed = ["negative-g-a10", "negative-g-a15", "negative-g-a20", "rotating-g-f0p5",
            "rotating-g-f1", "rotating-g-f1p5"]
assert sorted(d["analysed"]) == analysed, d["analysed"]
f = d["findings"]
assert set(f) >= {"1", "2", "3", "4", "5", "6a", "6b", "6c", "6d", "7", "8", "9", "10"}, f.keys()
assert all("verdict" in v for k, v in f.items() if k != "1"), f
# The same series under the same names through edwards analyze directly: equal numbers.
names = {v: k for k, v in d["names"].items()}
args = [sys.argv[2], "analyze", "--json", "--discard", "auto", "--reference", d["reference"],
        "--test-area", repr(0.016384)]
for p in analysed:
    label = "negative_g" if p.startswith("negative") else "rotating_g"
    args += ["--series", f"{names[p]}={sys.argv[3]}/{p}/taps.csv", "--protocol",
             f"{names[p]}={label}"]
compared = False
for method in ("kde", "logistic"):
    out = subprocess.run(args + ["--method", method], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    a = json.loads(out.stdout)
    by = {s["name"]: s for s in a["series"]}
    for s in d["series"]:
        assert s[f"beta_{method}"] == by[s["series"]]["beta"], (method, s, by[s["series"]])
        assert s["phi_mean"] == by[s["series"]]["phi_mean"], s
    q = f["6b"]["quadron"][method]
    assert q["nz_over_vg"] == a["ideal_quadron"]["nz_over_vg"], (q, a["ideal_quadron"])
    c = a["protocol_independence"]["comparisons"]
    k = f["7"]["comparison"][method]["comparisons"]
    assert k == c and all(0 <= x["p_value"] <= 1 for x in c), (k, c)
    compared = compared or bool(c)
assert compared, "no protocol comparison by either estimator"
# The correlated point, and only it, is listed with the blocks' bias.
assert [b["point"] for b in d["bootstrap_bias"]] == ["negative-g-a15"], d["bootstrap_bias"]
assert "% low" in d["bootstrap_bias"][0]["warning"], d["bootstrap_bias"]
# The figures' analysis is the findings' (kept taps, same names).
b = json.load(open(f"{sys.argv[1].rsplit('/', 1)[0]}/fig/beta_phi.json"))
kde = {s["series"]: s["beta_kde"] for s in d["series"]}
assert {s["name"]: s["beta"] for s in b["series"]} == kde, (b["series"], kde)
PY
# Segregation (finding 10): each analysed point with a checkpoint has its test, and the test
# itself: χ² quantiles, a well-mixed profile passes, a sorted one (small grains below) fails.
python3 - "$TMP/f.json" "$SRC/scripts/paper_study.py" <<'PY' || fail "segregation"
import importlib.util, json, sys
d = json.load(open(sys.argv[1]))
f10 = d["findings"]["10"]
tested = [q for q in f10["points"]]
assert len(tested) == 6 and all(0 <= q["p_value"] <= 1 for q in tested), tested
by = {q["point"]: q for q in tested}
assert "prepared" in by["negative-g-a10"] and "prepared" in by["rotating-g-f1p5"], by
assert by["negative-g-a10"]["configurations"] == 1 and "prepared" not in by["negative-g-a20"]
assert by["rotating-g-f1p5"]["p_value"] < 1e-6, by["rotating-g-f1p5"]  # the sorted pile
for proto, g in f10["protocols"].items():
    mine = [q for q in tested if q["protocol"] == proto]
    assert abs(g["chi2"] - sum(q["chi2"] for q in mine)) < 1e-9 and g["dof"] == sum(
        q["dof"] for q in mine), (proto, g)
    assert g["prepared"] is None or g["prepared"]["dof"] == mine[0]["dof"], g
assert "rotating_g" in f10["segregated"] and f10["verdict"] == "disagrees", f10["segregated"]
spec = importlib.util.spec_from_file_location("paper_study", sys.argv[2])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
for x, dof, p in ((3.841459, 1, 0.05), (18.307038, 10, 0.05), (23.209251, 10, 0.01)):
    assert abs(m.chi2_sf(x, dof) - p) < 1e-6, (x, dof, m.chi2_sf(x, dof))
def profile(small_per_height, large_per_height):
    s, l = [0], [0]
    for a, b in zip(small_per_height, large_per_height):
        s.append(s[-1] + a)
        l.append(l[-1] + b)
    return {"small_below": s, "large_below": l}
assert m.mirror_reading([-3e-3, -1e-3], [1e-3, 2e-3]) == "sign flipped"
assert m.mirror_reading([-3e-3, -1e-3], [-2e-3, -1e-4]) == "same sign"
assert m.mirror_reading([-3e-3, 1e-4], [1e-3, 2e-3]).startswith("not resolved")
mixed = m.segregation_test(profile([20] * 30, [20] * 30))
assert mixed["p_value"] > 0.99 and mixed["dof"] == 9, mixed
sorted_ = m.segregation_test(profile([30] * 15 + [10] * 15, [10] * 15 + [30] * 15))
assert sorted_["p_value"] < 1e-6, sorted_
assert f10["in_time"] == {}, f10["in_time"]  # one configuration after tap 0 per point: too few
# Over time: independent well-mixed configurations give χ² − dof near 0 and no trend; a sorting
# that grows with the taps gives a positive trend; a steady sorting an excess and no trend.
import random
rng = random.Random(7)
def configuration(bias):  # 30 heights, 40 grains each; small grains' share 0.5 + bias below
    small = [sum(rng.random() < 0.5 + (bias if h < 15 else -bias) for _ in range(40))
             for h in range(30)]
    return m.segregation_test(profile(small, [40 - a for a in small]))
def history(bias_of_tap):
    return [(t, configuration(bias_of_tap(t))) for t in range(20, 420, 20)]
null = m.segregation_in_time({f"p{k}": history(lambda t: 0.0) for k in range(4)})
assert null["configurations"] == 80 and null["taps"] == [20, 400], null
assert abs(null["mean_excess_chi2"]) < 3 * null["mean_excess_chi2_stderr"], null
assert abs(null["trend_per_100_taps"]) < 3 * null["trend_per_100_taps_stderr"], null
assert abs(null["lag1_correlation"]) < 0.3, null
growing = m.segregation_in_time({f"p{k}": history(lambda t: 0.3 * t / 400) for k in range(4)})
assert growing["trend_per_100_taps"] > 5 * growing["trend_per_100_taps_stderr"], growing
steady = m.segregation_in_time({f"p{k}": history(lambda t: 0.15) for k in range(4)})
assert steady["mean_excess_chi2"] > 10 * steady["mean_excess_chi2_stderr"], steady
assert abs(steady["trend_per_100_taps"]) < 3 * steady["trend_per_100_taps_stderr"], steady
assert m.segregation_in_time({"p": history(lambda t: 0.0)[:2]}) is None  # fewer than 3
# The test band's composition: the share between the profile heights nearest the square's
# edges; a slope dφ/d(share) put in by hand is found within points (each point its own level),
# and the shift it implies is that slope times the protocols' share difference.
band = profile([10] * 10 + [30] * 10, [30] * 10 + [10] * 10)  # heights 0..20, 1 apart
band["heights"] = [float(k) for k in range(21)]
assert m.band_share(band, {"x": 0, "y": 5.2, "size": 10.0}) == (50 + 150) / 400  # heights 5..15
configs = []
for k, (proto, level, share0) in enumerate((("neg", 0.82, 0.52), ("neg", 0.83, 0.53),
                                            ("rot", 0.815, 0.55), ("rot", 0.818, 0.56))):
    for j in range(30):
        x = share0 + rng.gauss(0, 0.01)
        configs.append((f"p{k}", proto, x, level + 0.05 * (x - share0) + rng.gauss(0, 0.0005)))
c = m.test_band_composition(configs)
assert abs(c["slope"] - 0.05) < 4 * c["slope_stderr"] and c["slope_stderr"] < 0.01, c
assert c["pairs"] == 120 and c["protocols"]["neg"]["configurations"] == 60, c
assert abs(c["share_difference"] - 0.03) < 0.01, c
assert abs(c["phi_shift"] - c["slope"] * c["share_difference"]) < 1e-15, c
assert "dφ/d(share)" in m.composition_text(c)
PY
echo "paper_study_findings: ok"
