#!/usr/bin/env python3
"""Writes the points of the paper's study (issue 10) into data/paper-study: a scene per point
under data/paper-study/scenes/ and their entries in data/paper-study/campaign.json, keeping the
pilot's points as they are. Nothing runs; `scripts/campaign run data/paper-study ...` does.

  scripts/make_paper_study.py --integrator verlet --time-step 5e-5 [--max-relaxation 6]
                              [--check-time-step 2.5e-5] [--rounds N,N,...] [--dry-run]

The points (docs/reproduction.md, "The campaign"): both sweeps of scenes/paper at 480 mm, one
seed per point (the scenes' seed 1) — negative g at g_p = 6 ... 28 m/s^2 (12 points), rotating g
at f = 0.5 ... 2 turns/s (7 points); the literal 280 mm negative-g box at g_p = 20; and the
paper's time-step check, g_p = 20 and f = 1.5 again at --check-time-step; and the mirror check,
f = 1.5 and 2 turned clockwise (`protocol.sense`), whose left-right asymmetry of φ should change
sign if the turn's sense causes it (docs/reproduction.md, the halves). Taps: 3000 at g_p = 10, 20
and f = 0.5, 1.5 (the paper's 3000-tap findings), 1000 elsewhere, 300 for the checks.
Priorities: the four 3000-tap points first, then the sweeps from the paper's ends inwards, the
mirror check, the 280 mm box and the time-step checks last.

Every point takes the scenes/paper scene and changes only what the study decided: the
integrator and time step (the time-step study, docs/convergence.md), adaptive settling and,
with --max-relaxation, a longer limit on a tap's relaxation so that taps end at rest
(docs/settling.md: the pilot's 5 of 100 taps hit the paper's 2.9 s). The decisions are written
into each scene, so the scene files say exactly what ran.

--rounds 150,400,1000 runs the study in rounds: campaign.json's "rounds" (docs/campaign.md) takes
every point to 150 taps (or its planned number, if fewer) before any goes on, then all to 400,
then to 1000, then each to its planned number; scripts/campaign goes from one round to the next
by itself, extending the finished jobs from their last tap. So every point of both sweeps has a
first φ̄ and σ_φ after one round. (Until session 12 the rounds were per-entry "taps" caps raised
by hand with an option --taps-now; the rounds it ran were 150, 400 and 1000. The study runs
--rounds 150,400,1000,2000 since session 14: the four 3000-tap points go to 2000 together.)

--mirror-taps 1000 raises the two mirror-check points (f = 1.5 and 2 turned clockwise) from their
scenes' 300 taps to 1000 through campaign.json's per-point "taps" (docs/campaign.md: a finished
job is extended), leaving the scenes as they ran; the study uses it since session 14, when
f = 2's mirror differed from f = 2 in φ̄ at p = 0.01 with 300 taps.
"""
import argparse
import json
import os
import sys

STUDY = "data/paper-study"
PULSES = [6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28]
FREQUENCIES = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
LONG = {("negative-g", 10), ("negative-g", 20), ("rotating-g", 0.5), ("rotating-g", 1.5)}


def label(x):
    return ("%g" % x).replace(".", "p")


MIRRORED = [1.5, 2.0]  # rotating g, turned clockwise too
MIRROR_SUFFIX = "-clockwise"
CHECK_TAPS = 300  # the mirror and time-step checks' scenes


def point(kind, width, value, taps, args, time_step=None, clockwise=False):
    """The scene of one point: scenes/paper's, with the study's decisions."""
    name = (f"negative-g-{width}-a{label(value)}" if kind == "negative-g"
            else f"rotating-g-{width}-f{label(value)}")
    with open(f"scenes/paper/{name}.json") as f:
        scene = json.load(f)
    dt = time_step if time_step is not None else args.time_step
    scene["integrator"] = args.integrator
    scene["time_step"] = dt
    scene["protocol"]["taps"] = taps
    scene["protocol"]["settle"] = "adaptive"
    if args.max_relaxation is not None:
        scene["protocol"]["max_relaxation"] = args.max_relaxation
    if time_step is not None:
        name += f"-dt{'%g' % dt}"
    if clockwise:
        scene["protocol"]["sense"] = "clockwise"
        name += MIRROR_SUFFIX
    scene["name"] = name
    return name, scene


