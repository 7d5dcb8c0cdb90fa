#!/usr/bin/env python3
"""The report of the paper's study (issue 10, docs/reproduction.md) from the committed campaign
data alone: nothing is run again.

  scripts/paper_study.py report [DIR] [--edwards build/bin/edwards] [--markdown]
  scripts/paper_study.py findings [DIR] [--edwards BIN] [--markdown] [--json FILE]
                                  [--figures OUTDIR] [--min-taps N]
  scripts/paper_study.py null [DIR] [--edwards BIN] [--replicates N] [--seed S] [--json FILE]
                              [--references NAME,...|all] [--methods kde,logistic] [--markdown]

DIR (default data/paper-study) is a campaign folder (docs/campaign.md); every point with a
points/NAME/taps.csv is reported. Per point: its protocol and parameter (g_p or f), taps, the
transient dropped by MSER-5 (`edwards analyze --discard auto`), φ̄ and σ_φ with their
autocorrelation-corrected 95 % intervals and τ_int (`edwards analyze`), the χ² normality p for
all taps kept and for the first 100 of them (the paper: rejected at 3000 taps, not at 100), the
halves check (the test square's left and right columns: relative difference of their φ̄, and
their mean σ over σ_φ √2 — the paper: 0.01 % and within 1 % of 1), the taps measured while not
at rest, the relaxation's mean and longest, steps per tap and wall time per tap (job.json's runs).
Then the time-step checks (a point and its `-dtX` twin): `edwards compare --discard auto`'s
p-values for mean, variance and shape; and the mirror checks (a rotating point and its
`-clockwise` image): both halves' left-right differences and the same p-values.

`findings`: the paper's findings (docs/reproduction.md, "The comparison with the paper"), each
with the project's numbers and a verdict by a stated rule: from the report's per-point rows and
`edwards analyze --discard auto` of the sweep points together (kde and logistic), the figures by
`edwards plot`. Pilots and time-step twins are left out; points of another test area (the 280 mm
box) are comparison points only; points with fewer than --min-taps taps after the transient are
listed as not analysed yet.

Every number comes from the edwards binary (analysis) or is a plain count or mean of a CSV
column; the test square's area comes from `edwards expand --facts` (the scene's own rule).
"""
import argparse
import csv
import functools
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(args):
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(args[:2])}: {out.stderr.strip()}")
    return out.stdout


class Point:
    def __init__(self, folder, edwards):
        self.folder = folder
        self.name = os.path.basename(folder)
        self.taps_csv = os.path.join(folder, "taps.csv")
        with open(os.path.join(folder, "scene.json")) as f:
            self.scene = json.load(f)
        with open(os.path.join(folder, "job.json")) as f:
            self.job = json.load(f)
        with open(self.taps_csv) as f:
            self.rows = list(csv.DictReader(f))
        facts = json.loads(run([edwards, "expand", os.path.join(folder, "scene.json"),
                                "--facts"]).splitlines()[0])
        self.test_area = facts["test_area"]
        self.test_volume = facts["test_volume"]  # {x, y, size}: the square's height band
        p = self.scene["protocol"]
        self.protocol = p["kind"]
        self.parameter = p.get("pulse_accel") if self.protocol == "negative_g" else p.get("frequency")
        self.width = self.scene.get("box", {}).get("width")

    def wall_per_tap(self):
        return wall_per_tap(self.job)


def wall_per_tap(job):
    """Wall seconds per tap over a job.json's recorded runs (ended runs only, preparations
    included; docs/campaign.md); None without one."""
    runs = [r for r in job.get("runs", []) if r.get("stopped_ms")]
    taps = sum(r["last_tap"] - r["first_tap"] + 1 for r in runs)
    ms = sum(r["stopped_ms"] - r["started_ms"] for r in runs)
    return ms / 1000.0 / taps if taps else None


def analyze(edwards, point, discard, extra=()):
    """The point's series in `edwards analyze --json`; a series the analysis cannot use (exit 1,
    the document still printed) comes back with its `error`."""
    out = subprocess.run([edwards, "analyze", "--series", f"{point.name}={point.taps_csv}",
                          "--reference", point.name, "--test-area", repr(point.test_area),
                          "--discard", str(discard), "--json", *extra],
                         capture_output=True, text=True)
    if out.returncode not in (0, 1):
        raise RuntimeError(f"edwards analyze: {out.stderr.strip()}")
    return json.loads(out.stdout)["series"][0]


