#!/usr/bin/env bash
# `edwards sample` and `scripts/paper_study.py null`. The ensemble's taps against the model's
# analytic mean and variance (eq. (meanvolumeideal), (sigmaVvonv)), written out here; the fit
# (`edwards analyze`, logistic) recovers the ensemble's N z̄/V_g and β0 from series drawn at six
# β; `null` on six committed points cut to 150 taps (the campaign's folder grows: the test must
# not depend on how far it got) gives both estimators' summaries and the test with each point as the reference, its observed p is finding 7's
# p of `findings` on the same folder, a second run with the same seed gives the same sets; bad
# arguments name the field. Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"

# 1. `edwards sample` against the model's analytic moments, written out here: each cell's volume
#    uniform in [v0 − Δ, v0 + Δ] weighted by e^(−βv), v0 = V_g/(N φ_rlp), Δ = v0 − V_g/(N φ_rcp),
#    so E[V] = N (v0 − Δ L(βΔ)) and Var V = N Δ² L'(βΔ), L(x) = coth x − 1/x. At each β 4000
#    draws: the mean within 4 of its standard errors (σ_V/√n), the variance within 4 of the
#    sample variance's (σ_V² √(2/(n−1)); the sum of 75 cells is close to normal). The same seed
#    gives the same file; bad input names the field.
python3 - "$BIN/edwards" "$TMP" <<'PY' || fail "edwards sample's moments"
import csv, math, subprocess, sys
edwards, tmp = sys.argv[1:3]
n_cells, vg, rlp, rcp, n = 75, 0.1316, 0.81, 0.855, 4000
v0 = vg / (n_cells * rlp)
delta = v0 - vg / (n_cells * rcp)
for k, beta in enumerate((-2000.0, 0.0, 3000.0, 8000.0, 14000.0)):
    path = f"{tmp}/m{k}.csv"
    subprocess.run([edwards, "sample", "--cells", str(n_cells), "--grain-area", repr(vg),
                    "--beta", repr(beta), "--taps", str(n), "--seed", str(k + 3), "--out", path],
                   check=True)
    vs = [vg / float(r["phi"]) for r in csv.DictReader(open(path))]
    assert len(vs) == n
    x = beta * delta
    lang = x / 3 if abs(x) < 1e-6 else 1 / math.tanh(x) - 1 / x
    dlang = 1 / 3 if abs(x) < 1e-4 else 1 / x**2 - 1 / math.sinh(x) ** 2
    m0, v0_ = n_cells * (v0 - delta * lang), n_cells * delta**2 * dlang
    mean = math.fsum(vs) / n
    var = math.fsum((v - mean) ** 2 for v in vs) / (n - 1)
    zm = (mean - m0) / math.sqrt(v0_ / n)
    zv = (var - v0_) / (v0_ * math.sqrt(2.0 / (n - 1)))
    print(f"beta {beta:7.0f}: mean z {zm:+.2f}, variance z {zv:+.2f}")
    assert abs(zm) < 4 and abs(zv) < 4, (beta, zm, zv)
    assert min(vs) >= n_cells * (v0 - delta) - 1e-12 and max(vs) <= n_cells * (v0 + delta) + 1e-12
