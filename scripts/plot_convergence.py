#!/usr/bin/python3
"""Error against wall time from `edwards convergence --csv` files (docs/convergence.md).

usage: scripts/plot_convergence.py OUT.png LABEL:COLUMN:FILE.csv [LABEL:COLUMN:FILE.csv ...]

One panel per file, log-log, one line per integrator; each point is labelled with its time
step; the dashed line is the error of the reference check (twice the reference time step),
below which differences are not resolved. Use /usr/bin/python3 (it has python3-matplotlib).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

AXIS_LABELS = {
    "restitution_error": "restitution error |e - e_ref|",
    "position_rms": "RMS position error / smallest circumradius",
    "position_max": "max position error / smallest circumradius",
    "kinetic_energy_error": "relative kinetic-energy error",
}


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out = argv[1]
    panels = [spec.split(":", 2) for spec in argv[2:]]
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.8), squeeze=False)
    for ax, (label, column, path) in zip(axes[0], panels):
        rows = read_rows(path)
        for integrator, marker in (("gear6", "o"), ("verlet", "s")):
            points = [(float(r["wall_seconds"]), float(r[column]), r["time_step"])
                      for r in rows if r["role"] == "run" and r["integrator"] == integrator
                      and r["status"] == "ok" and r[column] not in ("", "0")]
            if not points:
                continue
            points.sort()
            ax.plot([p[0] for p in points], [p[1] for p in points], marker=marker,
                    label=f"{label} / {integrator}")
            for x, y, dt in points:
                ax.annotate(f"{float(dt):g}", (x, y), textcoords="offset points",
                            xytext=(4, 4), fontsize=7)
        check = [float(r[column]) for r in rows if r["role"] == "check" and r[column]]
        if check:
            ax.axhline(check[0], color="grey", linestyle="--", linewidth=0.8,
                       label="reference check (2 x reference dt)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time of the run (s)")
        ax.set_ylabel(AXIS_LABELS.get(column, column))
        ax.set_title(label)
        ax.grid(True, which="both", linewidth=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main(sys.argv)