def kept_taps_csv(point, discard, n, tmp, tag):
    """A CSV of the first n taps after the transient (all with n None), in folder tmp/tag."""
    os.makedirs(os.path.join(tmp, tag), exist_ok=True)
    path = os.path.join(tmp, tag, f"{point.name}.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(point.rows[0].keys()))
        w.writeheader()
        for r in point.rows[discard:None if n is None else discard + n]:
            w.writerow(r)
    return path


def halves(point, discard):
    kept = point.rows[discard:]
    whole = [float(r["phi"]) for r in kept]
    left = [float(r["phi_left"]) for r in kept]
    right = [float(r["phi_right"]) for r in kept]
    mean = statistics.fmean(whole)
    d_rel = (statistics.fmean(left) - statistics.fmean(right)) / mean
    ratio = 0.5 * (statistics.stdev(left) + statistics.stdev(right)) / (
        statistics.stdev(whole) * math.sqrt(2.0))
    return d_rel, ratio


HALVES_OFFSET = 0.5  # the difference is analysed as the series 0.5 + (φ_left − φ_right)


def halves_difference_ci(edwards, point, discard, tmp):
    """The 95 % interval of the mean of φ_left − φ_right over the kept taps, relative to φ̄, with
    edwards analyze's autocorrelation correction (the two columns come from the same tap, so
    their difference is one paired series)."""
    path = os.path.join(tmp, "halves", f"{point.name}.csv")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    kept = point.rows[discard:]
    d = [float(r["phi_left"]) - float(r["phi_right"]) for r in kept]
    mean = statistics.fmean(float(r["phi"]) for r in kept)
    if max(d) - min(d) <= 1e-12:  # one difference in every tap: no scatter to estimate
        return [statistics.fmean(d) / mean] * 2
    with open(path, "w") as f:
        f.write("tap,phi\n")
        for r in kept:
            f.write(f"{r['tap']},{HALVES_OFFSET + float(r['phi_left']) - float(r['phi_right'])!r}\n")
    s = json.loads(run([edwards, "analyze", "--series", f"d={path}", "--reference", "d",
                        "--test-area", "1", "--json"]))["series"][0]
    return [(c - HALVES_OFFSET) / mean for c in s["phi_mean_ci95_autocorr"]]


def point_row(edwards, point, tmp):
    s = analyze(edwards, point, "auto")
    discard = s["discarded"]
    if "phi_mean" not in s:  # too few taps left after the transient, so far
        return {"point": point.name, "protocol": point.protocol, "parameter": point.parameter,
                "width": point.width, "taps": len(point.rows), "discarded": discard,
                "error": s.get("error", "not analysed")}
    row = {"point": point.name, "protocol": point.protocol, "parameter": point.parameter,
           "width": point.width, "taps": len(point.rows), "discarded": discard, "n": s["n"],
           "phi_mean": s["phi_mean"], "phi_mean_ci95": s["phi_mean_ci95_autocorr"],
           "phi_std": s["phi_std"], "phi_std_ci95": s["phi_std_ci95_autocorr"],
           "tau_int": s["tau_int"], "normality_p": s["normality"]["p_value"]}
    if s["n"] >= 150:
        short = kept_taps_csv(point, discard, 100, tmp, "first100")  # short-series normality
        out = run([edwards, "analyze", "--series", f"first={short}", "--reference", "first",
                   "--test-area", repr(point.test_area), "--json"])
        row["normality_p_first100"] = json.loads(out)["series"][0]["normality"]["p_value"]
    else:
        row["normality_p_first100"] = None
    row["halves_mean_rel"], row["halves_std_ratio"] = halves(point, discard)
    row["halves_difference_ci95"] = halves_difference_ci(edwards, point, discard, tmp)
    kept = point.rows[discard:]
    row["not_at_rest"] = sum(r["at_rest"] == "0" for r in kept)
    relax = [float(r["relaxation_time"]) for r in kept]
    row["relaxation_mean"], row["relaxation_max"] = statistics.fmean(relax), max(relax)
    steps = [int(r["steps"]) for r in point.rows]
    first = max(discard, 1)  # steps are counted from the run's start: per tap, differences
    row["steps_per_tap"] = (steps[-1] - steps[first - 1]) / max(1, len(steps) - first)
    row["wall_per_tap"] = point.wall_per_tap()
    return row


def compute_used(points):
    """Taps and wall time of every point's recorded runs (job.json `runs`: which code version
    measured which taps, and from when to when)."""
    taps, ms, runs, by_version = 0, 0, 0, {}
    stored = sum(len(p.rows) for p in points)
    for p in points:
        for r in p.job.get("runs", []):
            n = r["last_tap"] - r["first_tap"] + 1
            taps += n
            runs += 1
            if r.get("stopped_ms"):
                ms += r["stopped_ms"] - r["started_ms"]
            v = by_version.setdefault(r.get("code_version") or "unknown", {"taps": 0})
            v["taps"] += n
    return {"taps": stored, "taps_in_runs": taps, "job_hours": ms / 3.6e6, "runs": runs,
            "by_code_version": by_version}


def twin_base(name, names):
    """The point whose time-step twin `name` is (NAME-dtX), or None."""
    m = re.fullmatch(r"(.+)-dt([0-9.e-]+)", name)
    return m.group(1) if m and m.group(1) in names else None


def mirror_base(name, names):
    """The point whose mirror image (turned clockwise, NAME-clockwise) `name` is, or None."""
    base = name.removesuffix("-clockwise")
    return base if base != name and base in names else None


def mirror_checks(edwards, points, rows):
    """Each point and its mirror image: the halves' left-right difference of both (a difference
    the turn's sense makes changes sign) and `edwards compare` of their φ (same statistics)."""
    by_name = {p.name: p for p in points}
    checks = []
    for p in points:
        base = by_name.get(mirror_base(p.name, by_name))
        if base and "n" in rows.get(base.name, {}) and "n" in rows.get(p.name, {}):
            d = json.loads(run([edwards, "compare", base.taps_csv, p.taps_csv, "--discard",
                                "auto", "--json"]))
            checks.append({"point": base.name, "mirror": p.name,
                           "halves_difference_ci95": [rows[base.name]["halves_difference_ci95"],
                                                      rows[p.name]["halves_difference_ci95"]],
                           "taps": [rows[base.name]["n"], rows[p.name]["n"]],
                           "p_mean": d["mean"]["p_value"], "p_variance": d["variance"]["p_value"],
                           "p_shape": d["shape"]["p_value"]})
    return checks


def time_step_checks(edwards, points):
    by_name = {p.name: p for p in points}
    checks = []
    for p in points:
        base = by_name.get(twin_base(p.name, by_name))
        if base:
            d = json.loads(run([edwards, "compare", base.taps_csv, p.taps_csv, "--discard",
                                "auto", "--json"]))
            checks.append({"point": base.name, "twin": p.name, "time_step": base.scene["time_step"],
                           "twin_time_step": p.scene["time_step"],
                           "taps": [s["taps"] for s in d["series"]],
                           "mean_difference": d["mean_difference"], "std_ratio": d["std_ratio"],
                           "p_mean": d["mean"]["p_value"], "p_variance": d["variance"]["p_value"],
                           "p_shape": d["shape"]["p_value"]})
    return checks


def fmt_ci(ci, digits=5):
    return f"[{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def markdown(rows, checks, mirrors=()):
    print("| point | taps | dropped (MSER-5) | φ̄ (95 % CI) | σ_φ (95 % CI) | τ_int | χ² p all / "
          "first 100 | halves: Δφ̄ / φ̄ (95 % CI), σ ratio to √2 | not at rest | relaxation mean / max (s) "
          "| steps / tap | wall s / tap |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "error" in r:
            print(f"| {r['point']} | {r['taps']} | {r['discarded']} | not analysed yet: fewer "
                  f"than 50 taps after the transient | | | | | | | | |")
            continue
        p100 = "–" if r["normality_p_first100"] is None else f"{r['normality_p_first100']:.2f}"
        wall = "–" if r["wall_per_tap"] is None else f"{r['wall_per_tap']:.1f}"
        print(f"| {r['point']} | {r['taps']} | {r['discarded']} | {r['phi_mean']:.5f} "
              f"{fmt_ci(r['phi_mean_ci95'])} | {r['phi_std']:.5f} {fmt_ci(r['phi_std_ci95'])} | "
              f"{r['tau_int']:.2f} | {r['normality_p']:.3f} / {p100} | "
              f"{100 * r['halves_mean_rel']:+.3f} % [{100 * r['halves_difference_ci95'][0]:+.3f}, "
              f"{100 * r['halves_difference_ci95'][1]:+.3f}], {r['halves_std_ratio']:.3f} | "
              f"{r['not_at_rest']} | {r['relaxation_mean']:.2f} / {r['relaxation_max']:.2f} | "
              f"{r['steps_per_tap']:.0f} | {wall} |")
    if checks:
        print()
        print("| point | time steps (s) | taps | Δφ̄ | σ ratio | p mean / variance / shape |")
        print("|---|---|---|---|---|---|")
        for c in checks:
            print(f"| {c['point']} | {c['time_step']:g} vs {c['twin_time_step']:g} | "
                  f"{c['taps'][0]} / {c['taps'][1]} | {c['mean_difference']:+.5f} | "
                  f"{c['std_ratio']:.3f} | {c['p_mean']:.2f} / {c['p_variance']:.2f} / "
                  f"{c['p_shape']:.2f} |")
    if mirrors:
        print()
        print("| point | mirror (clockwise) | taps | halves Δφ̄ / φ̄ (95 % CI): point, mirror | "
              "p mean / variance / shape |")
        print("|---|---|---|---|---|")
        for c in mirrors:
            a, b = c["halves_difference_ci95"]
            print(f"| {c['point']} | {c['mirror']} | {c['taps'][0]} / {c['taps'][1]} | "
                  f"[{100 * a[0]:+.3f}, {100 * a[1]:+.3f}] %, [{100 * b[0]:+.3f}, "
                  f"{100 * b[1]:+.3f}] % | {c['p_mean']:.2f} / {c['p_variance']:.2f} / "
                  f"{c['p_shape']:.2f} |")


# --- findings: the paper's claims against the project's numbers (docs/reproduction.md) -------

# The paper's numbers (Becker & Kassner 2015; docs/reproduction.md lists them).
PAPER_G_MIN = 20.0              # m/s²: minimum of φ̄(g_p), peak of σ_φ
PAPER_PHI_F = (0.814, 0.821)    # φ̄ at low and high f, "about": read to ±PHI_F_TOLERANCE
PHI_F_TOLERANCE = 0.002
PAPER_NZ_OVER_VG = 556.51       # m⁻², the ideal-quadron fit
PAPER_TAPS = 3000               # its series length: normality at 3000 taps and the halves
DECIDE_TAPS = 1000              # issue 10's minimum per point
AGREES, DISAGREES, UNDECIDED = "agrees", "disagrees", "not yet decidable"
METHODS = ("kde", "logistic")   # the paper's estimator and the unbiased one (docs/analysis.md)
VERDICT_RULE = (
    "A test that rejects decides at any series length; one that does not reject decides only "
    f"when every series in it has ≥ {DECIDE_TAPS} taps kept (issue 10's minimum per point; "
    "shorter series have little power). Where K of M per-series tests are counted, "
    "\"more than chance\" means a binomial tail P(X ≥ K | M, 5 %) below 5 %.")


def more_than_chance(k, m, level=0.05):
    """Whether k rejections at 5 % among m independent tests are more than chance explains."""
    tail = sum(math.comb(m, j) * level ** j * (1 - level) ** (m - j) for j in range(k, m + 1))
    return tail < level


def gated(rejected, n_min):
    return DISAGREES if rejected else (AGREES if n_min >= DECIDE_TAPS else UNDECIDED)


def pm(value, err, digits=0):
    if value is None:
        return "–"
    return f"{value:.{digits}f}" + ("" if err is None else f" ± {err:.{digits}f}")


def with_ci(value, ci, digits=5):
    return "–" if value is None else f"{value:.{digits}f} {fmt_ci(ci, digits)}"


def split_points(points, rows, min_taps):
    """The sweep points analysed, those not yet, the comparison points (another test area) and
    the points left out of the sweep findings, each with why."""
    names = {p.name for p in points}
    excluded, kept = [], []
    for p in points:
        base = twin_base(p.name, names)
        mirror = mirror_base(p.name, names)
        if p.name.startswith("pilot-"):
            excluded.append((p, "pilot: another run of a sweep point's parameters"))
        elif base:
            excluded.append((p, f"time-step twin of {base} (the report's time-step check)"))
        elif mirror:
            excluded.append((p, f"mirror image of {mirror} (the report's mirror check)"))
        else:
            kept.append(p)
    if not kept:
        raise RuntimeError("no sweep point: every point is a pilot or a time-step twin")
    # The sweeps share one test area, so one V_g; a point with another (the 280 mm box) has
    # other V values and is compared by φ̄ only.
    areas = {}
    for p in kept:
        areas.setdefault(round(p.test_area, 12), []).append(p)
    area = max(areas, key=lambda a: (len(areas[a]), a))
    sweep, comparison = areas.pop(area), [p for ps in areas.values() for p in ps]
    ok = lambda p: rows[p.name].get("n", 0) >= min_taps
    return ([p for p in sweep if ok(p)], [p for p in sweep if not ok(p)],
            [p for p in comparison if ok(p)], [p for p in comparison if not ok(p)], excluded)


def middle(group, rows):
    group = sorted(group, key=lambda p: rows[p.name]["phi_mean"])
    return group[(len(group) - 1) // 2]


def series_names(points):
    """Series names for the analysis and the figures' legends: the last part of the point's
    name (negative-g-480-a6: a6), the whole name where two would clash. (The bootstrap is seeded
    from the name: the same names give the same errors.)"""
    short = [p.name.rsplit("-", 1)[-1] for p in points]
    return {p.name: s if short.count(s) == 1 else p.name for p, s in zip(points, short)}


def analyze_set(edwards, series, reference, method, names, labels=None, references=()):
    """`edwards analyze --json --discard auto` of the series together (names: series_names)."""
    args = [edwards, "analyze", "--json", "--discard", "auto", "--method", method,
            "--reference", names[reference.name], "--test-area", repr(reference.test_area)]
    for p in series:
        args += ["--series", f"{names[p.name]}={p.taps_csv}"]
    for name, label in (labels or {}).items():
        args += ["--protocol", f"{names[name]}={label}"]
    if references:
        args += ["--references", ",".join(names[r] for r in references)]
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        why = out.stderr.strip() or json.loads(out.stdout or "{}").get("error", "")
        raise RuntimeError(f"edwards analyze --method {method} (reference {reference.name}): {why}")
    return json.loads(out.stdout)


def extremum(group, rows, key, largest):
    """The extremum of key over group (sorted by parameter): its index, whether it has analysed
    points on both sides, and whether its 95 % interval is clear of both neighbours'."""
    values = [rows[p.name][key] for p in group]
    i = values.index(max(values) if largest else min(values))
    ci = lambda j: rows[group[j].name][key + "_ci95"]
    clear = (lambda j: ci(i)[0] > ci(j)[1]) if largest else (lambda j: ci(i)[1] < ci(j)[0])
    bracketed = 0 < i < len(group) - 1
    return i, bracketed, bracketed and clear(i - 1) and clear(i + 1)


def finding_extremum(group, planned, rows, key, largest, what):
    if not group:
        return {"project": "no point analysed", "verdict": UNDECIDED}
    i, bracketed, resolved = extremum(group, rows, key, largest)

    def r(p):
        row = rows[p.name]
        return f"g_p = {p.parameter:g}: {with_ci(row[key], row[key + '_ci95'])}"

    near = [group[j] for j in (i - 1, i + 1) if 0 <= j < len(group)]
    text = f"{what} at {r(group[i])}; nearest analysed: {'; '.join(r(p) for p in near) or 'none'}"
    lo, hi = min(p.parameter for p in planned), max(p.parameter for p in planned)
    if not bracketed:
        complete = len(group) == len(planned)
        verdict = DISAGREES if complete else UNDECIDED
        why = (f"at the end of the analysed range, g_p {group[0].parameter:g}–"
               f"{group[-1].parameter:g} of {lo:g}–{hi:g}")
    elif not resolved:
        verdict, why = UNDECIDED, "not resolved: a neighbour's interval overlaps"
    else:
        inside = group[i - 1].parameter < PAPER_G_MIN < group[i + 1].parameter
        verdict, why = (AGREES if inside else DISAGREES), "resolved"
    return {"project": f"{text} — {why}", "verdict": verdict, "index": i, "resolved": resolved,
            "parameter": group[i].parameter}


def finding_rotating(group, planned, rows):
    if not group:
        return {"project": "no point analysed", "verdict": UNDECIDED}
    lo, hi = group[0], group[-1]

    def r(p):
        row = rows[p.name]
        return f"f = {p.parameter:g}: {with_ci(row['phi_mean'], row['phi_mean_ci95'])}"

    text = f"{r(lo)}; {r(hi)}" if lo is not hi else r(lo)
    ends = lo.parameter == min(p.parameter for p in planned) and \
        hi.parameter == max(p.parameter for p in planned) and lo is not hi
    if not ends:
        return {"project": text + " (the sweep's ends are not both analysed)",
                "verdict": UNDECIDED}
    a, b = rows[lo.name], rows[hi.name]
    ok = (abs(a["phi_mean"] - PAPER_PHI_F[0]) <= PHI_F_TOLERANCE and
          abs(b["phi_mean"] - PAPER_PHI_F[1]) <= PHI_F_TOLERANCE and
          a["phi_mean_ci95"][1] < b["phi_mean_ci95"][0])
    return {"project": text, "verdict": AGREES if ok else DISAGREES}


def finding_normality(series, rows):
    long = [p for p in series if rows[p.name]["n"] >= PAPER_TAPS]
    rejected = lambda p, key="normality_p": (rows[p.name][key] or 1.0) < 0.05  # null: no test
    k_long = sum(rejected(p) for p in long)
    short = [p for p in series if rows[p.name]["normality_p_first100"] is not None]
    k_short = sum(rejected(p, "normality_p_first100") for p in short)
    k_all = sum(rejected(p) for p in series)
    text = (f"all taps kept: rejected for {k_all} of {len(series)} series "
            f"({', '.join(str(rows[p.name]['n']) for p in series)} taps); "
            f"of those with ≥ {PAPER_TAPS}: {k_long} of {len(long)}; first 100 taps (series "
            f"with ≥ 150 kept): {k_short} of {len(short)}")
    v_long = UNDECIDED if not long else (AGREES if k_long == len(long) else DISAGREES)
    v_short = UNDECIDED if not short else (DISAGREES if more_than_chance(k_short, len(short))
                                           else AGREES)
    return {"project": text, "verdict": f"{PAPER_TAPS} taps: {v_long}; 100 taps: {v_short}",
            "rejected_all": k_all, "series": len(series), "rejected_long": k_long,
            "long": len(long), "rejected_first100": k_short, "first100": len(short)}


def finding_linear(doc):
    pairs, lacking = [], []
    for s in doc["series"]:
        if s["name"] == doc["reference"]:
            continue
        o = s.get("overlap")
        if s.get("beta_rel") is None or not o:
            lacking.append(s["name"])
            continue
        curved = any(w.startswith("q_curved") for w in s.get("warnings") or [])
        z = (o["curvature"] / o["curvature_stderr"]
             if o.get("curvature") is not None and o.get("curvature_stderr") else None)
        pairs.append({"series": s["name"], "n": s["n"], "r2": o["r2"], "slope": o["slope"],
                      "slope_stderr": o["slope_stderr"], "curvature_z": z, "q_curved": curved})
    return pairs, lacking


def series_n(doc):
    return min((s["n"] for s in doc["series"] if s.get("n") is not None), default=0)


def finding_references(docs):
    out, verdicts = {}, []
    for method, doc in docs.items():
        checks = doc.get("reference_consistency") or []
        out[method] = [{k: c.get(k) for k in ("reference", "method", "offset", "offset_stderr",
                                              "chi2", "dof", "p_value", "consistent_at_5pct",
                                              "max_deviation_series", "error")} for c in checks]
        tested = [c for c in checks if c.get("p_value") is not None]
        if not tested:
            verdicts.append(f"{method}: {UNDECIDED}")
            continue
        rejected = any(c["p_value"] < 0.05 for c in tested)
        verdicts.append(f"{method}: {gated(rejected, series_n(doc))}")
    return out, "; ".join(verdicts)


def finding_comparison(docs, what):
    """The protocol-independence comparisons (`--protocol`) of each estimator."""
    out, verdicts = {}, []
    for method, doc in docs.items():
        pi = (doc or {}).get("protocol_independence") or {}
        comps = pi.get("comparisons") or []
        out[method] = {"protocols": pi.get("protocols", []), "comparisons": comps}
        if not comps:
            verdicts.append(f"{method}: {UNDECIDED}")
            continue
        rejected = any(c.get("p_value") is not None and c["p_value"] < 0.05 for c in comps)
        verdicts.append(f"{method}: {gated(rejected, series_n(doc))}")
    if not out or not any(v["comparisons"] for v in out.values()):
        why = next((p.get("error") for v in out.values() for p in v["protocols"]
                    if p.get("error")), f"fewer than two {what} with two series each")
        return out, UNDECIDED, why
    return out, "; ".join(verdicts), None


def stress_means(point, discard):
    """Per component, the mean over the kept taps and its plain standard error (taps taken as
    independent: τ_int of φ is 0.5–0.8 on these series)."""
    out = {}
    for k in ("sxx", "syy", "sxy"):
        v = [float(r[k]) for r in point.rows[discard:] if r.get(k) not in (None, "")]
        if len(v) > 1:
            out[k] = (statistics.fmean(v), statistics.stdev(v) / math.sqrt(len(v)))
    return out


def finding_stress(group_of, rows, points):
    """Pairs of points of different groups (protocol, or branch of φ̄(g_p)) whose φ̄ intervals
    overlap: does any stress component differ by more than 1.96 combined standard errors?"""
    means = {p.name: stress_means(p, rows[p.name]["discarded"]) for p in points}
    pairs, k, m = [], 0, 0
    for i, a in enumerate(points):
        for b in points[i + 1:]:
            if group_of[a.name] == group_of[b.name]:
                continue
            ca, cb = rows[a.name]["phi_mean_ci95"], rows[b.name]["phi_mean_ci95"]
            if ca[1] < cb[0] or cb[1] < ca[0]:
                continue
            comps = {}
            for c in means[a.name].keys() & means[b.name].keys():
                (ma, ea), (mb, eb) = means[a.name][c], means[b.name][c]
                z = (ma - mb) / math.hypot(ea, eb) if ea or eb else None
                comps[c] = {"a": ma, "b": mb, "z": z}
                m += z is not None
                k += z is not None and abs(z) > 1.96
            pairs.append({"a": a.name, "b": b.name, "components": comps})
    if not m:
        return pairs, means, UNDECIDED, "no two points of different groups at overlapping φ̄"
    differ = more_than_chance(k, m)
    n_min = min(rows[p.name]["n"] for p in points)
    verdict = AGREES if differ else (DISAGREES if n_min >= DECIDE_TAPS else UNDECIDED)
    return pairs, means, verdict, f"{k} of {m} component comparisons beyond 1.96 s.e."


def findings(edwards, points, rows, min_taps, figures_dir=None, tmp=None):
    analysed, waiting, comparison, comparison_waiting, excluded = split_points(points, rows,
                                                                               min_taps)
    neg = sorted([p for p in analysed if p.protocol == "negative_g"], key=lambda p: p.parameter)
    rot = sorted([p for p in analysed if p.protocol == "rotating_g"], key=lambda p: p.parameter)
    planned = {proto: [p for p in analysed + waiting if p.protocol == proto]
               for proto in ("negative_g", "rotating_g")}
    result = {"min_taps": min_taps, "decide_taps": DECIDE_TAPS, "verdict_rule": VERDICT_RULE,
              "analysed": [p.name for p in analysed],
              "not_analysed": [{"point": p.name, "taps": rows[p.name]["taps"],
                                "discarded": rows[p.name]["discarded"]} for p in waiting],
              "comparison_points": [p.name for p in comparison + comparison_waiting],
              "excluded": [{"point": p.name, "why": why} for p, why in excluded]}
    f = {}
    f[1] = {"minimum": finding_extremum(neg, planned["negative_g"], rows, "phi_mean", False,
                                        "minimum of φ̄"),
            "peak": finding_extremum(neg, planned["negative_g"], rows, "phi_std", True,
                                     "peak of σ_φ")}
    f[2] = finding_rotating(rot, planned["rotating_g"], rows)
    f[3] = finding_normality(analysed + comparison, rows)
    names = {p.name for p in points}
    mirrored = [(next(q for q in points if q.name == mirror_base(p.name, names)), p)
                for p in points if mirror_base(p.name, names)]
    f[9] = finding_halves(analysed + comparison, rows, mirrored)
    f[10] = finding_segregation(edwards, analysed + comparison, rows, tmp)
    segregation_profiles = f[10].pop("_profiles")
    result["findings"] = f
    result["figures"] = []
    if len(analysed) < 2:
        result["reference"] = None
        if figures_dir:
            result["figures"] = draw_segregation(edwards, figures_dir, segregation_profiles, tmp)
        return result
    reference = middle(analysed, rows)  # the middle of the V range: it overlaps the most others
    names = series_names(analysed)
    result["names"] = {v: k for k, v in names.items()}
    result["reference"] = names[reference.name]
    # Further references: each protocol's ends in φ̄ and the middle of the other protocol.
    further = []
    for group in (neg, rot):
        if group:
            by_phi = sorted(group, key=lambda p: rows[p.name]["phi_mean"])
            further += [by_phi[0], by_phi[-1]] + ([middle(group, rows)] if reference not in group
                                                  else [])
    further = list(dict.fromkeys(p.name for p in further if p is not reference))
    result["references"] = [names[n] for n in further]
    labels = {p.name: p.protocol for p in analysed}
    docs = {m: analyze_set(edwards, analysed, reference, m, names, labels, further)
            for m in METHODS}
    # The branches of φ̄(g_p), either side of a resolved minimum (the minimum itself in neither).
    branch_docs, branches = {}, {}
    if f[1]["minimum"].get("resolved"):
        i = f[1]["minimum"]["index"]
        branches = {p.name: "below the minimum" for p in neg[:i]}
        branches.update({p.name: "above the minimum" for p in neg[i + 1:]})
        if i >= 2 and len(neg) - i - 1 >= 2:
            ref = neg[i - 1]
            branch_docs = {m: analyze_set(edwards, neg[:i] + neg[i + 1:], ref, m, names,
                                          branches) for m in METHODS}
    pairs, lacking = finding_linear(docs["kde"])
    n_min = series_n(docs["kde"])
    if not pairs:
        v4 = UNDECIDED
    else:
        v4 = gated(any(p["q_curved"] for p in pairs), n_min)
    f[4] = {"pairs": pairs, "lacking_overlap": lacking, "verdict": v4}
    f[5] = dict(zip(("checks", "verdict"), finding_references(docs)))
    comp, verdict, why = finding_comparison(branch_docs, "branches")
    f["6a"] = {"comparison": comp, "verdict": verdict, "why": why or (
        None if branch_docs else "the minimum of φ̄(g_p) is not resolved, or a branch has fewer "
        "than two points")}
    quadron, v6, per_series = {}, [], []
    for m, doc in docs.items():
        q = doc.get("ideal_quadron")
        quadron[m] = q or {"error": doc.get("ideal_quadron_error")}
        if not q or q.get("nz_over_vg") is None:
            v6.append(f"{m}: {UNDECIDED}")
            continue
        z = (q["nz_over_vg"] - PAPER_NZ_OVER_VG) / q["nz_over_vg_stderr"]
        quadron[m]["z_paper"] = z
        v6.append(f"{m}: {gated(abs(z) > 1.96, series_n(doc))}")
    f["6b"] = {"quadron": quadron, "verdict": "; ".join(v6)}
    by = {m: {s["name"]: s for s in doc["series"]} for m, doc in docs.items()}
    lnz, sig, vz, vs = {}, {}, [], []
    for m in METHODS:
        zs, out = [], 0
        for p in analysed:
            s = by[m][names[p.name]]
            if s.get("ln_z_rel_predicted") is not None and s.get("ln_z_rel_stderr"):
                zs.append((s["ln_z_rel"] - s["ln_z_rel_predicted"]) / s["ln_z_rel_stderr"])
        sd = [(s["phi_std_ci95_autocorr"], s["phi_std_predicted"]) for s in by[m].values()
              if s.get("phi_std_predicted") is not None]
        out = sum(not ci[0] <= pred <= ci[1] for ci, pred in sd)
        lnz[m] = {"max_abs_z": max((abs(z) for z in zs), default=None), "series": len(zs),
                  "beyond_1.96": sum(abs(z) > 1.96 for z in zs)}
        sig[m] = {"outside_ci95": out, "series": len(sd)}
        vz.append(f"{m}: " + (UNDECIDED if not zs else
                              gated(more_than_chance(lnz[m]["beyond_1.96"], len(zs)), n_min)))
        vs.append(f"{m}: " + (UNDECIDED if not sd else
                              gated(more_than_chance(out, len(sd)), n_min)))
    f["6c"] = {"ln_z": lnz, "verdict": "; ".join(vz)}
    f["6d"] = {"sigma": sig, "verdict": "; ".join(vs)}
    comp, verdict, why = finding_comparison(docs, "protocols")
    f[7] = {"comparison": comp, "verdict": verdict, "why": why}
    group_of = {p.name: branches.get(p.name, p.protocol) if p.protocol == "negative_g"
                else p.protocol for p in analysed}
    pairs, means, verdict, why = finding_stress(group_of, rows, analysed)
    f[8] = {"pairs": pairs, "verdict": verdict, "why": why,
            "means": {k: {c: {"mean": v[0], "stderr": v[1]} for c, v in m.items()}
                      for k, m in means.items()}}
    result["series"] = [{"point": p.name, "series": names[p.name], "protocol": p.protocol,
                         "parameter": p.parameter, "n": rows[p.name]["n"],
                         "phi_mean": rows[p.name]["phi_mean"],
                         **{f"{k}_{m}": by[m][names[p.name]].get(k) for m in METHODS for k in
                            ("beta", "beta_rel", "beta_rel_stderr", "phi_mean_predicted",
                             "phi_std_predicted", "ln_z_rel", "ln_z_rel_stderr",
                             "ln_z_rel_predicted")}}
                        for p in analysed]
    # The moving blocks' own bias (docs/analysis.md): the points analyze warned of.
    result["bootstrap_bias"] = [
        {"point": p.name, "warning": w} for p in analysed
        for w in by["kde"][names[p.name]].get("warnings") or []
        if w.startswith("block_bootstrap_bias: ")]
    if figures_dir:
        result["figures"] = draw_figures(edwards, figures_dir, analysed, rows, reference, names,
                                         tmp) + draw_segregation(edwards, figures_dir,
                                                                 segregation_profiles, tmp)
    return result


def wilson(k, n, z=1.96):
    """The Wilson score interval of a binomial proportion k/n."""
    if n == 0:
        return [None, None]
    p, z2 = k / n, z * z
    centre, half = (p + z2 / (2 * n)) / (1 + z2 / n), z * math.sqrt(
        p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return [max(0.0, centre - half), min(1.0, centre + half)]


def first_comparison(doc):
    comps = ((doc or {}).get("protocol_independence") or {}).get("comparisons") or []
    return comps[0] if comps else {}


NULL_MIN_BETA_REL = 300.0  # |β_rel| below this: a ratio to the truth says nothing


def one_curve(doc):
    """The one-curve quadron fit of an analysis document (all series together)."""
    q = (doc or {}).get("ideal_quadron") or {}
    if q.get("nz_over_vg") is None:
        return {"nz_over_vg": None}
    return {"nz_over_vg": q["nz_over_vg"], "nz_over_vg_stderr": q["nz_over_vg_stderr"],
            "beta0": q["beta0"], "chi2_per_dof": q["chi2"] / q["dof"] if q.get("dof") else None}


def calibration(null_ps, total, observed):
    """A test's level over `total` null sets (`null_ps` the p-values of those that gave one) and
    the study's p `observed` calibrated against them: the share of null p at or below it."""
    k = sum(x < 0.05 for x in null_ps)
    n = len(null_ps)
    return {"sets": n, "failed": total - n, "rejected": k,
            "rejection_rate": k / n if n else None, "rejection_rate_ci95": wilson(k, n),
            "observed_p_value": observed,
            "calibrated_p_value": (1 + sum(x <= observed for x in null_ps)) / (1 + n)
            if observed is not None and n else None}


def over_references(sets, m, by_reference):
    """The test with every analysed point as the reference (`--references all`), summarised
    over references, the study's against each null set's: the smallest p (the fair calibration
    of a reference picked for its small p), the median p and the count of references whose p
    is below 5 % (two reference-free summaries). Each over the references that gave a p in
    that set (with some, a set can leave a series without overlap: `incomplete`)."""
    study = [x["p_value"] for x in by_reference if x["p_value"] is not None]
    per_set = []
    for one in sets:
        ps_ = [x.get("p_value") for x in one.get(m, {}).get("by_reference", {}).values()]
        ps_ = [x for x in ps_ if x is not None]
        if ps_:
            per_set.append(ps_)
    if not study:
        return None
    low = min(study)
    counts = [sum(x < 0.05 for x in ps_) for ps_ in per_set]
    count = sum(x < 0.05 for x in study)
    lows = [min(ps_) for ps_ in per_set]
    medians = [statistics.median(ps_) for ps_ in per_set]
    return {"references": len(by_reference), "study_references_with_p": len(study),
            "incomplete": sum(len(ps_) < len(by_reference) for ps_ in per_set),
            "minimum": {"observed_reference": next(x["reference"] for x in by_reference
                                                   if x["p_value"] == low),
                        **calibration(lows, len(sets), low), "null_values": lows},
            "median": {**calibration(medians, len(sets), statistics.median(study)),
                       "null_values": medians},
            "below_5_percent": {"observed": count, "sets": len(per_set),
                                "null_mean": statistics.fmean(counts) if counts else None,
                                "null_largest": max(counts, default=None),
                                "calibrated_p_value": (1 + sum(c >= count for c in counts)) /
                                (1 + len(counts)) if counts else None}}


class PooledEnsemble:
    """One density of states from the analysed points' kept taps pooled (`null --ensemble
    pooled`): each tap V_k = V_g/φ_k weighted, at β, by e^(−β V_k) / Σ_j n_j e^(f_j − β_j V_k)
    (the multistate reweighting whose maximum-likelihood β_j are the joint logistic fit's; f_j
    solved self-consistently here). Drawn at point i's fitted β_i, a series has the data's
    density shape where the points sit and one curve for all by construction."""

    def __init__(self, taps, betas, grain_area, tolerance=1e-10, max_iterations=20000):
        # taps: point -> its kept φ; betas: point -> β_rel (one reference: offsets cancel).
        self.names = list(taps)
        self.phi = [x for n in self.names for x in taps[n]]
        v = [grain_area / x for x in self.phi]
        centre = statistics.fmean(v)
        self.dv = [x - centre for x in v]  # centred: e^(−β V) stays in range
        self.beta = {n: betas[n] for n in self.names}
        self.log_n = {n: math.log(len(taps[n])) for n in self.names}
        f = {n: 0.0 for n in self.names}
        for _ in range(max_iterations):
            log_d = self._log_denominators(f)
            new = {}
            for i in self.names:
                new[i] = -self._log_sum([-self.beta[i] * dv - ld
                                         for dv, ld in zip(self.dv, log_d)])
            shift = new[self.names[0]]
            new = {i: x - shift for i, x in new.items()}
            change = max(abs(new[i] - f[i]) for i in self.names)
            f = new
            if change < tolerance:
                break
        else:
            raise RuntimeError("null --ensemble pooled: the reweighting's free energies did not "
                               f"converge ({change:.2g} after {max_iterations} iterations)")
        self.log_d = self._log_denominators(f)

    def _log_denominators(self, f):
        """ln Σ_j n_j e^(f_j − β_j V_k) for every pooled tap k."""
        return [self._log_sum([self.log_n[j] + f[j] - self.beta[j] * dv for j in self.names])
                for dv in self.dv]

    @staticmethod
    def _log_sum(xs):
        top = max(xs)
        return top + math.log(math.fsum(math.exp(x - top) for x in xs))

    def weights(self, beta):
        """The pooled taps' probabilities at β (relative to the reference, as betas)."""
        logs = [-beta * dv - ld for dv, ld in zip(self.dv, self.log_d)]
        top = max(logs)
        w = [math.exp(x - top) for x in logs]
        total = math.fsum(w)
        return [x / total for x in w]

    def mean_phi(self, beta):
        return math.fsum(w * x for w, x in zip(self.weights(beta), self.phi))

    def draw(self, beta, n, seed, path):
        """n independent taps at β from the pooled taps, as a tap CSV (`edwards sample`'s)."""
        import itertools
        import random
        cumulative = list(itertools.accumulate(self.weights(beta)))
        taps = random.Random(seed).choices(self.phi, cum_weights=cumulative, k=n)
        with open(path, "w") as out:
            out.write("tap,phi\n")
            for t, x in enumerate(taps, 1):
                out.write(f"{t},{x!r}\n")


def protocol_null(edwards, points, rows, min_taps, replicates, seed, tmp, progress=None,
                  references=(), methods=METHODS, ensemble="quadron"):
    """Finding 7's test on series drawn from one ideal-quadron ensemble (`edwards sample`:
    N z̄ = the one-curve logistic fit's N z̄/V_g times V_g, to the nearest cell): the study's
    analysed points, each at the β that fit gives it and at its kept length, analysed as the
    study is (its reference, MSER-5, the bootstrap, both estimators). One curve for both
    protocols by construction, so the rejections at 5 % over `replicates` sets are the test's
    true level in the study's geometry and the share of null p-values at or below the study's
    is its p calibrated. Set r's series i (analysed order) has seed seed·10⁶ + r·10³ + i.
    `references`: further points whose every null set is analysed again with that point as the
    reference, so that a verdict of the study's series against it is calibrated against it
    (the KDE's p depends on the reference); the sets are the same. `references`
    ["all"]: every analysed point, and then also the test's minimum p over all references,
    calibrated against the same minimum in each null set (the fair calibration of a reference
    picked after the fact as the one giving the smallest p). `methods`: the estimators whose
    null sets are analysed (the study's own analysis takes both). `ensemble` "pooled": the
    series drawn instead from the study's own kept taps pooled and reweighted (PooledEnsemble:
    one curve with the data's density shapes, taps independent); its one-curve N z̄/V_g has no
    true value, so the fits' bias is against the study's own logistic fit."""
    import types
    analysed = split_points(points, rows, min_taps)[0]
    if len({p.protocol for p in analysed}) < 2:
        raise RuntimeError("null: needs analysed points of two protocols")
    reference = middle(analysed, rows)
    known = {p.name for p in analysed}
    every = list(references) == ["all"]
    if every:
        references = sorted(known)
    for m in methods:
        if m not in METHODS:
            raise RuntimeError(f"--methods: '{m}' is not one of {', '.join(METHODS)}")
    if not methods:
        raise RuntimeError("--methods: at least one estimator")
    for name in references:
        if name not in known:
            raise RuntimeError(f"--references: '{name}' is not an analysed point (those with at "
                               f"least {min_taps} taps: {', '.join(sorted(known))})")
    further = [p for p in analysed if p.name in references]  # the main one too, if named
    names = series_names(analysed)
    labels = {p.name: p.protocol for p in analysed}
    # The study's analysis itself; its one-curve fit (`ideal_quadron`, all series, the labels
    # aside) is the logistic's truth for the null.
    observed_docs = {m: analyze_set(edwards, analysed, reference, m, names, labels)
                     for m in METHODS}
    observed = {m: first_comparison(d) for m, d in observed_docs.items()}
    one = observed_docs["logistic"]
    fit = one.get("ideal_quadron")
    if not fit or fit.get("nz_over_vg") is None:
        raise RuntimeError(f"null: no one-curve fit: {one.get('ideal_quadron_error')}")
    grain_area = one["grain_area"]
    cells = max(1, round(fit["nz_over_vg"] * grain_area))
    if len(analysed) >= 1000:
        raise RuntimeError("null: at most 999 points (the seeds' rule)")
    fitted = {s["name"]: s for s in one["series"]}
    if ensemble not in ("quadron", "pooled"):
        raise RuntimeError(f"--ensemble: '{ensemble}' is not quadron or pooled")
    pooled = None
    if ensemble == "pooled":
        kept = {p.name: [float(r["phi"]) for r in p.rows[fitted[names[p.name]]["discarded"]:]]
                for p in analysed}
        pooled = PooledEnsemble(kept, {p.name: fitted[names[p.name]]["beta_rel"]
                                       for p in analysed}, grain_area)
    truth = {p.name: {"beta_rel": fitted[names[p.name]]["beta_rel"],
                      "beta": fitted[names[p.name]]["beta_rel"] + fit["beta0"],
                      "n": fitted[names[p.name]]["n"]} for p in analysed}
    # The same test of the study's series with each analysed point as the reference: a
    # verdict that holds for one reference and not for another is the estimator's.
    by_reference = {m: [] for m in METHODS}
    for other in analysed:
        for m in METHODS:
            c = (observed[m] if other is reference else
                 first_comparison(analyze_set(edwards, analysed, other, m, names, labels)))
            by_reference[m].append({"reference": other.name, "p_value": c.get("p_value"),
                                    "z_nz_over_vg": c.get("z_nz_over_vg")})
    sets = []
    for r in range(replicates):
        folder = os.path.join(tmp, "null", str(r))
        os.makedirs(folder, exist_ok=True)
        fake = []
        for i, p in enumerate(analysed):
            path = os.path.join(folder, f"{p.name}.csv")
            if pooled:
                pooled.draw(truth[p.name]["beta_rel"], truth[p.name]["n"],
                            seed * 10**6 + r * 10**3 + i, path)
            else:
                run([edwards, "sample", "--cells", str(cells), "--grain-area", repr(grain_area),
                     "--rlp", repr(one["phi_rlp"]), "--rcp", repr(one["phi_rcp"]),
                     "--beta", repr(truth[p.name]["beta"]), "--taps", str(truth[p.name]["n"]),
                     "--seed", str(seed * 10**6 + r * 10**3 + i), "--out", path])
            fake.append(types.SimpleNamespace(name=p.name, taps_csv=path,
                                              test_area=p.test_area))
        ref = next(f for f in fake if f.name == reference.name)
        one_set = {}
        for m in methods:
            try:
                doc = analyze_set(edwards, fake, ref, m, names, labels)
            except RuntimeError as e:
                one_set[m] = {"error": str(e)}
                continue
            c = first_comparison(doc)
            est = {s["name"]: s.get("beta_rel") for s in doc["series"]}
            one_set[m] = {"p_value": c.get("p_value"), "z_nz_over_vg": c.get("z_nz_over_vg"),
                          "joint": c.get("joint"), **one_curve(doc),
                          "beta_rel": {p.name: est.get(names[p.name]) for p in analysed}}
            if further:
                one_set[m]["by_reference"] = {}
            for other in further:
                if other is reference:  # the analysis just made
                    one_set[m]["by_reference"][other.name] = {
                        k: one_set[m][k] for k in ("p_value", "z_nz_over_vg")}
                    continue
                fake_ref = next(f for f in fake if f.name == other.name)
                try:
                    c = first_comparison(analyze_set(edwards, fake, fake_ref, m, names, labels))
                    one_set[m]["by_reference"][other.name] = {
                        "p_value": c.get("p_value"), "z_nz_over_vg": c.get("z_nz_over_vg")}
                except RuntimeError as e:
                    one_set[m]["by_reference"][other.name] = {"error": str(e)}
        sets.append(one_set)
        if progress:
            progress(r + 1, replicates)
    summary = {}
    for m in methods:
        ok = [s[m] for s in sets if s[m].get("p_value") is not None]
        ps = [s["p_value"] for s in ok]
        zs = [s["z_nz_over_vg"] for s in ok if s.get("z_nz_over_vg") is not None]
        p_obs = observed[m].get("p_value")
        ratios = {}
        for proto in sorted({p.protocol for p in analysed}):
            rs = [s["beta_rel"][p.name] / truth[p.name]["beta_rel"] for s in ok for p in analysed
                  if p.protocol == proto and abs(truth[p.name]["beta_rel"]) > NULL_MIN_BETA_REL
                  and s["beta_rel"].get(p.name) is not None]
            ratios[proto] = {"median": statistics.median(rs) if rs else None, "values": len(rs)}
        fits = [s for s in ok if s.get("nz_over_vg") is not None]
        nzs = [s["nz_over_vg"] for s in fits]
        stated = [s["nz_over_vg_stderr"] for s in fits]
        truth_nz = fit["nz_over_vg"] if pooled else cells / grain_area
        study = one_curve(observed_docs[m])
        spread = statistics.stdev(nzs) if len(nzs) > 1 else None
        # The level and the calibrated p of the test with each further reference.
        null_by_reference = []
        for other in further:
            rps = [s[m]["by_reference"][other.name].get("p_value") for s in sets
                   if "by_reference" in s.get(m, {})]
            rps = [x for x in rps if x is not None]
            obs = next(x["p_value"] for x in by_reference[m] if x["reference"] == other.name)
            null_by_reference.append({"reference": other.name,
                                      **calibration(rps, len(sets), obs)})
        across = over_references(sets, m, by_reference[m]) if every else None
        summary[m] = {
            # The one-curve quadron fit of all series (finding 6b's N z̄/V_g) on the null sets:
            # its bias against the ensemble's N z̄/V_g and its stated error against its spread.
            "one_curve": {
                "fits": len(fits), "truth_nz_over_vg": truth_nz,
                "nz_over_vg_mean": statistics.fmean(nzs) if nzs else None,
                "nz_over_vg_bias": statistics.fmean(nzs) - truth_nz if nzs else None,
                "nz_over_vg_spread": spread,
                "nz_over_vg_stated_stderr_mean": statistics.fmean(stated) if stated else None,
                "chi2_per_dof_mean": statistics.fmean(s["chi2_per_dof"] for s in fits)
                if fits else None,
                "study": study},
            **calibration(ps, len(sets), p_obs),
            "observed_z_nz_over_vg": observed[m].get("z_nz_over_vg"),
            "by_reference": by_reference[m],
            "null_by_reference": null_by_reference,
            "over_references": across,
            "z_nz_over_vg_mean": statistics.fmean(zs) if zs else None,
            "z_nz_over_vg_sd": statistics.stdev(zs) if len(zs) > 1 else None,
            "beta_rel_over_truth": ratios}
    for s in sets:  # the per-series values are in the medians above; the sets keep the test
        for v in s.values():
            v.pop("beta_rel", None)
    return {"replicates": replicates, "seed": seed, "reference": reference.name,
            "methods": list(methods),
            "ensemble": {"kind": ensemble, "quadrons": cells, "grain_area": grain_area,
                         "nz_over_vg": cells / grain_area, "fitted_nz_over_vg": fit["nz_over_vg"],
                         "beta0": fit["beta0"], "phi_rlp": one["phi_rlp"], "phi_rcp": one["phi_rcp"]},
            "points": {p.name: {"protocol": p.protocol, **truth[p.name],
                                **({"pooled_phi_mean": pooled.mean_phi(truth[p.name]["beta_rel"]),
                                    "phi_mean": rows[p.name]["phi_mean"]} if pooled else {})}
                       for p in analysed},
            "summary": summary, "sets": sets}


def rate_text(rate, ci95):
    """A rejection rate and its Wilson interval, in percent."""
    if rate is None:
        return "–"
    lo, hi = ci95
    return f"{100 * rate:.1f} % ({100 * lo:.1f}–{100 * hi:.1f} %)"


def calibration_cells(x):
    """A calibration's (calibration()) table cells: rejected of sets, the rate, calibrated p."""
    fail = f" ({x['failed']} failed)" if x["failed"] else ""
    return (f"{x['rejected']} of {x['sets']}{fail} | "
            f"{rate_text(x['rejection_rate'], x['rejection_rate_ci95'])} | "
            f"{pm(x['calibrated_p_value'], None, 3)}")


def null_markdown(res):
    e, s = res["ensemble"], res["summary"]
    if e.get("kind") == "pooled":
        print(f"Series drawn from the study's own kept taps, pooled and reweighted to one density "
              f"of states (`--ensemble pooled`), each of the {len(res['points'])} analysed points "
              f"at its β_rel of the study's one-curve logistic fit and its kept length, taps "
              f"independent (the one-curve fit's 'truth' below is the study's logistic "
              f"{e['fitted_nz_over_vg']:.1f} m⁻²); {res['replicates']} sets (seed "
              f"{res['seed']}), each analysed as the study is (reference {res['reference']}, "
              "MSER-5, the bootstrap, one joint fit).")
    else:
        print(f"Series drawn from one ideal-quadron ensemble (`edwards sample`): "
              f"N z̄ = {e['quadrons']} quadrons in V_g = {e['grain_area']:.5f} m² "
              f"(N z̄/V_g = {e['nz_over_vg']:.1f} m⁻², the study's one-curve logistic fit "
              f"{e['fitted_nz_over_vg']:.1f}), each of the {len(res['points'])} analysed points "
              f"at the β of that fit (β0 = {e['beta0']:.0f} m⁻² plus its β_rel) and its kept "
              f"length, taps independent; {res['replicates']} sets (seed {res['seed']}), each "
              f"analysed as the study is (reference {res['reference']}, MSER-5, the bootstrap, "
              "one joint fit).")
    print()
    print("| estimator | the study's p | null sets rejected at 5 % | rate (95 % interval) | "
          "the study's p calibrated | z(N z̄/V_g): study; null mean ± sd | "
          "β_rel / truth on null, median: " + "; ".join(
              sorted(next(iter(s.values()))["beta_rel_over_truth"])) + " |")
    print("|---|---|---|---|---|---|---|")
    for m, v in s.items():
        ratios = "; ".join(pm(r["median"], None, 3) for _, r in sorted(
            v["beta_rel_over_truth"].items()))
        print(f"| {m} | {pm(v['observed_p_value'], None, 3)} | {calibration_cells(v)} | "
              f"{pm(v['observed_z_nz_over_vg'], None, 2)}; {pm(v['z_nz_over_vg_mean'], None, 2)}"
              f" ± {pm(v['z_nz_over_vg_sd'], None, 2)} | {ratios} |")
    print()
    truth = e["fitted_nz_over_vg"] if e.get("kind") == "pooled" else e["nz_over_vg"]
    print("The one-curve quadron fit of all series (finding 6b's N z̄/V_g) on the same null "
          f"sets, whose N z̄/V_g is {truth:.1f} m⁻²" +
          (" (the study's fit: a pooled world has no quadron truth)" if e.get("kind") == "pooled"
           else "") + ":")
    print()
    print("| estimator | null: N z̄/V_g mean (bias) | null: spread; stated error, mean | "
          "null: χ²/dof, mean | the study: N z̄/V_g ± stated; χ²/dof |")
    print("|---|---|---|---|---|")
    for m, v in s.items():
        o = v["one_curve"]
        st = o["study"]
        bias = "–" if o["nz_over_vg_bias"] is None else f"{o['nz_over_vg_bias']:+.1f}"
        study = "–" if st.get("nz_over_vg") is None else (
            f"{st['nz_over_vg']:.1f} ± {st['nz_over_vg_stderr']:.1f}; "
            f"{pm(st.get('chi2_per_dof'), None, 2)}")
        print(f"| {m} | {pm(o['nz_over_vg_mean'], None, 1)} ({bias}) | "
              f"{pm(o['nz_over_vg_spread'], None, 1)}; "
              f"{pm(o['nz_over_vg_stated_stderr_mean'], None, 1)} | "
              f"{pm(o['chi2_per_dof_mean'], None, 2)} | {study} |")
    print()
    extra = [(m, x) for m, v in s.items() for x in v.get("null_by_reference", [])]
    if extra:
        print("The same null sets analysed with further references (`--references`), each "
              "calibrating the study's p against the same reference:")
        print()
        print("| estimator | reference | the study's p | null sets rejected at 5 % | "
              "rate (95 % interval) | the study's p calibrated |")
        print("|---|---|---|---|---|---|")
        for m, x in extra:
            print(f"| {m} | {x['reference']} | {pm(x['observed_p_value'], None, 3)} | "
                  f"{calibration_cells(x)} |")
        print()
    across = [(m, v["over_references"]) for m, v in s.items() if v.get("over_references")]
    if across:
        print("Over all references (`--references all`; in each null set over the references "
              "that gave a p there), the study's against the null sets': the smallest p (the "
              "calibration of a reference chosen for its small p), the median p, and how many "
              "references give p below 5 %:")
        print()
        print("| estimator | over references | the study's | null sets below 5 % | "
              "rate (95 % interval) | the study's calibrated |")
        print("|---|---|---|---|---|---|")
        for m, x in across:
            lack = (f"; {x['incomplete']} sets lack a p with some reference"
                    if x["incomplete"] else "")
            low, med, cnt = x["minimum"], x["median"], x["below_5_percent"]
            print(f"| {m} | smallest p ({x['references']} references{lack}) | "
                  f"{pm(low['observed_p_value'], None, 5)} ({low['observed_reference']}) | "
                  f"{calibration_cells(low)} |")
            print(f"| {m} | median p | {pm(med['observed_p_value'], None, 4)} | "
                  f"{calibration_cells(med)} |")
            print(f"| {m} | references with p below 5 % | {cnt['observed']} of "
                  f"{x['study_references_with_p']} | null: mean {pm(cnt['null_mean'], None, 1)}, "
                  f"largest {pm(cnt['null_largest'], None, 0)} (of {cnt['sets']} sets) | – | "
                  f"{pm(cnt['calibrated_p_value'], None, 3)} |")
        print()
    print("The study's series with each analysed point as the reference (the report uses "
          f"{res['reference']}, the middle in φ̄):")
    print()
    print("| estimator | p: smallest, median, largest | below 5 % | z(N z̄/V_g): smallest, "
          "largest | smallest p with |")
    print("|---|---|---|---|---|")
    for m, v in s.items():
        rs = [r for r in v["by_reference"] if r["p_value"] is not None]
        if not rs:
            print(f"| {m} | – | – | – | – |")
            continue
        ps_ = sorted(r["p_value"] for r in rs)
        zs = [r["z_nz_over_vg"] for r in rs if r["z_nz_over_vg"] is not None]
        low = min(rs, key=lambda r: r["p_value"])
        print(f"| {m} | {ps_[0]:.3f}, {statistics.median(ps_):.3f}, {ps_[-1]:.3f} | "
              f"{sum(p < 0.05 for p in ps_)} of {len(ps_)} | "
              f"{pm(min(zs, default=None), None, 2)}, {pm(max(zs, default=None), None, 2)} | "
              f"{low['reference']} |")


def mirror_reading(base_ci, mirror_ci):
    """What a point and its mirror image say about the turn's sense: both intervals clear of
    0 with opposite signs, the sense makes the difference; the same sign, it does not."""
    clear = lambda ci: ci[0] > 0 or ci[1] < 0
    if not (clear(base_ci) and clear(mirror_ci)):
        return "not resolved (an interval contains 0)"
    return "sign flipped" if (base_ci[0] > 0) != (mirror_ci[0] > 0) else "same sign"


def finding_halves(series, rows, mirrored=()):
    """The paper: the two columns' φ̄ equal within 0.01 % and their σ within 1 % of σ_φ √2. A
    left-right difference whose 95 % interval excludes both 0 and ±0.01 % disagrees at any
    length; agreement is decided at points with the paper's 3000 taps. `mirrored`: (point, its
    mirror image turned the other way) pairs, reported with mirror_reading."""
    vals = [(p, rows[p.name]["halves_mean_rel"], rows[p.name]["halves_std_ratio"],
             rows[p.name]["halves_difference_ci95"]) for p in series]
    if not vals:
        return {"project": "no point analysed", "verdict": UNDECIDED}
    within = [abs(d) <= 1e-4 and abs(r - 1) <= 0.01 for _, d, r, _ in vals]
    long = [w for (p, _, _, _), w in zip(vals, within) if rows[p.name]["n"] >= PAPER_TAPS]
    apart = [(p, ci) for p, _, _, ci in vals if ci[0] > 1e-4 or ci[1] < -1e-4]
    ds, rs = [d for _, d, _, _ in vals], [r for _, _, r, _ in vals]
    text = (f"Δφ̄/φ̄ {100 * min(ds):+.3f} … {100 * max(ds):+.3f} %, σ ratio to √2 "
            f"{min(rs):.3f} … {max(rs):.3f}; both within the paper's tolerances at "
            f"{sum(within)} of {len(vals)} points, {sum(long)} of {len(long)} with ≥ "
            f"{PAPER_TAPS} taps; Δφ̄ beyond ±0.01 % at 95 %: " + (", ".join(
                f"{p.name} [{100 * ci[0]:+.3f}, {100 * ci[1]:+.3f}] %" for p, ci in apart)
                or "none"))
    mirrors = []
    for base, m in mirrored:
        if "halves_difference_ci95" not in rows.get(base.name, {}) or \
                "halves_difference_ci95" not in rows.get(m.name, {}):
            continue
        b, c = rows[base.name]["halves_difference_ci95"], rows[m.name]["halves_difference_ci95"]
        mirrors.append({"point": base.name, "mirror": m.name, "ci95": [b, c],
                        "taps": [rows[base.name]["n"], rows[m.name]["n"]],
                        "reading": mirror_reading(b, c)})
    if mirrors:
        text += "; mirror check (the same turn clockwise): " + ", ".join(
            f"{q['point']} [{100 * q['ci95'][0][0]:+.3f}, {100 * q['ci95'][0][1]:+.3f}] % → "
            f"[{100 * q['ci95'][1][0]:+.3f}, {100 * q['ci95'][1][1]:+.3f}] % ({q['taps'][1]} "
            f"taps): {q['reading']}" for q in mirrors)
    verdict = DISAGREES if apart else (UNDECIDED if not long else
                                       (AGREES if all(long) else DISAGREES))
    return {"project": text, "verdict": verdict,
            "differing": [{"point": p.name, "ci95": ci} for p, ci in apart], "mirrors": mirrors}


def chi2_sf(x, dof):
    """P(χ²_dof ≥ x): the regularised upper incomplete gamma Q(dof/2, x/2) (series below a + 1,
    continued fraction above; Numerical Recipes' gammq)."""
    a, y = dof / 2.0, x / 2.0
    if y <= 0:
        return 1.0
    log_front = a * math.log(y) - y - math.lgamma(a)
    if y < a + 1:
        term = total = 1.0 / a
        for k in range(1, 1000):
            term *= y / (a + k)
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return 1.0 - total * math.exp(log_front)
    b, c, d = y + 1 - a, 1e300, 1.0 / (y + 1 - a)
    h = d
    for k in range(1, 1000):
        an = -k * (k - a)
        b += 2
        d = 1.0 / (an * d + b)
        c = b + an / c
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return h * math.exp(log_front)


SEGREGATION_BIN = 3  # heights (largest diameters) per bin of the homogeneity test


def segregation_test(d):
    """χ² homogeneity of the small grains' share over height bins of the pile's interior: the
    profile's bins of SEGREGATION_BIN largest diameters, leaving out the lowest and the highest
    diameter (the floor and the surface, where centroid heights differ by size for geometric
    reasons: a small grain's centroid sits lower on the floor)."""
    small, large = d["small_below"], d["large_below"]
    total = small[-1] + large[-1]
    top = next(k for k, (s, l) in enumerate(zip(small, large)) if s + l == total)
    edges = list(range(1, top - 1, SEGREGATION_BIN))
    if edges[-1] != top - 1:
        edges.append(top - 1)
    bins = [(small[b] - small[a], large[b] - large[a]) for a, b in zip(edges, edges[1:])]
    bins = [b for b in bins if sum(b) > 0]
    n_s, n_l = sum(b[0] for b in bins), sum(b[1] for b in bins)
    n = n_s + n_l
    stat = sum((o - e) ** 2 / e for s, l in bins
               for o, e in ((s, (s + l) * n_s / n), (l, (s + l) * n_l / n)) if e > 0)
    dof = len(bins) - 1
    return {"bins": len(bins), "grains": n, "small_share": n_s / n, "chi2": stat, "dof": dof,
            "p_value": chi2_sf(stat, dof) if dof > 0 else None,
            "small_share_by_bin": [s / (s + l) for s, l in bins]}


def read_profiles(path):
    """A campaign's segregation/POINT.csv (docs/campaign.md; read and checked by
    scripts/campaign, the format's home) -> {taps_done: profile} with the profile as `edwards
    snapshot --segregation` gives it; {} when there is no such file."""
    out = {}
    for taps, lines in load_campaign_module().read_profiles(path).items():
        rows = [line.split(",") for line in lines]
        out[taps] = {"taps_done": taps, "time": float(rows[0][1]),
                     "heights": [float(r[2]) for r in rows],
                     "small_below": [int(r[3]) for r in rows],
                     "large_below": [int(r[4]) for r in rows]}
    return out


def pooled(tests):
    """Σχ² over independent tests with Σ dof: one p-value for a group of points."""
    chi2, dof = sum(t["chi2"] for t in tests), sum(t["dof"] for t in tests)
    return {"chi2": chi2, "dof": dof, "p_value": chi2_sf(chi2, dof) if dof else None}


def within_slope(groups):
    """Least-squares slope of y on x with one intercept per group: {group: [(x, y), ...]} ->
    (slope, standard error, pairs used) or None."""
    centred, used = [], 0
    for pairs in groups.values():
        if len(pairs) < 2:
            continue
        used += 1
        mx, my = statistics.fmean(x for x, _ in pairs), statistics.fmean(y for _, y in pairs)
        centred += [(x - mx, y - my) for x, y in pairs]
    dof = len(centred) - used - 1
    sxx = sum(x * x for x, _ in centred)
    if dof < 1 or sxx == 0:
        return None
    slope = sum(x * y for x, y in centred) / sxx
    resid = sum((y - slope * x) ** 2 for x, y in centred) / dof
    return slope, math.sqrt(resid / sxx), len(centred)


def segregation_in_time(histories):
    """The profiles over time (the paper: cumulative curves "not changing in time"): every
    configuration a protocol's points recorded after tap 0, each with segregation_test's χ². Two
    numbers: the mean excess χ² − dof (0 without segregation; its error from the configurations'
    scatter, as if independent: the lag-1 correlation of a point's χ² series, reported beside,
    says how far that holds) and its trend, the least-squares slope of χ² − dof against
    taps_done with one intercept per point (a profile still forming rises; a steady one is
    flat). HISTORIES: {point: [(taps_done, test), ...]} of one protocol."""
    rows = [(p, t, q["chi2"] - q["dof"]) for p, h in histories.items() for t, q in h]
    n = len(rows)
    if n < 3:
        return None
    excess = [e for _, _, e in rows]
    mean = statistics.fmean(excess)
    mean_err = statistics.stdev(excess) / math.sqrt(n)
    # One intercept per point removes each point's level: the slope is the common trend.
    trend = within_slope({p: [(t, q["chi2"] - q["dof"]) for t, q in h]
                          for p, h in histories.items()})
    slope, slope_err = trend[:2] if trend else (None, None)
    pairs = []
    for h in histories.values():
        es = [q["chi2"] - q["dof"] for _, q in h]
        pairs += list(zip(es, es[1:]))
    lag1 = None
    if len(pairs) >= 3 and statistics.pstdev([a for a, _ in pairs]) > 0 and \
            statistics.pstdev([b for _, b in pairs]) > 0:
        lag1 = statistics.correlation([a for a, _ in pairs], [b for _, b in pairs])
    taps = [t for _, t, _ in rows]
    return {"configurations": n, "points": len(histories), "taps": [min(taps), max(taps)],
            "mean_excess_chi2": mean, "mean_excess_chi2_stderr": mean_err,
            "trend_per_100_taps": None if slope is None else 100 * slope,
            "trend_per_100_taps_stderr": None if slope_err is None else 100 * slope_err,
            "lag1_correlation": lag1}


def in_time_text(proto, t):
    trend = "" if t["trend_per_100_taps"] is None else (
        f", trend {t['trend_per_100_taps']:+.2f} ± {t['trend_per_100_taps_stderr']:.2f} per "
        "100 taps")
    lag = "" if t["lag1_correlation"] is None else \
        f", lag-1 correlation {t['lag1_correlation']:+.2f}"
    return (f"{proto}: {t['configurations']} configurations of {t['points']} points after taps "
            f"{t['taps'][0]}–{t['taps'][1]}, mean χ² − dof {t['mean_excess_chi2']:+.2f} ± "
            f"{t['mean_excess_chi2_stderr']:.2f}{trend}{lag}")


def band_share(profile, square):
    """The small grains' share among the grains whose centroid lies in the test square's height
    band (between the profile heights nearest its lower and upper edge; the whole width, the
    profile has no x)."""
    h = profile["heights"]
    lo = min(range(len(h)), key=lambda k: abs(h[k] - square["y"]))
    hi = min(range(len(h)), key=lambda k: abs(h[k] - square["y"] - square["size"]))
    small = profile["small_below"][hi] - profile["small_below"][lo]
    large = profile["large_below"][hi] - profile["large_below"][lo]
    return small / (small + large) if small + large else None


def test_band_composition(configurations):
    """Does the test band's composition move φ? Under rotating g the band holds more small
    grains than under negative g (finding 10's profiles); the tap-to-tap change of a point's
    band share against its φ at the same tap (configurations at a tap's end, one intercept per
    point) gives dφ/d(share), and that slope times the protocols' difference in mean share the
    part of their φ̄ difference that composition alone would explain. CONFIGURATIONS: [(point,
    protocol, share, φ)] of points with one test square."""
    by_protocol = {}
    for point, proto, share, phi in configurations:
        by_protocol.setdefault(proto, {}).setdefault(point, []).append((share, phi))
    out = {"protocols": {}}
    for proto, groups in sorted(by_protocol.items()):
        shares = [x for g in groups.values() for x, _ in g]
        phis = [y for g in groups.values() for _, y in g]
        fit = within_slope(groups)
        out["protocols"][proto] = {
            "configurations": len(shares), "points": len(groups),
            "mean_share": statistics.fmean(shares), "mean_phi": statistics.fmean(phis),
            "slope": fit and fit[0], "slope_stderr": fit and fit[1]}
    fit = within_slope({(proto, p): g for proto, groups in by_protocol.items()
                        for p, g in groups.items()})
    if fit:
        out["slope"], out["slope_stderr"], out["pairs"] = fit
    protos = sorted(out["protocols"])
    if fit and len(protos) == 2:
        a, b = (out["protocols"][q] for q in protos)
        d_share = b["mean_share"] - a["mean_share"]
        out["share_difference"] = d_share
        out["phi_shift"] = fit[0] * d_share
        out["phi_shift_stderr"] = fit[1] * abs(d_share)
        out["phi_difference"] = b["mean_phi"] - a["mean_phi"]
        out["difference_of"] = f"{protos[1]} − {protos[0]}"
    return out


def composition_text(c):
    parts = [f"{proto}: small share {q['mean_share']:.3f} over {q['configurations']} "
             f"configurations" for proto, q in c["protocols"].items()]
    text = "test square's height band: " + ", ".join(parts)
    if "slope" in c:
        text += (f"; within points dφ/d(share) = {c['slope']:+.3f} ± {c['slope_stderr']:.3f} "
                 f"({c['pairs']} configurations)")
    if "phi_shift" in c:
        text += (f"; the share difference {c['share_difference']:+.3f} ({c['difference_of']}) "
                 f"would move φ by {c['phi_shift']:+.4f} ± {c['phi_shift_stderr']:.4f}, against "
                 f"a φ difference of {c['phi_difference']:+.4f} at these taps")
    return text


def finding_segregation(edwards, points, rows, tmp):
    """The paper's segregation check. Each point's last configuration at a tap's end (the
    newest in the campaign's segregation/POINT.csv, else its folder's checkpoint by `edwards
    snapshot --segregation`) gets segregation_test; so does the pile it started from (taps_done
    0 in that file: `snapshot --prepared`), the calibration of the test on a pile no tap has
    touched. Per protocol the points' χ² are pooled (the piles' histories differ: independent
    tests); a protocol is segregated when its pooled p is below 5 % divided by the number of
    protocols, and the profiles changed in time when, besides, its prepared piles' pooled p is
    not. "_profiles" (popped before output): the configurations tested, for the figure."""
    per_point, chosen, histories, configurations = [], {}, {}, []
    squares = [json.dumps(p.test_volume, sort_keys=True) for p in points]
    common_square = max(set(squares), key=squares.count) if squares else None
    for p, square in zip(points, squares):
        profiles = read_profiles(os.path.join(os.path.dirname(os.path.dirname(p.folder)),
                                              "segregation", p.name + ".csv"))
        later = [t for t in profiles if t > 0]
        if later:
            histories.setdefault(p.protocol, {})[p.name] = [
                (t, segregation_test(profiles[t])) for t in sorted(later)]
        if square == common_square:
            phi = {int(r["tap"]): float(r["phi"]) for r in p.rows}
            for t in later:
                share = band_share(profiles[t], p.test_volume)
                if t in phi and share is not None:
                    configurations.append((p.name, p.protocol, share, phi[t]))
        if later:
            d = profiles[max(later)]
            d["at_tap_boundary"] = True  # the campaign records only configurations at a tap's end
        elif os.path.exists(os.path.join(p.folder, "checkpoint.bin")):
            out = os.path.join(tmp, f"{p.name}-segregation.json")
            run([edwards, "snapshot", p.folder, "--segregation", out])
            with open(out) as f:
                d = json.load(f)
        else:
            continue
        q = {"point": p.name, "protocol": p.protocol, "parameter": p.parameter,
             "taps_done": d["taps_done"], "configurations": len(later)}
        chosen[p.name] = {"last": d if d["at_tap_boundary"] else None,
                          "prepared": profiles.get(0)}
        if 0 in profiles:
            q["prepared"] = segregation_test(profiles[0])
        if not d["at_tap_boundary"]:  # stopped inside a tap: the pile is moving
            q.update({"p_value": None, "skipped": "its checkpoint lies inside a tap"})
        else:
            q.update(segregation_test(d))
        per_point.append(q)
    tested = [q for q in per_point if q["p_value"] is not None]
    skipped = [q["point"] for q in per_point if q.get("skipped")]
    if not tested:
        return {"project": "no point has a checkpoint yet", "verdict": UNDECIDED, "points": [],
                "_profiles": {}}
    protocols = sorted({q["protocol"] for q in tested})
    level = 0.05 / len(protocols)
    groups, parts, segregated = {}, [], []
    for proto in protocols:
        mine = [q for q in tested if q["protocol"] == proto]
        g = pooled(mine)
        # One prepared pile per distinct preparation: points of one protocol and box share it.
        prepared = {json.dumps(q["prepared"]["small_share_by_bin"]): q["prepared"]
                    for q in mine if "prepared" in q}
        g["prepared"] = pooled(list(prepared.values())) if prepared else None
        # The mean profile over the points of the most common bin count (one box height).
        counts = [len(q["small_share_by_bin"]) for q in mine]
        bins = max(set(counts), key=lambda c: (counts.count(c), c))
        alike = [q for q in mine if len(q["small_share_by_bin"]) == bins]
        g["mean_small_share_by_bin"] = [statistics.fmean(q["small_share_by_bin"][b] for q in alike)
                                        for b in range(bins)]
        g["mean_over"] = len(alike)
        g["points"], g["rejected"] = len(mine), sum(q["p_value"] < 0.05 for q in mine)
        groups[proto] = g
        if g["p_value"] < level:
            segregated.append(proto)
        prep = g["prepared"]
        parts.append(
            f"{proto}: pooled χ² {g['chi2']:.1f} for {g['dof']} dof, p = {g['p_value']:.2g} "
            f"({g['rejected']} of {g['points']} points below 5 %); small share by height bin, "
            f"mean over the {g['mean_over']} points of {bins} bins, floor to surface: "
            + " ".join(f"{x:.2f}" for x in g["mean_small_share_by_bin"])
            + (f"; the prepared pile{'s' if len(prepared) > 1 else ''}: χ² {prep['chi2']:.1f} "
               f"for {prep['dof']} dof, p = {prep['p_value']:.2g}" if prep else
               "; no prepared pile recorded"))
    low, high = (f(q["taps_done"] for q in tested) for f in (min, max))
    text = (f"last configuration of {len(tested)} points (after "
            f"{low if low == high else f'{low}–{high}'} taps), "
            f"{tested[0]['bins']} height bins of the interior (pile's small share "
            f"{tested[0]['small_share']:.3f}); " + "; ".join(parts) +
            (f"; segregated (pooled p < {level:.3g}): {', '.join(segregated)}" if segregated
             else "") +
            (f"; not tested (checkpoint inside a tap): {', '.join(skipped)}" if skipped else ""))
    in_time = {proto: segregation_in_time(h) for proto, h in sorted(histories.items())}
    in_time = {proto: t for proto, t in in_time.items() if t}
    if in_time:
        text += "; over time (every recorded configuration after tap 0): " + "; ".join(
            in_time_text(proto, t) for proto, t in in_time.items())
    composition = test_band_composition(configurations) if configurations else None
    if composition:
        text += "; " + composition_text(composition)
    n_min = min(rows[q["point"]].get("n", 0) for q in tested)
    by_protocol = {}
    for q in tested:
        c = by_protocol.setdefault(q["protocol"], {"prepared": {}, "last": []})
        c["last"].append(chosen[q["point"]]["last"])
        if chosen[q["point"]]["prepared"]:
            prepared = chosen[q["point"]]["prepared"]
            c["prepared"][json.dumps(prepared["small_below"])] = prepared  # one per pile
    return {"project": text, "verdict": gated(bool(segregated), n_min), "points": per_point,
            "protocols": groups, "segregated": segregated, "in_time": in_time,
            "composition": composition,
            "_profiles": by_protocol}


PARAMETER_LABELS = {"negative_g": "pulse acceleration (m/s²)",
                    "rotating_g": "rotation frequency (Hz)"}
SET_FIGURES = ("q_v", "beta_phi", "ln_z", "sigma_phi", "stress")


def draw_figures(edwards, out, analysed, rows, reference, names, tmp):
    """`edwards plot` of the kept taps (each point's MSER-5 transient cut off, so the plot's
    analysis, without --discard, is the findings'); phi_parameter once per sweep (the plot
    takes one parameter label). Returns the paths written, PNGs first."""
    os.makedirs(out, exist_ok=True)
    csvs = {p.name: kept_taps_csv(p, rows[p.name]["discarded"], None, tmp, "kept")
            for p in analysed}

    def plot(series, ref, figures, to, extra=()):
        args = [edwards, "plot", "--reference", names[ref.name], "--test-area",
                repr(ref.test_area), "--figures", ",".join(figures), "--out", to, *extra]
        for p in series:
            args += ["--series", f"{names[p.name]}={csvs[p.name]}"]
        return run(args).split()

    written = []
    if len(analysed) >= 2:
        written += plot(analysed, reference, SET_FIGURES, out)
    for proto, label in PARAMETER_LABELS.items():
        group = [p for p in analysed if p.protocol == proto]
        if not group:
            continue
        to = os.path.join(tmp, "figures-" + proto)
        extra = ["--parameter-label", label]
        for p in group:
            extra += ["--parameter", f"{names[p.name]}={p.parameter!r}"]
        for path in plot(group, middle(group, rows), ("phi_parameter",), to, extra):
            name, ext = os.path.splitext(os.path.basename(path))
            target = os.path.join(out, f"{name}-{proto}{ext}")
            with open(path, "rb") as src, open(target, "wb") as dst:
                dst.write(src.read())
            written.append(target)
    order = ["phi_parameter", *SET_FIGURES]
    return sorted(written, key=lambda p: (not p.endswith(".png"),
                                          order.index(os.path.basename(p).split("-")[0]
                                                      .split(".")[0]), p))


def draw_segregation(edwards, out, by_protocol, tmp):
    """`edwards plot --profiles` of finding 10's configurations: per protocol the pile(s) the
    points started from and the points' last configurations (the curves are means over each
    set). Returns the paths written, PNG first."""
    campaign = load_campaign_module()
    args = [edwards, "plot", "--figures", "segregation", "--out", out]
    for proto, c in sorted(by_protocol.items()):
        for stage, configs in (("prepared", list(c["prepared"].values())), ("tapped", c["last"])):
            configs = [d for d in configs if d]
            if not configs:
                continue
            path = os.path.join(tmp, f"profiles-{proto}-{stage}.csv")
            with open(path, "w") as f:
                f.write(campaign.PROFILE_HEADER + "\n")
                for d in configs:
                    f.write("".join(r + "\n" for r in campaign.profile_rows(d)))
            label = proto.replace("_", " ") + f", {stage} ({len(configs)})"
            args += ["--profiles", f"{label}={path}"]
    if "--profiles" not in args:
        return []
    return sorted(run(args).split(), key=lambda p: not p.endswith(".png"))


@functools.cache
def load_campaign_module():
    """scripts/campaign as a module: the profile file's format has its one home there."""
    import importlib.machinery
    import importlib.util
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "campaign")
    loader = importlib.machinery.SourceFileLoader("campaign", path)
    spec = importlib.util.spec_from_loader("campaign", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def clean(x):
    """JSON without NaN: a value that does not exist is null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    return x


def md_cell(text):
    return str(text).replace("|", "\\|")


def findings_markdown(res, rows, figures, docs_dir):
    f = res["findings"]
    print("Generated by `scripts/paper_study.py findings --markdown` from the committed point "
          "folders: every β, ln Z, fit and p-value is `edwards analyze --json --discard auto` of "
          "the analysed points together (both estimators: `--method kde`, the paper's, and "
          "`logistic`), φ̄ and σ_φ per point and the halves are the report's, the stress means "
          "the CSV columns'.")
    print()
    na = ", ".join(f"{w['point']} ({w['taps']} taps, {w['discarded']} dropped)"
                   for w in res["not_analysed"]) or "none"
    print(f"- Analysed (≥ {res['min_taps']} taps after the MSER-5 transient): "
          f"{', '.join(res['analysed']) or 'none'}.")
    print(f"- Not analysed yet: {na}.")
    if res["comparison_points"]:
        print(f"- Comparison points only (another test area, so another V_g: left out of the β "
              f"analysis; φ̄ and σ_φ in the report): {', '.join(res['comparison_points'])}.")
    if res["excluded"]:
        print("- Left out of the sweep findings (other runs of the same parameters): " +
              "; ".join(f"{e['point']}: {e['why']}" for e in res["excluded"]) + ".")
    if res.get("reference"):
        print("- Series are named by the last part of the point's name (a6: negative-g-480-a6).")
        print(f"- Reference: {res['reference']}, the point of median φ̄ (the middle "
              f"of the V range, so it overlaps the most others); further references "
              f"(finding 5): {', '.join(res['references']) or 'none'} (each protocol's ends in "
              f"φ̄ and the other protocol's middle).")
    print()
    print("| # | finding | the project | the paper | verdict |")
    print("|---|---|---|---|---|")

    def row(n, what, project, paper, verdict):
        print(f"| {n} | {what} | {md_cell(project)} | {paper} | {verdict} |")

    def missing(key):
        return key not in f

    none = "needs two analysed points"
    row(1, "φ̄(g_p), negative g", f[1]["minimum"]["project"], f"minimum near g_p = "
        f"{PAPER_G_MIN:g} m/s²", f[1]["minimum"]["verdict"])
    row(1, "σ_φ(g_p), negative g", f[1]["peak"]["project"], "peak at the minimum of φ̄",
        f[1]["peak"]["verdict"])
    row(2, "φ̄(f), rotating g", f[2]["project"], f"about {PAPER_PHI_F[0]} at low f → about "
        f"{PAPER_PHI_F[1]} at high f", f[2]["verdict"])
    row(3, "normality (χ², 5 %)", f[3]["project"], f"rejected for every {PAPER_TAPS}-tap series, "
        "not for 100-tap series", f[3]["verdict"])
    if missing(4):
        for n, what in ((4, "Q linear in V"), (5, "β from other references"),
                        ("6", "β(φ̄), ideal quadron, ln Z, σ_φ(φ̄)"),
                        (7, "protocol independence"),
                        (8, "stress against φ̄")):
            row(n, what, none, "", UNDECIDED)
    else:
        p4 = f[4]["pairs"]
        curved = [p["series"] for p in p4 if p["q_curved"]]
        r2 = [p["r2"] for p in p4 if p["r2"] is not None]
        text = (f"{len(p4)} pairs against {res['reference']}: r² {min(r2):.3f} … {max(r2):.3f}, "
                f"curved (> 3 s.e.): {', '.join(curved) or 'none'}" if p4 else "no pair")
        text += f"; no overlap: {', '.join(f[4]['lacking_overlap']) or 'none'}"
        row(4, "Q linear in V = V_g/φ (kde)", text, "linear for every pair with enough overlap",
            f[4]["verdict"])
        parts = []
        for m, checks in f[5]["checks"].items():
            for c in checks:
                if c.get("p_value") is None:
                    parts.append(f"{m}, {c['reference']}: {c.get('error') or 'no test'}")
                else:
                    parts.append(f"{c['method']}, {c['reference']}: offset "
                                 f"{pm(c['offset'], c['offset_stderr'])} m⁻², p = "
                                 f"{c['p_value']:.2f}")
        row(5, "β from other references (`--references`)", "; ".join(parts) or "no further "
            "reference", "differ by a constant only", f[5]["verdict"])
        row("6a", "β(φ̄) of both branches on one curve", comparison_text(f["6a"]), "one curve",
            f["6a"]["verdict"])
        parts = []
        for m, q in f["6b"]["quadron"].items():
            if q.get("nz_over_vg") is None:
                parts.append(f"{m}: {q.get('error') or 'no fit'}")
            else:
                parts.append(f"{m}: {pm(q['nz_over_vg'], q['nz_over_vg_stderr'], 1)} m⁻² "
                             f"({q['z_paper']:+.1f} s.e. from the paper's), β0 = "
                             f"{pm(q['beta0'], q['beta0_stderr'])} m⁻², χ² = {q['chi2']:.2f} "
                             f"for {q['dof']} dof, residual rms of 1/φ̄ "
                             f"{pm(q.get('residual_rms'), None, 5)}")
        row("6b", "ideal-quadron fit N z̄/V_g", "; ".join(parts), f"{PAPER_NZ_OVER_VG} m⁻²",
            f["6b"]["verdict"])
        row("6c", "ln Z measured against predicted", "; ".join(
            f"{m}: max |Δ| = {pm(v['max_abs_z'], None, 2)} s.e., {v['beyond_1.96']} of "
            f"{v['series']} beyond 1.96" for m, v in f["6c"]["ln_z"].items()),
            "agree with the ideal quadron", f["6c"]["verdict"])
        row("6d", "σ_φ(φ̄) measured against predicted", "; ".join(
            f"{m}: predicted outside the measured 95 % CI at {v['outside_ci95']} of "
            f"{v['series']}" for m, v in f["6d"]["sigma"].items()),
            "agree with the ideal quadron", f["6d"]["verdict"])
        row(7, "protocol independence (`--protocol`)", comparison_text(f[7]),
            "one β(φ̄) for both protocols", f[7]["verdict"])
        row(8, "stress against φ̄", f[8]["why"], "not a unique function of φ̄", f[8]["verdict"])
    row(9, "halves (left/right column)", f[9]["project"], "Δφ̄ within 0.01 %, σ ratio within "
        "1 % of √2", f[9]["verdict"])
    row(10, "segregation", f[10]["project"], "checked by cumulative counts", f[10]["verdict"])
    print()
    biased = res.get("bootstrap_bias") or []
    if biased:
        print("Bootstrap errors (docs/analysis.md, \"The moving-block bootstrap's own bias\"): "
              "too small where the taps are correlated — " + "; ".join(
                  f"{b['point']}: {b['warning'].removeprefix('block_bootstrap_bias: ')}"
                  for b in biased) + ". Every other point's τ_int gives a bias under 10 % of "
              "variance.")
        print()
    print("Rules. " + res["verdict_rule"] + " (1) The extremum over the analysed points of the "
          "sweep, resolved when it has analysed points on both sides and its 95 % interval "
          "(autocorrelation-corrected) is clear of both neighbours'; then agrees when "
          f"{PAPER_G_MIN:g} lies strictly between the neighbours' g_p; at the end of the "
          "analysed range it is decided only when the sweep is complete. (2) Both ends of the "
          f"planned f range analysed; agrees when each φ̄ is within {PHI_F_TOLERANCE} of the "
          "paper's and the low-f interval lies below the high-f one. (3) Agrees when every "
          f"series with ≥ {PAPER_TAPS} taps kept is rejected, and the first-100 rejections are "
          "no more than chance. (4) `edwards analyze`'s q_curved (|curvature| > 3 s.e.). (5) Each "
          "further reference's χ² test that the β differences are one constant (p < 5 % "
          "rejects; the estimator is kde or the pairwise logistic). (6a, 7) The "
          "protocol-independence comparison of one quadron fit per label (branch or protocol), "
          "p < 5 % rejects. (6b) |N z̄/V_g − 556.51| > 1.96 s.e. rejects. (6c) ln Z_rel against "
          "the fit's prediction in units of ln Z_rel's error; (6d) the predicted σ_φ against the "
          "measured 95 % interval. (8) Pairs of points of different protocols or branches whose "
          "φ̄ intervals overlap; each stress component's means (plain standard errors, taps as "
          "independent) by z; agrees when more differ at 1.96 than chance explains. (9) A point "
          "whose Δφ̄ 95 % interval (paired, autocorrelation-corrected) lies beyond ±0.01 % "
          f"disagrees; agreement is decided at points with ≥ {PAPER_TAPS} taps: all within both "
          "tolerances. (10) Each analysed "
          "point's last configuration at a tap's end (the newest of the campaign's "
          "segregation/POINT.csv, else `edwards snapshot FOLDER --segregation`): a χ² test of "
          "one small-grain share in every height bin of "
          f"{SEGREGATION_BIN} largest diameters, the lowest and the highest diameter of the pile "
          "left out (there the centroids' heights differ by size: geometry, not segregation); "
          "the χ² of a protocol's points pooled (Σχ² for Σ dof); a protocol is segregated when "
          "its pooled p is below 5 % over the number of protocols. The same test of the pile "
          "the points started from (taps_done 0, `edwards snapshot SCENE --prepared`) is the "
          "calibration, and its passing while the tapped piles fail says the profile changed "
          "in time. Over time: every configuration recorded after tap 0, its χ² − dof averaged "
          "per protocol (0 without segregation; error from the scatter, configurations taken "
          "as independent, their lag-1 correlation beside) and its trend against taps_done "
          "(one intercept per point; a profile still forming rises). Composition: the small "
          "grains' share in the test square's height band at each recorded configuration "
          "against φ of the same tap (the points of one test square), its slope within points "
          "times the protocols' difference of mean share: the φ shift composition alone "
          "would explain.")
    if "series" in res:
        print()
        print("Per series (kde / logistic; β = β_rel + β0 in m⁻²; predictions of each "
              "estimator's quadron fit):")
        print()
        pairs = {p["series"]: p for p in f[4]["pairs"]}
        print("| series | n | φ̄ | Q: r², curvature / s.e. (kde) | β kde | β logistic | φ̄ "
              "predicted | σ_φ (95 % CI) | σ_φ predicted | ln Z_rel kde | ln Z_rel predicted "
              "(kde) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for s in res["series"]:
            r, q = rows[s["point"]], pairs.get(s["series"])
            qtext = "reference" if s["series"] == res["reference"] else (
                f"{q['r2']:.3f}, {pm(q['curvature_z'], None, 1)}" if q else "no overlap")
            print(f"| {s['series']} | {s['n']} | {s['phi_mean']:.5f} | {qtext} | "
                  f"{pm(s['beta_kde'], s['beta_rel_stderr_kde'])} | "
                  f"{pm(s['beta_logistic'], s['beta_rel_stderr_logistic'])} | "
                  f"{pm(s['phi_mean_predicted_kde'], None, 5)} / "
                  f"{pm(s['phi_mean_predicted_logistic'], None, 5)} | "
                  f"{with_ci(r['phi_std'], r['phi_std_ci95'])} | "
                  f"{pm(s['phi_std_predicted_kde'], None, 5)} / "
                  f"{pm(s['phi_std_predicted_logistic'], None, 5)} | "
                  f"{pm(s['ln_z_rel_kde'], s['ln_z_rel_stderr_kde'], 1)} | "
                  f"{pm(s['ln_z_rel_predicted_kde'], None, 1)} |")
        print()
        print("β errors are β_rel's (the bootstrap's; the reference's is 0, β0's error is the "
              "fit's, in 6b).")
    if figures:
        print()
        names = {os.path.basename(p) for p in figures}
        for proto in PARAMETER_LABELS:
            if f"phi_parameter-{proto}.png" not in names:
                print(f"(No phi_parameter-{proto}: no {proto} point analysed.)")
                print()
        for path in figures:
            if path.endswith(".png"):
                name = os.path.splitext(os.path.basename(path))[0]
                print(f"![{name}]({os.path.relpath(path, docs_dir)})")


def comparison_text(c):
    if c.get("why"):
        return c["why"]
    parts = []
    for m, v in c["comparison"].items():
        if not v["comparisons"]:
            parts.append(f"{m}: " + next((p["error"] for p in v["protocols"] if p.get("error")),
                                         "no comparison"))
        for k in v["comparisons"]:
            a, b = k.get("a"), k.get("b")
            fit = "one joint fit" if k.get("joint") else "separate fits"
            parts.append(f"{m} ({fit}): {a} vs {b}: p = {pm(k.get('p_value'), None, 3)}, Mahalanobis "
                         f"{pm(k.get('mahalanobis'), None, 2)}, z(N z̄/V_g) "
                         f"{pm(k.get('z_nz_over_vg'), None, 1)}, z(β0) "
                         f"{pm(k.get('z_beta0'), None, 1)}, max curve z "
                         f"{pm(k.get('curve_max_z'), None, 1)}")
    return "; ".join(parts)


def load_points(directory, edwards):
    points_dir = os.path.join(directory, "points")
    if not os.path.isdir(points_dir):
        raise RuntimeError(f"{directory}: no points/ folder (a campaign folder, docs/campaign.md)")
    folders = sorted(os.path.join(points_dir, n) for n in os.listdir(points_dir)
                     if os.path.exists(os.path.join(points_dir, n, "taps.csv")))
    points = []
    for folder in folders:
        try:
            points.append(Point(folder, edwards))
        except (OSError, ValueError, KeyError) as e:  # a missing or broken scene or job file
            raise RuntimeError(f"point {os.path.basename(folder)}: {type(e).__name__}: {e}")
    points.sort(key=lambda p: (p.protocol, p.width or 0, p.parameter or 0, p.name))
    return points


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="the per-point table and the time-step checks")
    r.add_argument("--min-taps", type=int, default=60,
                   help="points with fewer taps are left out (default 60)")
    f = sub.add_parser("findings", help="the paper's findings against the project's numbers")
    f.add_argument("--min-taps", type=int, default=100,
                   help="points with fewer taps after the transient are listed as not analysed "
                        "yet (default 100, at least edwards analyze's 50)")
    f.add_argument("--json", metavar="FILE", help="also write the findings as JSON to FILE")
    f.add_argument("--figures", metavar="OUTDIR",
                   help="draw the figures there with edwards plot (PNG, SVG, JSON)")
    n = sub.add_parser("null", help="finding 7's protocol-independence test calibrated on "
                       "series drawn from one ideal-quadron ensemble at the study's points")
    n.add_argument("--min-taps", type=int, default=100,
                   help="the points findings analyses (default 100, as findings)")
    n.add_argument("--replicates", type=int, default=200, help="synthetic sets (default 200)")
    n.add_argument("--seed", type=int, default=1, help="the sets' generator seed (default 1)")
    n.add_argument("--json", metavar="FILE", help="also write the result as JSON to FILE")
    n.add_argument("--references", default="", metavar="NAME,...",
                   help="further analysed points: every null set is analysed again with each "
                        "as the reference, calibrating the study's p against it; 'all': every "
                        "analysed point, and the minimum p over them calibrated too")
    n.add_argument("--ensemble", default="quadron", choices=("quadron", "pooled"),
                   help="what the null sets are drawn from: the ideal-quadron model (edwards "
                        "sample; default) or the study's own kept taps pooled and reweighted to "
                        "one density of states")
    n.add_argument("--methods", default=",".join(METHODS), metavar="NAME,...",
                   help="the estimators whose null sets are analysed (default: "
                        f"{','.join(METHODS)})")
    for s in (r, f, n):
        s.add_argument("dir", nargs="?", default=os.path.join(ROOT, "data", "paper-study"))
        s.add_argument("--edwards", default=os.path.join(ROOT, "build", "bin", "edwards"))
        s.add_argument("--markdown", action="store_true")
        s.add_argument("--into", metavar="FILE",
                       help="the markdown into FILE, between the lines '<!-- paper_study.py "
                            "COMMAND: begin -->' and '<!-- paper_study.py COMMAND: end -->' "
                            "(docs/reproduction.md), the rest of FILE unchanged")
        s.add_argument("--block", metavar="NAME",
                       help="with --into: the block '<!-- paper_study.py COMMAND NAME: begin "
                            "-->' instead, so that a page holds more than one of a command")
    args = parser.parse_args()
    if args.block is not None and not re.fullmatch(r"[A-Za-z0-9_-]+", args.block):
        parser.error("--block: a name of letters, digits, '-' and '_'")
    if args.block and not args.into:
        parser.error("--block: only with --into")
    if args.into:
        import markdown_block  # beside this script (run as a script, its folder is on the path)
        args.markdown = True
        name = f"paper_study.py {args.command}" + (f" {args.block}" if args.block else "")
        why = markdown_block.check(args.into, name)
        if why:
            parser.error(why)
        return markdown_block.into(args.into, name, lambda: run_command(args, parser))
    return run_command(args, parser)


def run_command(args, parser):
    if args.command in ("findings", "null") and args.min_taps < 50:
        parser.error("--min-taps: edwards analyze needs at least 50 taps")
    if args.command == "null" and args.replicates < 1:
        parser.error("--replicates: at least 1")
    points = load_points(args.dir, args.edwards)
    if args.command == "null":
        return run_null(args, points)
    if args.command == "report":
        points = [p for p in points if len(p.rows) >= args.min_taps]
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for p in points:
            try:
                rows.append(point_row(args.edwards, p, tmp))
            except (ValueError, KeyError) as e:  # a bad or missing column of taps.csv
                raise RuntimeError(f"point {p.name} ({p.taps_csv}): {type(e).__name__}: {e}")
        if args.command == "findings":
            by_name = {r["point"]: r for r in rows}
            res = clean(findings(args.edwards, points, by_name, args.min_taps, args.figures,
                                 tmp))
            if args.json:
                with open(args.json, "w") as out:
                    json.dump(res, out, indent=1, allow_nan=False)
                    out.write("\n")
            if args.markdown:
                # Figure links relative to the page they go into.
                page_dir = (os.path.dirname(os.path.abspath(args.into)) if args.into
                            else os.path.join(ROOT, "docs"))
                findings_markdown(res, by_name, res["figures"], page_dir)
            elif not args.json:
                json.dump(res, sys.stdout, indent=1, allow_nan=False)
                print()
            return 0
    checks = time_step_checks(args.edwards, points)
    mirrors = mirror_checks(args.edwards, points, {r["point"]: r for r in rows})
    used = compute_used(points)
    if args.markdown:
        markdown(rows, checks, mirrors)
        print()
        print(f"Compute: {used['taps']} taps stored; the {used['runs']} recorded runs of the "
              f"points' jobs measured {used['taps_in_runs']} of them in "
              f"{used['job_hours']:.1f} job-hours of wall (one thread each, preparations "
              "included; taps of jobs older than the runs' record are in no run); by code "
              "version: " + ", ".join(
                  f"{v} {c['taps']} taps" for v, c in used["by_code_version"].items()) + ".")
    else:
        json.dump({"points": rows, "time_step_checks": checks, "mirror_checks": mirrors,
                   "compute": used}, sys.stdout, indent=1)
        print()
    return 0


def run_null(args, points):
    rows = {}
    for p in points:
        s = analyze(args.edwards, p, "auto")
        rows[p.name] = {"n": s.get("n", 0), "phi_mean": s.get("phi_mean")}
    def progress(done, total):
        if done % 10 == 0 or done == total:
            print(f"null: {done} of {total} sets", file=sys.stderr, flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        refs = [x for x in args.references.split(",") if x]
        methods = tuple(x for x in args.methods.split(",") if x)
        res = clean(protocol_null(args.edwards, points, rows, args.min_taps, args.replicates,
                                  args.seed, tmp, progress, refs, methods, args.ensemble))
    if args.json:
        with open(args.json, "w") as out:
            json.dump(res, out, indent=1, allow_nan=False)
            out.write("\n")
    if args.markdown:
        null_markdown(res)
    elif not args.json:
        json.dump(res, sys.stdout, indent=1, allow_nan=False)
        print()
    return 0

if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        print(f"paper_study: {e}", file=sys.stderr)
        sys.exit(1)
