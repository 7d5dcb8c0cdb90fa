#!/usr/bin/env bash
# scripts/quadron_null.py and `scripts/paper_study.py null`. The ensemble's taps against the
# model's analytic mean and variance (eq. (phiidealquadr), (volflukbetarelation)); the C++ fit
# (`edwards analyze`, logistic) recovers the ensemble's N z̄/V_g and β0 from series drawn at six
# β; `null` on six committed points cut to 150 taps (the campaign's folder grows: the test must
# not depend on how far it got) gives both estimators' summaries and the test with each point as the reference, its observed p is finding 7's
# p of `findings` on the same folder, a second run with the same seed gives the same sets; bad
# arguments name the field. Args: BIN_DIR SOURCE_DIR. Writes only inside a mktemp directory.
# shellcheck source=lib/preamble.bash
source "$(dirname "${BASH_SOURCE[0]}")/lib/preamble.bash"

# 1. The sampler against the analytic moments: at each β, 4000 draws of V; the mean within 4
#    of its standard errors (σ_V/√n), the variance within 4 of the sample variance's (σ_V²
#    √(2/(n−1)); the sum of 75 quadrons is close to normal, so that error holds to a few %).
PYTHONPATH="$SRC/scripts" python3 - <<'PY' || fail "sampler moments"
import math, random
from quadron_null import QuadronEnsemble
e = QuadronEnsemble(570.0, 0.1316, 0.81, 0.855)
assert e.quadrons == 75, e.quadrons
rng = random.Random(7)
n = 4000
for beta in (-2000.0, 0.0, 3000.0, 8000.0, 14000.0):
    vs = [e.grain_area / e.sample_phi(beta, rng) for _ in range(n)]
    mean = math.fsum(vs) / n
    var = math.fsum((v - mean) ** 2 for v in vs) / (n - 1)
    m0, v0 = e.mean_volume(beta), e.volume_variance(beta)
    zm = (mean - m0) / math.sqrt(v0 / n)
    zv = (var - v0) / (v0 * math.sqrt(2.0 / (n - 1)))
    print(f"beta {beta:7.0f}: mean z {zm:+.2f}, variance z {zv:+.2f}")
    assert abs(zm) < 4 and abs(zv) < 4, (beta, zm, zv)
    # The extremes of 1/φ are the model's 1/φ_rcp and 1/φ_rlp + (1/φ_rlp − 1/φ_rcp).
    lo = e.grain_area / 0.81 - e.quadrons * e.half_width
    assert all(v >= lo - 1e-12 for v in vs)
# β = 0: the mean is V_g/φ_rlp exactly, the variance N z̄ Δ_q²/3.
assert abs(e.mean_volume(0.0) - e.grain_area / 0.81) < 1e-15
assert abs(e.volume_variance(0.0) - e.quadrons * e.half_width ** 2 / 3) < 1e-18
PY

# 2. The C++ fit recovers the ensemble: six series of 600 taps at β0 + β_rel, the reference
#    at β_rel = 0; N z̄/V_g and β0 within 4 of their standard errors.
PYTHONPATH="$SRC/scripts" python3 - "$TMP" > "$TMP/args" <<'PY'
import random, sys
from quadron_null import QuadronEnsemble, write_series
e = QuadronEnsemble(570.0, 0.1316, 0.81, 0.855)
rng = random.Random(11)
beta0 = 8000.0
for i, br in enumerate((-4500.0, -2500.0, -1000.0, 0.0, 2500.0, 6000.0)):
    path = f"{sys.argv[1]}/s{i}.csv"
    write_series(path, [e.sample_phi(beta0 + br, rng) for _ in range(600)])
    print(f"--series s{i}={path}")
print(f"TRUTH {e.nz_over_vg()!r} {beta0!r}")
PY
read -r _ NZ B0 < <(grep TRUTH "$TMP/args")
# shellcheck disable=SC2046
"$BIN/edwards" analyze $(grep -v TRUTH "$TMP/args") --reference s3 --test-area 0.16 \
  --method logistic --json > "$TMP/fit.json"
python3 - "$TMP/fit.json" "$NZ" "$B0" <<'PY' || fail "the fit does not recover the ensemble"
import json, sys
q = json.load(open(sys.argv[1]))["ideal_quadron"]
nz, b0 = float(sys.argv[2]), float(sys.argv[3])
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
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 3 --seed 5 \
  --json "$TMP/null2.json" --markdown > "$TMP/null.md" 2>/dev/null || fail "null, second run"
python3 "$PS" findings "$TMP/study" --edwards "$BIN/edwards" --json "$TMP/findings.json" \
  > /dev/null || fail "findings"
python3 - "$TMP/null.json" "$TMP/null2.json" "$TMP/findings.json" <<'PY' || fail "null's result"
import json, sys
r, r2, f = (json.load(open(p)) for p in sys.argv[1:4])
assert r["sets"] == r2["sets"], "the same seed gave other sets"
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
    assert p["n"] <= 150 and abs(p["phi_mean_model"] - 0.82) < 0.02, (name, p)
print("null:", {m: (s["rejected"], s["calibrated_p_value"]) for m, s in r["summary"].items()})
PY
[ "$(grep -c '^| kde | ' "$TMP/null.md")" = 2 ] && [ "$(grep -c '^| logistic | ' "$TMP/null.md")" = 2 ] \
  || fail "the markdown has no row per estimator"

# 4. Bad input names the field.
set +e
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 0 2> "$TMP/e1"; c1=$?
rm -r "$P"/rotating-g-*
python3 "$PS" null "$TMP/study" --edwards "$BIN/edwards" --replicates 1 2> "$TMP/e2"; c2=$?
set -e
[ "$c1" = 2 ] && grep -q -- '--replicates' "$TMP/e1" || fail "--replicates 0: $c1 $(cat "$TMP/e1")"
[ "$c2" = 1 ] && grep -q 'two protocols' "$TMP/e2" || fail "one protocol: $c2 $(cat "$TMP/e2")"
echo "paper_study null: ok"