def priority(kind, value):
    """Higher runs first: the 3000-tap points, then each sweep from its ends inwards."""
    if (kind, value) in LONG:
        return 90
    values = PULSES if kind == "negative-g" else FREQUENCIES
    i = values.index(value)
    return 80 - 2 * min(i, len(values) - 1 - i)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--integrator", required=True, choices=["gear6", "verlet"])
    p.add_argument("--time-step", type=float, required=True)
    p.add_argument("--max-relaxation", type=float, default=None)
    p.add_argument("--check-time-step", type=float, default=None,
                   help="the second time step of the paper's check (default: half --time-step)")
    p.add_argument("--rounds", default=None,
                   help="increasing taps a point, comma-separated: campaign.json's rounds")
    p.add_argument("--mirror-taps", type=int, default=None,
                   help=f"raise the mirror check's points from their scenes' {CHECK_TAPS} taps "
                        "to this many (campaign.json's per-point taps; the scenes unchanged)")
    p.add_argument("--dry-run", action="store_true", help="print the points, write nothing")
    args = p.parse_args()
    check_dt = args.check_time_step or args.time_step / 2
    rounds = None
    if args.rounds is not None:
        try:
            rounds = [int(x) for x in args.rounds.split(",")]
        except ValueError:
            p.error(f"--rounds: '{args.rounds}' is not whole numbers separated by commas")
        if any(r < 1 for r in rounds) or any(a >= b for a, b in zip(rounds, rounds[1:])):
            p.error(f"--rounds: '{args.rounds}' is not increasing numbers >= 1")
    if args.mirror_taps is not None and args.mirror_taps < CHECK_TAPS:
        p.error(f"--mirror-taps: {args.mirror_taps} is below the scenes' {CHECK_TAPS} "
                "(a campaign's taps are only raised)")

    points = []
    for g in PULSES:
        taps = 3000 if ("negative-g", g) in LONG else 1000
        points.append((point("negative-g", 480, g, taps, args), priority("negative-g", g)))
    for f in FREQUENCIES:
        taps = 3000 if ("rotating-g", f) in LONG else 1000
        points.append((point("rotating-g", 480, f, taps, args), priority("rotating-g", f)))
    for f in MIRRORED:
        points.append((point("rotating-g", 480, f, CHECK_TAPS, args, clockwise=True), 60))
    points.append((point("negative-g", 280, 20, 1000, args), 50))
    points.append((point("negative-g", 480, 20, CHECK_TAPS, args, check_dt), 40))
    points.append((point("rotating-g", 480, 1.5, CHECK_TAPS, args, check_dt), 40))

    path = os.path.join(STUDY, "campaign.json")
    with open(path) as f:
        campaign = json.load(f)
    kept = [pt for pt in campaign["points"] if not pt["scene"].startswith("scenes/")]
    entries = []
    for (name, scene), prio in points:
        entry = {"scene": f"scenes/{name}.json", "priority": prio}
        planned = scene["protocol"]["taps"]
        if name.endswith(MIRROR_SUFFIX) and args.mirror_taps not in (None, planned):
            entry["taps"] = planned = args.mirror_taps  # raised in the campaign, not the scene
        entries.append(entry)
        if args.dry_run:
            print(f"{prio:3d}  {name:32s} {planned:5d} taps  "
                  f"{scene['integrator']} {scene['time_step']:g} s")
    if args.dry_run:
        print(f"rounds: {rounds or 'none'}")
        return 0
    os.makedirs(os.path.join(STUDY, "scenes"), exist_ok=True)
    for (name, scene), _ in points:
        with open(os.path.join(STUDY, "scenes", f"{name}.json"), "w") as f:
            json.dump(scene, f, indent=2)
            f.write("\n")
    # Keys in the documented order: name, workers, rounds (if any), points.
    campaign.pop("rounds", None)
    campaign.pop("points")
    if rounds:
        campaign["rounds"] = rounds
    campaign["points"] = kept + entries
    with open(path, "w") as f:
        json.dump(campaign, f, indent=2)
        f.write("\n")
    print(f"{len(entries)} points written to {path} (and {len(kept)} kept)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
