#!/usr/bin/env python3
"""The tap-statistics-against-time-step study (docs/convergence.md, "Tap statistics against
time step"): the report over the campaign data/timestep-study (docs/campaign.md).

  scripts/campaign run data/timestep-study --for 2h      # runs or resumes the study
  scripts/timestep_study.py report [--edwards build/bin/edwards] [--markdown]
                                  [--into docs/convergence.md]

`report` analyses each point's points/NAME/taps.csv with `edwards analyze` (the first 10 taps
discarded, points with fewer than 60 taps left out) and prints, per intensity and setting, φ̄
and σ_φ with 95 % intervals and their differences to the reference setting (gear6 at 5e-6 s,
or gear6 at 1e-5 s while that is missing, or the first available) in units of the combined
standard error, β_rel between the protocol's two intensities, the fraction of taps not at
rest, the mean relaxation time, the steps per tap and the wall seconds per tap over the runs
job.json recorded (none for the earliest, which predate the record), and `edwards compare`'s
p-values of each setting against the reference (Welch's t for the mean, F for the variance,
Kolmogorov–Smirnov for the shape; docs/analysis.md, "Comparing two series").
"""
import argparse
import csv
import functools
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STUDY = os.path.join(ROOT, "data", "timestep-study")
POINTS = os.path.join(STUDY, "points")
DISCARD = 10
SETTINGS = [("gear6", 5e-6), ("gear6", 1e-5), ("verlet", 5e-5), ("verlet", 2.5e-5),
            ("verlet", 1e-5)]
PROTOCOLS = {"negative g": ("negative-g-a10", "negative-g-a20"),
             "rotating g": ("rotating-g-f0p5", "rotating-g-f1p5")}


def taps_path(name):
    return os.path.join(POINTS, name, "taps.csv")


@functools.lru_cache(maxsize=None)
def read_taps(name):
    """A point's taps, read once per report."""
    with open(taps_path(name)) as f:
        return tuple(csv.DictReader(f))


def analyze(edwards, series, reference, test_area):
    args = [edwards, "analyze", "--reference", reference, "--test-area", repr(test_area),
            "--discard", str(DISCARD), "--json"]
    for n in series:
        args += ["--series", f"{n}={taps_path(n)}"]
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip())
    return {s["name"]: s for s in json.loads(out.stdout)["series"]}


