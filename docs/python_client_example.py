#!/usr/bin/python3
"""A notebook-style session with the Python client (docs/python-client.md): submit two jobs,
wait for them, and plot their φ densities from the server's analysis.

    scripts/setup                                  # Debian packages, build
    build/bin/edwardsd --db /tmp/e.sqlite --grpc 127.0.0.1:50051 &
    PYTHONPATH=client/python python3 docs/python_client_example.py

Environment: EDWARDS_SERVER (default 127.0.0.1:50051), EDWARDS_TOKEN, EDWARDS_EXAMPLE_TAPS
(default 80), EDWARDS_EXAMPLE_SCENE (default scenes/small/negative-g.json),
EDWARDS_EXAMPLE_OUT (default the current folder). The test python_client
runs this file against a real edwardsd.
"""
import json
import os

import matplotlib

matplotlib.use("Agg")  # in Jupyter, leave this out and the figure shows inline
import matplotlib.pyplot as plt  # noqa: E402

from edwards_client import Client, State  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
server = os.environ.get("EDWARDS_SERVER", "127.0.0.1:50051")
taps = int(os.environ.get("EDWARDS_EXAMPLE_TAPS", "80"))
out = os.environ.get("EDWARDS_EXAMPLE_OUT", ".")

# In a notebook cell: one client for the session.
client = Client(server)  # token: $EDWARDS_TOKEN, or Client(server, token="...")

# Two negative-g scenes, 12 and 15 m/s² pulses: the demo's 200-grain box by default.
with open(os.environ.get("EDWARDS_EXAMPLE_SCENE") or
          os.path.join(HERE, "..", "scenes", "small", "negative-g.json")) as f:
    scene = json.load(f)
scene["protocol"]["taps"] = taps
jobs = client.submit_sweep(scene, {"protocol.pulse_accel": [12.0, 15.0]},
                           labels={"example": "densities"})
print("submitted", [j.name for j in jobs])

# Follow both to their end (watch() yields a progress message per tap).
for job in jobs:
    for p in client.watch(job):
        pass
    print(job.name, State.Name(client.job(job).state), f"{p.taps_done} taps")

# The taps as a DataFrame; the analysis as the `edwards analyze --json --curves` document.
frame = client.taps(jobs[0])
print(frame[["tap", "phi"]].describe().loc[["count", "mean", "std"]])
analysis = client.analysis(jobs, reference=jobs[0], discard=5, curves=True)

fig, ax = plt.subplots(figsize=(3.4, 2.6), dpi=200, layout="constrained")
for s, job in zip(analysis["series"], jobs):
    accel = json.loads(job.scene_json)["protocol"]["pulse_accel"]
    ax.plot(s["density"]["phi"], s["density"]["pdf"],
            label=f"{accel:g} m/s²: φ̄ = {s['phi_mean']:.4f}")
ax.set_xlabel("volume fraction φ")
ax.set_ylabel("probability density P(φ)")
ax.legend(title="pulse acceleration", fontsize=6, title_fontsize=6)
os.makedirs(out, exist_ok=True)
path = os.path.join(out, "densities.png")
fig.savefig(path)
print("wrote", path)
client.close()