PY
"$BIN/edwards" sample --cells 9 --grain-area 0.1 --beta 5000 --taps 50 --seed 2 > "$TMP/s1.csv"
"$BIN/edwards" sample --cells 9 --grain-area 0.1 --beta 5000 --taps 50 --seed 2 --out "$TMP/s2.csv"
cmp -s "$TMP/s1.csv" "$TMP/s2.csv" || fail "sample: the same seed gave another series"
for bad in "--cells 0:--cells" "--grain-area -1:--grain-area" "--taps 0:--taps" \
           "--rcp 0.8:--rcp" "--beta nan:--beta"; do
  args=${bad%%:*} field=${bad##*:}
  set +e
  # shellcheck disable=SC2086
  "$BIN/edwards" sample --cells 9 --grain-area 0.1 --beta 1 --taps 5 $args > /dev/null 2> "$TMP/e"
  c=$?
  set -e
  [ "$c" = 2 ] && grep -q -- "$field" "$TMP/e" || fail "sample $args: exit $c, $(cat "$TMP/e")"
done

# 2. The fit recovers the ensemble: six series of 600 taps at β0 + β_rel, the reference at
#    β_rel = 0; `edwards analyze`'s N z̄/V_g and β0 within 4 of their standard errors.
args=()
for i in 0 1 2 3 4 5; do
  br=$(echo "-4500 -2500 -1000 0 2500 6000" | cut -d' ' -f$((i + 1)))
  "$BIN/edwards" sample --cells 75 --grain-area 0.1316 --beta $((8000 + br)) --taps 600 \
    --seed $((11 + i)) --out "$TMP/s$i.csv"
  args+=(--series "s$i=$TMP/s$i.csv")
done
"$BIN/edwards" analyze "${args[@]}" --reference s3 --grain-area 0.1316 --method logistic \
  --json > "$TMP/fit.json"
python3 - "$TMP/fit.json" <<'PY' || fail "the fit does not recover the ensemble"
import json, sys
q = json.load(open(sys.argv[1]))["ideal_quadron"]
nz, b0 = 75 / 0.1316, 8000.0
z_nz = (q["nz_over_vg"] - nz) / q["nz_over_vg_stderr"]
z_b0 = (q["beta0"] - b0) / q["beta0_stderr"]
print(f"fit: N z̄/V_g {q['nz_over_vg']:.1f} ± {q['nz_over_vg_stderr']:.1f} (truth {nz:.1f}, z "
      f"{z_nz:+.2f}); β0 {q['beta0']:.0f} ± {q['beta0_stderr']:.0f} (truth {b0:.0f}, z {z_b0:+.2f})")
assert abs(z_nz) < 4 and abs(z_b0) < 4
PY

# 3. `null` on committed points, cut to 150 taps.
P="$TMP/study/points"
mkdir -p "$P"
for pt in negative-g-480-a10 negative-g-480-a20 negative-g-480-a28 rotating-g-480-f0p5 \
          rotating-g-480-f1p5 rotating-g-480-f2; do
  cp -r "$SRC/data/paper-study/points/$pt" "$P/"
  head -151 "$P/$pt/taps.csv" > "$P/$pt/t" && mv "$P/$pt/t" "$P/$pt/taps.csv"
  rm -f "$P/$pt/checkpoint.bin"
done
PS="$SRC/scripts/paper_study.py"
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 3 --seed 5 \
  --json "$TMP/null.json" 2> "$TMP/null.err" || { cat "$TMP/null.err"; fail "null"; }
# The second run also analyses every null set with the main reference again and one further
# (`--references`): the same sets, and the main one's repeat must give the main test's p.
main_ref=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["reference"])' "$TMP/null.json")
other_ref=rotating-g-480-f1p5; [ "$main_ref" = "$other_ref" ] && other_ref=negative-g-480-a10
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 3 --seed 5 \
  --references "$main_ref,$other_ref" \
  --json "$TMP/null2.json" --markdown > "$TMP/null.md" 2>/dev/null || fail "null, second run"
python3 "$PS" findings "$TMP/study" --edwards "$BIN/edwards" --json "$TMP/findings.json" \
  > /dev/null || fail "findings"
python3 - "$TMP/null.json" "$TMP/null2.json" "$TMP/findings.json" "$other_ref" <<'PY' || fail "null's result"
import json, sys
r, r2, f = (json.load(open(p)) for p in sys.argv[1:4])
other = sys.argv[4]
def without_refs(sets):
    return [{m: {k: v for k, v in x.items() if k != "by_reference"} for m, x in one.items()}
            for one in sets]
