#!/usr/bin/env python3
"""The report of the paper's study (issue 10, docs/reproduction.md) from the committed campaign
data alone: nothing is run again.

  scripts/paper_study.py report [DIR] [--edwards build/bin/edwards] [--markdown]

DIR (default data/paper-study) is a campaign folder (docs/campaign.md); every point with a
points/NAME/taps.csv is reported. Per point: its protocol and parameter (g_p or f), taps, the
transient dropped by MSER-5 (`edwards analyze --discard auto`), φ̄ and σ_φ with their
autocorrelation-corrected 95 % intervals and τ_int (`edwards analyze`), the χ² normality p for
all taps kept and for the first 100 of them (the paper: rejected at 3000 taps, not at 100), the
halves check (the test square's left and right columns: relative difference of their φ̄, and
their mean σ over σ_φ √2 — the paper: 0.01 % and within 1 % of 1), the taps measured while not
at rest, the relaxation's mean and longest, steps per tap and wall time per tap (job.json's runs).
Then the time-step checks (a point and its `-dtX` twin): `edwards compare --discard auto`'s
p-values for mean, variance and shape.

Every number comes from the edwards binary (analysis) or is a plain count or mean of a CSV
column; the test square's area comes from `edwards expand --facts` (the scene's own rule).
"""
import argparse
import csv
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
        p = self.scene["protocol"]
        self.protocol = p["kind"]
        self.parameter = p.get("pulse_accel") if self.protocol == "negative_g" else p.get("frequency")
        self.width = self.scene.get("box", {}).get("width")

    def wall_per_tap(self):
        """Wall seconds per tap over the job's recorded runs (preparations included)."""
        runs = [r for r in self.job.get("runs", []) if r.get("stopped_ms")]  # ended runs only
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


def first_taps_csv(point, discard, n, tmp):
    """A CSV of the first n taps after the transient (the paper's short-series normality)."""
    path = os.path.join(tmp, f"{point.name}-first{n}.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(point.rows[0].keys()))
        w.writeheader()
        for r in point.rows[discard:discard + n]:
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
        short = first_taps_csv(point, discard, 100, tmp)
        out = run([edwards, "analyze", "--series", f"first={short}", "--reference", "first",
                   "--test-area", repr(point.test_area), "--json"])
        row["normality_p_first100"] = json.loads(out)["series"][0]["normality"]["p_value"]
    else:
        row["normality_p_first100"] = None
    row["halves_mean_rel"], row["halves_std_ratio"] = halves(point, discard)
    kept = point.rows[discard:]
    row["not_at_rest"] = sum(r["at_rest"] == "0" for r in kept)
    relax = [float(r["relaxation_time"]) for r in kept]
    row["relaxation_mean"], row["relaxation_max"] = statistics.fmean(relax), max(relax)
    steps = [int(r["steps"]) for r in point.rows]
    first = max(discard, 1)  # steps are counted from the run's start: per tap, differences
    row["steps_per_tap"] = (steps[-1] - steps[first - 1]) / max(1, len(steps) - first)
    row["wall_per_tap"] = point.wall_per_tap()
    return row


def time_step_checks(edwards, points):
    by_name = {p.name: p for p in points}
    checks = []
    for p in points:
        m = re.fullmatch(r"(.+)-dt([0-9.e-]+)", p.name)
        if m and m.group(1) in by_name:
            base = by_name[m.group(1)]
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


def markdown(rows, checks):
    print("| point | taps | dropped (MSER-5) | φ̄ (95 % CI) | σ_φ (95 % CI) | τ_int | χ² p all / "
          "first 100 | halves: Δφ̄ / φ̄, σ ratio to √2 | not at rest | relaxation mean / max (s) "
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
              f"{100 * r['halves_mean_rel']:+.3f} %, {r['halves_std_ratio']:.3f} | "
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


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="the per-point table and the time-step checks")
    r.add_argument("dir", nargs="?", default=os.path.join(ROOT, "data", "paper-study"))
    r.add_argument("--edwards", default=os.path.join(ROOT, "build", "bin", "edwards"))
    r.add_argument("--markdown", action="store_true")
    r.add_argument("--min-taps", type=int, default=60,
                   help="points with fewer taps are left out (default 60)")
    args = parser.parse_args()
    points_dir = os.path.join(args.dir, "points")
    folders = sorted(os.path.join(points_dir, n) for n in os.listdir(points_dir)
                     if os.path.exists(os.path.join(points_dir, n, "taps.csv")))
    points = [Point(f, args.edwards) for f in folders]
    points = [p for p in points if len(p.rows) >= args.min_taps]
    points.sort(key=lambda p: (p.protocol, p.width or 0, p.parameter or 0, p.name))
    with tempfile.TemporaryDirectory() as tmp:
        rows = [point_row(args.edwards, p, tmp) for p in points]
    checks = time_step_checks(args.edwards, points)
    if args.markdown:
        markdown(rows, checks)
    else:
        json.dump({"points": rows, "time_step_checks": checks}, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        print(f"paper_study: {e}", file=sys.stderr)
        sys.exit(1)
