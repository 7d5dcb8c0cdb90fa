#!/usr/bin/env python3
"""Writes the paper's scenes (Becker & Kassner 2015) into scenes/paper and scenes/small.

Decisions (docs/physics.md): default box width 480 mm (the literal
280 mm cannot hold the 400 mm test square; a 280 mm negative-g variant is written too, with the
default test square, which keeps two large diameters from every wall); pulse as an acceleration
in m/s^2, swept 6..28; rotation frequency f swept 0.5..2 Hz, rest 3 s; velocity Verlet at the
paper's dt = 5e-5 s (the time-step study found its tap statistics indistinguishable from gear6
at 5e-6 s, at a fifth of gear6's steps at 1e-5 s: docs/convergence.md, "Tap statistics against
time step"); adaptive settling, with a relaxation of up to 6 s so that taps are measured at rest
(the pilot: 5 of 100 taps reached the paper's 2.9 s, docs/reproduction.md); 3000 taps per point.
Run from the repository root: scripts/make_paper_scenes.py
"""
import copy
import json
import os

GRAINS = [{"count": 544, "sides": 10, "circumradius": 0.009},
          {"count": 640, "sides": 10, "circumradius": 0.00636}]
MATERIAL = {"young_modulus": 1000, "friction": 0.6, "damping": 0.5, "density": 1.0}
PULSES = [6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28]
FREQUENCIES = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]


def base(name, width, height, protocol, seed=1):
    scene = {"name": name, "seed": seed, "box": {"width": width, "height": height},
             "grains": copy.deepcopy(GRAINS), "material": MATERIAL, "time_step": 5e-5,
             "integrator": "verlet", "gravity": [0, -9.81], "protocol": protocol,
             "measure": {"stress": True, "segregation": False}}
    return scene


def negative_g(pulse, taps=3000):
    return {"kind": "negative_g", "pulse_accel": pulse, "pulse_duration": 0.1, "period": 3.0,
            "taps": taps, "settle": "adaptive", "max_relaxation": 6.0}


def rotating_g(frequency, taps=3000):
    return {"kind": "rotating_g", "frequency": frequency, "rest": 3.0, "taps": taps,
            "settle": "adaptive", "max_relaxation": 6.0}


def write(path, scene):
    with open(path, "w") as f:
        json.dump(scene, f, indent=2)
        f.write("\n")


def label(x):
    return ("%g" % x).replace(".", "p")


def main():
    out = "scenes/paper"
    for g in PULSES:
        write(f"{out}/negative-g-480-a{label(g)}.json",
              base(f"negative-g-480-a{label(g)}", 0.48, None, negative_g(g)))
        write(f"{out}/negative-g-280-a{label(g)}.json",
              base(f"negative-g-280-a{label(g)}", 0.28, None, negative_g(g)))
    for f in FREQUENCIES:
        write(f"{out}/rotating-g-480-f{label(f)}.json",
              base(f"rotating-g-480-f{label(f)}", 0.48, 0.9, rotating_g(f)))
    # Sweep files (one job per value when submitted to edwardsd).
    neg = base("negative-g-480", 0.48, None, negative_g(PULSES[0]))
    write(f"{out}/negative-g-480.sweep.json",
          {"base": neg, "sweep": {"protocol.pulse_accel": PULSES}})
    rot = base("rotating-g-480", 0.48, 0.9, rotating_g(FREQUENCIES[0]))
    write(f"{out}/rotating-g-480.sweep.json",
          {"base": rot, "sweep": {"protocol.frequency": FREQUENCIES}})

    # Small versions for tests and demos: 200 grains in a 0.2 m box, Verlet at 5e-5 s (cheap),
    # adaptive settling, a test square inside the pile.
    small_grains = [{"count": 90, "sides": 10, "circumradius": 0.009},
                    {"count": 110, "sides": 10, "circumradius": 0.00636}]
    for kind, protocol, height in (("negative-g", negative_g(20, 50), None),
                                   ("rotating-g", rotating_g(1.0, 50), 0.4)):
        s = base(f"small-{kind}", 0.2, height, protocol, seed=11)
        s["grains"] = small_grains
        s["integrator"] = "verlet"
        s["time_step"] = 5e-5
        s["protocol"]["settle"] = "adaptive"
        # No longer limit: these relaxations end at 1.1-1.6 s, within the period (0-1 % of the
        # taps reach it, docs/convergence.md), and tests switch these scenes to fixed settling.
        del s["protocol"]["max_relaxation"]
        s["protocol"]["preparation_time"] = 3.0
        # The paper's relaxation (3 s): with 1.5 s, 25-29 % of the taps ended before the pile
        # was at rest (docs/convergence.md, "Tap statistics against time step"); adaptive
        # settling ends most taps after 1-1.5 s anyway.
        s["measure"]["test_volume"] = {"x": 0.036, "y": 0.036, "size": 0.128}
        s["measure"]["segregation"] = True
        write(f"scenes/small/{kind}.json", s)


if __name__ == "__main__":
    main()
