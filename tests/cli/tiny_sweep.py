#!/usr/bin/env python3
"""The tiny tapping scenes of the cluster tests, written into the current folder.

  tiny_sweep.py SRC NAME TAPS CHECKPOINT_EVERY            sweep.json, point0..2.json
  tiny_sweep.py SRC NAME TAPS CHECKPOINT_EVERY --bad      and badsweep.json (an unknown kind)
  tiny_sweep.py SRC NAME TAPS CHECKPOINT_EVERY --single   scene.json only

30 grains in a 0.1 m box (scenes/small/negative-g.json made smaller), one-second fixed taps;
the sweep is over protocol.pulse_accel = 12, 15, 18 and each point is also written as a scene of
its own, for reference runs with `edwards run`.
"""
import json
import sys

src, name, taps, every = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
flags = sys.argv[5:]
s = json.load(open(src + "/scenes/small/negative-g.json"))
s["name"] = name
s["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
               {"count": 15, "sides": 10, "circumradius": 0.00636}]
s["box"]["width"] = 0.1
s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
s["protocol"].update({"taps": taps, "period": 1.0, "pulse_accel": 15, "settle": "fixed",
                      "preparation_time": 1.0})
s["checkpoint_every"] = every
if "--single" in flags:
    json.dump(s, open("scene.json", "w"))
    sys.exit(0)
values = [12, 15, 18]
json.dump({"base": s, "sweep": {"protocol.pulse_accel": values}}, open("sweep.json", "w"), indent=1)
for i, v in enumerate(values):
    s["protocol"]["pulse_accel"] = v
    json.dump(s, open(f"point{i}.json", "w"))
if "--bad" in flags:
    s["protocol"]["kind"] = "bogus"
    json.dump({"base": s, "sweep": {"protocol.pulse_accel": values}}, open("badsweep.json", "w"))
