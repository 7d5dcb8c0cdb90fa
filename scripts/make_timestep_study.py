#!/usr/bin/env python3
"""Writes the scenes of the tap-statistics-against-time-step study (docs/convergence.md,
"Tap statistics against time step") into data/timestep-study/scenes/.

The small 200-decagon scenes of scenes/small at the paper's relaxation (period 3 s for
negative g, 3 s rest after each turn for rotating g; adaptive settling), two intensities of
each protocol, each run with five (integrator, time step) settings. gear6 at 5e-6 s is the
reference. Every setting of one intensity has the same seed, so the grains start from the
same placement. Run from the repository root: scripts/make_timestep_study.py
"""
import copy
import json
import os

TAPS = 210  # the first 10 are discarded by the analysis
SETTINGS = [("gear6", 5e-6), ("gear6", 1e-5), ("verlet", 5e-5), ("verlet", 2.5e-5),
            ("verlet", 1e-5)]
# Order of the work: the candidates first, then the reference, then the rest.
PRIORITY = {("verlet", 5e-5): 50, ("gear6", 1e-5): 40, ("gear6", 5e-6): 30,
            ("verlet", 2.5e-5): 20, ("verlet", 1e-5): 10}


def small(name):
    with open(f"scenes/small/{name}.json") as f:
        return json.load(f)


def intensities():
    neg = small("negative-g")
    neg["protocol"]["period"] = 3.0
    rot = small("rotating-g")
    rot["protocol"]["rest"] = 3.0
    for pulse in (10, 20):
        s = copy.deepcopy(neg)
        s["protocol"]["pulse_accel"] = pulse
        yield f"negative-g-a{pulse}", s
    for f in (0.5, 1.5):
        s = copy.deepcopy(rot)
        s["protocol"]["frequency"] = f
        yield f"rotating-g-f{f:g}".replace(".", "p"), s


def main():
    out = "data/timestep-study/scenes"
    os.makedirs(out, exist_ok=True)
    plan = []
    for name, scene in intensities():
        for integrator, dt in SETTINGS:
            s = copy.deepcopy(scene)
            tag = f"{name}-{integrator}-{dt:g}"
            s["name"] = tag
            s["integrator"] = integrator
            s["time_step"] = dt
            s["protocol"]["taps"] = TAPS
            s["protocol"]["settle"] = "adaptive"
            with open(f"{out}/{tag}.json", "w") as f:
                json.dump(s, f, indent=2)
                f.write("\n")
            plan.append({"scene": f"scenes/{tag}.json", "intensity": name,
                         "integrator": integrator, "time_step": dt,
                         "priority": PRIORITY[(integrator, dt)]})
    # The campaign file (docs/campaign.md): scripts/campaign run data/timestep-study ...
    campaign = {"name": "timestep-study", "workers": 1,
                "points": [{"scene": p["scene"], "priority": p["priority"]} for p in plan]}
    with open("data/timestep-study/campaign.json", "w") as f:
        json.dump(campaign, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