assert r["sets"] == without_refs(r2["sets"]), "the same seed gave other sets"
for m in ("kde", "logistic"):
    s1, s2 = r["summary"][m], r2["summary"][m]
    extra = {x["reference"]: x for x in s2["null_by_reference"]}
    assert sorted(extra) == sorted([r["reference"], other]) and not s1["null_by_reference"], extra
    again = extra[r["reference"]]  # the main reference analysed again: the same test
    for one in r2["sets"]:
        if one[m].get("p_value") is not None:
            assert one[m]["by_reference"][r["reference"]]["p_value"] == one[m]["p_value"], one[m]
    assert (again["rejected"], again["sets"], again["calibrated_p_value"],
            again["observed_p_value"]) == (s1["rejected"], s1["sets"], s1["calibrated_p_value"],
                                           s1["observed_p_value"]), (again, s1)
    x = extra[other]  # the further one: its own observed p, level and calibration
    obs = next(b["p_value"] for b in s2["by_reference"] if b["reference"] == other)
    ps = [one[m]["by_reference"][other]["p_value"] for one in r2["sets"]
          if "by_reference" in one[m] and one[m]["by_reference"][other].get("p_value") is not None]
    assert x["observed_p_value"] == obs and x["sets"] == len(ps) and x["sets"] + x["failed"] == 3
    assert x["rejected"] == sum(p < 0.05 for p in ps), x
    assert x["calibrated_p_value"] == (1 + sum(p <= obs for p in ps)) / (1 + len(ps)), x
    # Analysed against the further reference indeed: another reference, other p-values.
    assert any(one[m]["by_reference"][other].get("p_value") != one[m].get("p_value")
               for one in r2["sets"] if "by_reference" in one[m]), (m, r2["sets"])
assert r["replicates"] == 3 and len(r["sets"]) == 3 and len(r["points"]) == 6
assert r["reference"] == "negative-g-480-a28" or r["reference"] in r["points"]
for m in ("kde", "logistic"):
    s = r["summary"][m]
    assert s["sets"] + s["failed"] == 3, s
    assert 0 <= s["rejected"] <= s["sets"]
    assert 0 < s["calibrated_p_value"] <= 1
    obs = f["findings"]["7"]["comparison"][m]["comparisons"][0]["p_value"]
    assert abs(s["observed_p_value"] - obs) < 1e-12, (m, s["observed_p_value"], obs)
    for proto, v in s["beta_rel_over_truth"].items():
        assert v["median"] is None or 0.3 < v["median"] < 3, (m, proto, v)
    o = s["one_curve"]
    assert o["fits"] == s["sets"] and o["truth_nz_over_vg"] == r["ensemble"]["nz_over_vg"], o
    assert o["nz_over_vg_bias"] == o["nz_over_vg_mean"] - o["truth_nz_over_vg"], o
    assert o["nz_over_vg_spread"] > 0 and o["nz_over_vg_stated_stderr_mean"] > 0, o
    q = f["findings"]["6b"]["quadron"][m]  # the study's one-curve fit is finding 6b's
    assert abs(o["study"]["nz_over_vg"] - q["nz_over_vg"]) < 1e-9, (o, q)
    refs = s["by_reference"]
    assert sorted(x["reference"] for x in refs) == sorted(r["points"]), refs
    mine = next(x for x in refs if x["reference"] == r["reference"])
    assert mine["p_value"] == s["observed_p_value"]
    assert all(x["p_value"] is None or 0 <= x["p_value"] <= 1 for x in refs)
    for one in r["sets"]:
        assert one[m].get("p_value") is None or 0 <= one[m]["p_value"] <= 1
e = r["ensemble"]
assert abs(e["nz_over_vg"] - e["fitted_nz_over_vg"]) <= 0.5 / e["grain_area"] + 1e-9
for name, p in r["points"].items():
    assert p["n"] <= 150 and p["beta"] == p["beta_rel"] + e["beta0"], (name, p)
print("null:", {m: (s["rejected"], s["calibrated_p_value"]) for m, s in r["summary"].items()})
PY
[ "$(grep -c '^| kde | ' "$TMP/null.md")" = 5 ] && [ "$(grep -c '^| logistic | ' "$TMP/null.md")" = 5 ] \
  || fail "the markdown has no row per estimator (and per further reference)"
grep -q "^| kde | $other_ref | " "$TMP/null.md" || fail "no row of the further reference"

# 3b. `--references all --methods kde`: the same sets, each analysed with every point as the
#     reference (the main one's p reused, the further one's as with `--references NAME`), and
#     the summaries over references (smallest and median p, the count below 5 %), recomputed
#     here from the sets: the study's against the null sets'.
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 3 --seed 5 \
  --references all --methods kde --json "$TMP/null3.json" --markdown > "$TMP/null3.md" \
  2>/dev/null || fail "null --references all"