def compare(edwards, a, b):
    """p-values (mean, variance, shape) of point a against point b."""
    out = subprocess.run([edwards, "compare", taps_path(a), taps_path(b), "--discard",
                          str(DISCARD), "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip())
    d = json.loads(out.stdout)
    return tuple(d[k]["p_value"] for k in ("mean", "variance", "shape"))


def se(ci):
    return (ci[1] - ci[0]) / (2 * 1.959964)


def report(edwards, markdown):
    from paper_study import wall_per_tap  # beside this script: the one rule over job.json runs
    available = {f for f in os.listdir(POINTS) if os.path.exists(taps_path(f))}
    out = []
    for protocol, intensities in PROTOCOLS.items():
        beta = {}
        for intensity in intensities:
            scene = json.load(open(os.path.join(STUDY, "scenes",
                                                f"{intensity}-gear6-1e-05.json")))
            area = scene["measure"]["test_volume"]["size"] ** 2
            names = [f"{intensity}-{i}-{dt:g}" for i, dt in SETTINGS]
            names = [n for n in names if n in available and len(read_taps(n)) >= DISCARD + 50]
            if not names:
                continue
            ref = next((n for n in names if n.endswith("gear6-5e-06")), None) or \
                next((n for n in names if n.endswith("gear6-1e-05")), names[0])
            stats = analyze(edwards, names, ref, area)
            r = stats[ref]
            for n in names:
                s = stats[n]
                taps = read_taps(n)[DISCARD:]
                steps = [int(t["steps"]) for t in read_taps(n)]
                per_tap = (steps[-1] - steps[DISCARD - 1]) / len(taps)
                d_mean = (s["phi_mean"] - r["phi_mean"]) / math.hypot(se(s["phi_mean_ci95"]),
                                                                     se(r["phi_mean_ci95"]))
                d_std = (s["phi_std"] - r["phi_std"]) / math.hypot(se(s["phi_std_ci95"]),
                                                                  se(r["phi_std_ci95"]))
                out.append({
                    "protocol": protocol, "intensity": intensity,
                    "setting": n[len(intensity) + 1:], "reference": n == ref, "n": s["n"],
                    "phi_mean": s["phi_mean"], "phi_mean_ci95": s["phi_mean_ci95"],
                    "phi_std": s["phi_std"], "phi_std_ci95": s["phi_std_ci95"],
                    "d_mean": 0.0 if n == ref else d_mean, "d_std": 0.0 if n == ref else d_std,
                    "p_values": None if n == ref else compare(edwards, n, ref),
                    "not_at_rest": sum(t["at_rest"] == "0" for t in taps) / len(taps),
                    "relaxation": sum(float(t["relaxation_time"]) for t in taps) / len(taps),
                    "steps_per_tap": per_tap,
                    "wall_per_tap": wall_per_tap(json.load(open(os.path.join(POINTS, n,
                                                                             "job.json"))))})
        # beta_rel of the stronger intensity against the weaker, per setting.
        low, high = intensities
        for i, dt in SETTINGS:
            a, b = f"{low}-{i}-{dt:g}", f"{high}-{i}-{dt:g}"
            if a in available and b in available and min(len(read_taps(a)),
                                                            len(read_taps(b))) >= DISCARD + 50:
                scene = json.load(open(os.path.join(STUDY, "scenes", f"{low}-gear6-1e-05.json")))
                area = scene["measure"]["test_volume"]["size"] ** 2
                try:
                    s = analyze(edwards, [a, b], a, area)[b]
                    beta[f"{i}-{dt:g}"] = (s["beta_rel"], s["beta_rel_stderr"])
                except RuntimeError as e:
                    beta[f"{i}-{dt:g}"] = (None, str(e))
        for row in out:
            if row["protocol"] == protocol and row["intensity"] == high:
                row["beta_rel"] = beta.get(row["setting"])
    if markdown:
        print("| protocol | intensity | setting | taps | φ̄ (95 % CI) | Δφ̄/SE | σ_φ (95 % CI) | "
              "Δσ/SE | p mean / var / shape | β_rel high vs low (1/m²) | not at rest | relaxation (s) | "
              "steps/tap | wall s/tap |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in out:
            b = r.get("beta_rel")
            bt = "" if not b else (f"{b[0]:.0f} ± {b[1]:.0f}" if b[0] is not None else "n/a")
            ref = " (ref)" if r["reference"] else ""
            pv = "" if not r["p_values"] else " / ".join(f"{v:.2f}" for v in r["p_values"])
            print(f"| {r['protocol']} | {r['intensity']} | {r['setting']}{ref} | {r['n']} | "
                  f"{r['phi_mean']:.5f} [{r['phi_mean_ci95'][0]:.5f}, {r['phi_mean_ci95'][1]:.5f}] | "
                  f"{r['d_mean']:+.2f} | {r['phi_std']:.5f} [{r['phi_std_ci95'][0]:.5f}, "
                  f"{r['phi_std_ci95'][1]:.5f}] | {r['d_std']:+.2f} | {pv} | {bt} | "
                  f"{100 * r['not_at_rest']:.1f} % | {r['relaxation']:.3f} | "
                  f"{r['steps_per_tap']:.0f} | "
                  f"{'–' if r['wall_per_tap'] is None else format(r['wall_per_tap'], '.1f')} |")
    else:
        json.dump(out, sys.stdout, indent=1)
        print()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report")
    r.add_argument("--edwards", default=os.path.join(ROOT, "build", "bin", "edwards"))
    r.add_argument("--markdown", action="store_true")
    r.add_argument("--into", metavar="FILE",
                   help="the markdown table into FILE, between the lines '<!-- timestep_study.py "
                        "report: begin -->' and '<!-- timestep_study.py report: end -->' "
                        "(docs/convergence.md), the rest of FILE unchanged")
    a = p.parse_args()
    if a.into:
        import markdown_block  # beside this script (run as a script, its folder is on the path)
        why = markdown_block.check(a.into, "timestep_study.py report")
        if why:
            p.error(why)
        markdown_block.into(a.into, "timestep_study.py report", lambda: report(a.edwards, True))
    else:
        report(a.edwards, a.markdown)


if __name__ == "__main__":
    main()