python3 - "$TMP/null.json" "$TMP/null2.json" "$TMP/null3.json" "$other_ref" <<'PY' || fail "null's minimum over references"
import json, sys
r, r2, r3 = (json.load(open(p)) for p in sys.argv[1:4])
other = sys.argv[4]
assert r3["methods"] == ["kde"] and sorted(r3["summary"]) == ["kde"], r3["summary"].keys()
assert all(sorted(one) == ["kde"] for one in r3["sets"])
s1, s3 = r["summary"]["kde"], r3["summary"]["kde"]
assert sorted(x["reference"] for x in s3["null_by_reference"]) == sorted(r["points"])
per_set = []
for one, one1, one2 in zip(r3["sets"], r["sets"], r2["sets"]):
    k = one["kde"]
    assert {a: b for a, b in k.items() if a != "by_reference"} == one1["kde"], (k, one1)
    if k.get("p_value") is None:
        continue
    by = k["by_reference"]
    assert sorted(by) == sorted(r["points"]), by
    assert by[r["reference"]]["p_value"] == k["p_value"], k
    assert by[other] == one2["kde"]["by_reference"][other], (by[other], one2)
    ps = [x["p_value"] for x in by.values() if x.get("p_value") is not None]
    if ps:
        per_set.append(ps)
x = s3["over_references"]
study = {b["reference"]: b["p_value"] for b in s1["by_reference"]}
low = min(study.values())
n = len(per_set)
lo, med, cnt = x["minimum"], x["median"], x["below_5_percent"]
assert x["references"] == 6 and x["study_references_with_p"] == 6, x
assert x["incomplete"] == sum(len(ps) < 6 for ps in per_set), x
assert lo["observed_p_value"] == low and study[lo["observed_reference"]] == low, (lo, study)
mins = [min(ps) for ps in per_set]
assert lo["sets"] == n and lo["sets"] + lo["failed"] == 3, lo
assert lo["rejected"] == sum(p < 0.05 for p in mins), (lo, mins)
assert lo["calibrated_p_value"] == (1 + sum(p <= low for p in mins)) / (1 + n), (lo, mins)
def median(v):
    v = sorted(v)
    return (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2
meds = [median(ps) for ps in per_set]
m_obs = median(study.values())
assert abs(med["observed_p_value"] - m_obs) < 1e-15, (med, m_obs)
assert med["calibrated_p_value"] == (1 + sum(p <= m_obs for p in meds)) / (1 + n), (med, meds)
assert lo["null_values"] == mins and med["null_values"] == meds, (lo, med, mins, meds)
counts = [sum(p < 0.05 for p in ps) for ps in per_set]
c_obs = sum(p < 0.05 for p in study.values())
assert cnt["observed"] == c_obs and cnt["null_largest"] == max(counts), (cnt, counts)
assert cnt["calibrated_p_value"] == (1 + sum(c >= c_obs for c in counts)) / (1 + n), cnt
assert r["summary"]["kde"]["over_references"] is None  # only with `all`
print("over references: smallest", low, mins, lo["calibrated_p_value"], "median", m_obs, meds)
PY
grep -q '^| kde | smallest p (6 references' "$TMP/null3.md" && grep -q '^| kde | median p | ' "$TMP/null3.md" \
  || fail "no rows of the summaries over references"

# 3c. `--ensemble pooled`: the reweighting against a known density of states — V uniform on
#     [v0 − Δ, v0 + Δ], 3000 taps drawn at each of β = ±1000 (inverse CDF; βΔ = ±2, so the two
#     overlap); pooled, its mean V at β = 0 and 600 is the model's v0 − Δ L(βΔ) within 4 standard
#     errors (σ_V/√N_eff, Kish's N_eff = 1/Σw²: z scatters by 1.0 over 8 seeds), and
#     draws are pooled taps, the same seed the same file; then a null run on the committed
#     points: the pooled world's φ̄ at each point's fitted β is the point's own (the reweighting
#     is the joint logistic fit's: 1e-5, a few % of a standard error at 150 taps).
python3 - "$SRC/scripts" "$TMP" <<'PY' || fail "the pooled ensemble"
import math, random, sys
sys.path.insert(0, sys.argv[1])
import paper_study as ps
tmp = sys.argv[2]
vg, v0, delta, n = 0.1316, 0.16, 0.002, 3000
def draw(beta, rng):  # inverse CDF of e^(−βv) on [v0 − Δ, v0 + Δ]
    u = rng.random()
    lo, hi = v0 - delta, v0 + delta
    return lo - math.log1p(u * math.expm1(-beta * (hi - lo))) / beta
rng = random.Random(4)
taps = {f"b{b}": [vg / draw(b, rng) for _ in range(n)] for b in (-1000.0, 1000.0)}
e = ps.PooledEnsemble(taps, {"b-1000.0": -1000.0, "b1000.0": 1000.0}, vg)
for beta in (0.0, 600.0):
    x = beta * delta
    lang = 1 / math.tanh(x) - 1 / x if x else 0.0
    dlang = 1 / x**2 - 1 / math.sinh(x) ** 2 if x else 1 / 3
    mean, sd = v0 - delta * lang, delta * math.sqrt(dlang)
    w = e.weights(beta)
    got = math.fsum(wi * vg / p for wi, p in zip(w, e.phi))
    z = (got - mean) / (sd / math.sqrt(1 / math.fsum(x * x for x in w)))
    print(f"pooled at beta {beta:.0f}: mean V z {z:+.2f}")
    assert abs(z) < 4, (beta, got, mean)
e.draw(600.0, 500, 9, f"{tmp}/d1.csv")
e.draw(600.0, 500, 9, f"{tmp}/d2.csv")
a, b = open(f"{tmp}/d1.csv").read(), open(f"{tmp}/d2.csv").read()
assert a == b and a.startswith("tap,phi\n"), "the same seed gave another draw"
pool = set(e.phi)
drawn = [float(l.split(",")[1]) for l in a.splitlines()[1:]]
assert len(drawn) == 500 and all(x in pool for x in drawn)
m = e.mean_phi(600.0)
sd_phi = math.sqrt(math.fsum(wi * (p - m) ** 2 for wi, p in zip(e.weights(600.0), e.phi)))
assert abs(math.fsum(drawn) / 500 - m) < 4 * sd_phi / math.sqrt(500)
PY
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 2 --seed 5 \
  --ensemble pooled --methods kde --json "$TMP/null4.json" --markdown > "$TMP/null4.md" \
  2>/dev/null || fail "null --ensemble pooled"
python3 - "$TMP/null4.json" <<'PY' || fail "null --ensemble pooled's result"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["ensemble"]["kind"] == "pooled" and len(r["sets"]) == 2, r["ensemble"]
for name, p in r["points"].items():
    assert abs(p["pooled_phi_mean"] - p["phi_mean"]) < 1e-5, (name, p)
s = r["summary"]["kde"]
assert s["sets"] + s["failed"] == 2 and s["one_curve"]["truth_nz_over_vg"] == r["ensemble"]["fitted_nz_over_vg"]
PY
grep -q "pooled and reweighted to one density of states" "$TMP/null4.md" || fail "pooled markdown"

# 4. Bad input names the field.
set +e
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 0 2> "$TMP/e1"; c1=$?
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 1 \
  --references negative-g-480-a10,no-such-point 2> "$TMP/e3"; c3=$?
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 1 --methods kde,bayes \
  2> "$TMP/e4"; c4=$?
rm -r "$P"/rotating-g-*
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 1 2> "$TMP/e2"; c2=$?
set -e
[ "$c1" = 2 ] && grep -q -- '--replicates' "$TMP/e1" || fail "--replicates 0: $c1 $(cat "$TMP/e1")"
[ "$c2" = 1 ] && grep -q 'two protocols' "$TMP/e2" || fail "one protocol: $c2 $(cat "$TMP/e2")"
[ "$c3" = 1 ] && grep -q -- "--references: 'no-such-point' is not an analysed point" "$TMP/e3" \
  || fail "--references no-such-point: $c3 $(cat "$TMP/e3")"
[ "$c4" = 1 ] && grep -q -- "--methods: 'bayes'" "$TMP/e4" || fail "--methods bayes: $c4 $(cat "$TMP/e4")"
echo "paper_study null: ok"
