#!/usr/bin/python3
"""The figures of `edwards plot` (docs/plotting.md). Run by the `edwards plot` command, which
passes its own path as --edwards; every number of a figure that the analysis computes comes
from `edwards analyze --json --curves` of that binary, never from a second implementation.

Inputs: --series NAME=PATH (a tap CSV or an `edwards run --out` run file) or, with --server,
--jobs ID,ID; --profiles NAME=PATH (a campaign's segregation/POINT.csv) for the segregation
figure only. Output: DIR/FIGURE.png, DIR/FIGURE.svg and DIR/FIGURE.json (the plotted data).
"""
import argparse
import csv
import json
import math
import os
import sqlite3
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FIGURES = ["phi_tap", "phi_parameter", "densities", "q_v", "beta_phi", "ln_z", "sigma_phi",
           "stress", "segregation", "convergence", "timestep"]
# A paper column: 3.4 in wide; fonts at 8 pt stay readable there. Fixed size (no tight bbox)
# so that the pixel size of each PNG is known: WIDTH x HEIGHT x DPI.
WIDTH, HEIGHT, DPI = 3.4, 2.6, 300
STRESS = ["sxx", "sxy", "syx", "syy"]
PROFILE_COLUMNS = ["taps_done", "time", "height", "small_below", "large_below"]


class PlotError(Exception):
    pass


def style():
    plt.rcParams.update({
        "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "legend.fontsize": 6,
        "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.0,
        "lines.markersize": 3, "errorbar.capsize": 2, "svg.hashsalt": "edwards",
        "axes.formatter.useoffset": False})


def finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


# --- inputs ---------------------------------------------------------------------------------

class Series:
    """One tap series: its rows (tap, phi, stress, segregation), its scene when known."""

    def __init__(self, name, rows, scene=None, csv_path=None):
        self.name, self.rows, self.scene, self.csv_path = name, rows, scene, csv_path
        self.parameter = None  # (label, value)

    def column(self, key, discard=0):
        return [r[key] for r in self.rows[discard:] if finite(r.get(key))]


def number_or_none(text):
    if text is None or text == "":
        return None
    return float(text)


def read_csv_series(name, path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None or "phi" not in reader.fieldnames:
            raise PlotError(f"--series {name}={path}: no 'phi' column in the header")
        rows = []
        for k, r in enumerate(reader, start=1):
            row = {key: number_or_none(v) for key, v in r.items() if key in
                   ("tap", "phi", *STRESS)}
            row["tap"] = int(row["tap"]) if row.get("tap") is not None else k
            rows.append(row)
    return Series(name, rows, csv_path=path)


def read_profiles(name, path):
    """Segregation profiles in a campaign's segregation/POINT.csv columns (docs/campaign.md):
    one configuration per block of rows whose heights start again at 0, so a file may hold
    several configurations of one tap count (several points' last ones)."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != PROFILE_COLUMNS:
            raise PlotError(f"--profiles {name}={path}: the header is not "
                            f"{','.join(PROFILE_COLUMNS)}")
        rows = []
        for k, r in enumerate(reader, start=2):
            try:
                tap, h = int(r["taps_done"]), float(r["height"])
                small, large = int(r["small_below"]), int(r["large_below"])
            except (TypeError, ValueError):
                raise PlotError(f"--profiles {name}={path}: line {k}: not numbers")
            if h == 0.0 or not rows:
                rows.append({"tap": tap, "phi": None,
                             "segregation": {"heights": [], "small_below": [],
                                             "large_below": []}})
            seg = rows[-1]["segregation"]
            seg["heights"].append(h)
            seg["small_below"].append(small)
            seg["large_below"].append(large)
    if not rows:
        raise PlotError(f"--profiles {name}={path}: no profile")
    return Series(name, rows)


def read_run_file(name, path):
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        scene = json.loads(db.execute("SELECT scene FROM run").fetchone()[0])
        rows = []
        for tap, phi, sxx, sxy, syx, syy, seg in db.execute(
                "SELECT tap, phi, sxx, sxy, syx, syy, segregation FROM taps ORDER BY tap"):
            rows.append({"tap": tap, "phi": phi, "sxx": sxx, "sxy": sxy, "syx": syx,
                         "syy": syy, "segregation": json.loads(seg) if seg else None})
    except (sqlite3.Error, TypeError, ValueError) as e:
        raise PlotError(f"--series {name}={path}: not a readable run file ({e})")
    return Series(name, rows, scene=scene)


def run_edwards(args, command, what):
    base = [args.edwards]
    if args.server:
        base += ["--server", args.server]
    p = subprocess.run(base + command, capture_output=True, text=True)
    # analyze exits 1 when the reference cannot be analysed but still prints its JSON.
    if p.returncode != 0 and not (p.returncode == 1 and p.stdout.strip().startswith("{")):
        raise PlotError(f"{what}: {' '.join(command[:2])} failed: {p.stderr.strip()}")
    if p.stderr.strip():
        sys.stderr.write(p.stderr)
    return p.stdout


def job_id(name):
    return name[len("jobs/"):] if name.startswith("jobs/") else name


def read_job(args, job):
    taps = json.loads(run_edwards(args, ["taps", job], f"--jobs {job}")).get("taps", [])
    info = json.loads(run_edwards(args, ["status", job, "--json"], f"--jobs {job}"))
    rows = []
    for t in taps:
        row = {"tap": t.get("tap"), "phi": t.get("phi")}
        for k in STRESS:
            if "stress" in t:
                row[k] = t["stress"].get(k, 0.0)
        if "segregation" in t:
            row["segregation"] = {k: t["segregation"].get(k, [])
                                  for k in ("heights", "small_below", "large_below")}
        rows.append(row)
    scene = json.loads(info["scene_json"]) if info.get("scene_json") else None
    return Series("jobs/" + job_id(job), rows, scene=scene)


def scene_parameter(scene):
    p = (scene or {}).get("protocol", {})
    if p.get("kind") == "negative_g" and "pulse_accel" in p:
        return ("pulse acceleration (m/s²)", float(p["pulse_accel"]))
    if p.get("kind") == "rotating_g":
        if "frequency" in p:
            return ("rotation frequency (Hz)", float(p["frequency"]))
        if "omega" in p:
            return ("rotation frequency (Hz)", float(p["omega"]) / (2 * math.pi))
    return None


def name_and_path(option, spec):
    """OPTION's NAME=PATH, the file existing."""
    name, sep, path = spec.partition("=")
    if not sep or not name or not path:
        raise PlotError(f"{option}: expected NAME=PATH, got '{spec}'")
    if not os.path.exists(path):
        raise PlotError(f"{option} {name}: no file {path}")
    return name, path


def load_series(args, work):
    series = []
    if args.jobs:
        if args.series:
            raise PlotError("give --series or --jobs, not both")
        series = [read_job(args, j) for j in args.jobs]
    for spec in args.series:
        name, path = name_and_path("--series", spec)
        with open(path, "rb") as f:
            is_sqlite = f.read(16) == b"SQLite format 3\x00"
        s = read_run_file(name, path) if is_sqlite else read_csv_series(name, path)
        if s.csv_path is None:  # analyze reads CSVs: write the run file's phi column
            s.csv_path = os.path.join(work, f"series-{len(series)}.csv")
            with open(s.csv_path, "w") as f:
                f.write("tap,phi\n")
                for r in s.rows:
                    f.write(f"{r['tap']},{r['phi']!r}\n")
        series.append(s)
    names = [s.name for s in series]
    if len(set(names)) != len(names):
        raise PlotError("--series: two series have the same name")
    profiles = []
    for spec in args.profiles:
        name, path = name_and_path("--profiles", spec)
        if name in names or name in [q.name for q in profiles]:
            raise PlotError(f"--profiles {name}: the name of another series")
        profiles.append(read_profiles(name, path))
    args.profile_series = profiles
    for spec in args.parameter:
        name, sep, value = spec.partition("=")
        match = [s for s in series if s.name == name or s.name == "jobs/" + name]
        if not sep or not match:
            raise PlotError(f"--parameter: '{spec}' is not NAME=VALUE of a series")
        match[0].parameter = (args.parameter_label, float(value))
    for s in series:
        if s.parameter is None:
            s.parameter = scene_parameter(s.scene)
    return series


def analysis(args, series, reference):
    """The `edwards analyze --json --curves` document, reference `reference`."""
    command = ["analyze", "--json", "--curves", "--discard", str(args.discard),
               "--bootstrap", str(args.bootstrap), "--seed", str(args.seed)]
    if args.jobs:
        ref = [s.name for s in series if job_id(s.name) == job_id(reference)]
        if not ref:
            raise PlotError(f"--reference {reference}: not one of --jobs")
        command += ["--jobs", ",".join(job_id(s.name) for s in series),
                    "--reference", job_id(reference)]
    else:
        if reference not in [s.name for s in series]:
            raise PlotError(f"--reference {reference}: not one of the --series names")
        for s in series:
            command += ["--series", f"{s.name}={s.csv_path}"]
        command += ["--reference", reference]
        if args.grain_area is not None:
            command += ["--grain-area", repr(args.grain_area)]
        elif args.test_area is not None:
            command += ["--test-area", repr(args.test_area)]
        else:
            ref = next(s for s in series if s.name == reference)
            tv = ((ref.scene or {}).get("measure") or {}).get("test_volume")
            if not tv:
                raise PlotError("give --test-area or --grain-area (the reference is not a run "
                                "file whose scene names its test_volume)")
            command += ["--test-area", repr(float(tv["size"]) ** 2)]
    return json.loads(run_edwards(args, command, "analysis"))


def by_name(doc):
    return {s["name"]: s for s in doc.get("series", [])}


# --- figures --------------------------------------------------------------------------------

def new_figure(rows=1, height=HEIGHT):
    fig, axes = plt.subplots(rows, 1, figsize=(WIDTH, height), dpi=DPI, squeeze=False,
                             layout="constrained", sharex=True)
    return fig, [a[0] for a in axes]


def legend_above(ax, ncol=None, title=None):
    """A legend above the axes, so that it hides no data (constrained layout makes room)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.01), ncol=ncol or min(len(labels), 3),
              title=title, title_fontsize=6, frameon=False, borderaxespad=0.2)


def colours(series):
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {s.name: cycle[i % len(cycle)] for i, s in enumerate(series)}


def save(fig, out, name, data, written):
    for ext in ("png", "svg"):
        path = os.path.join(out, f"{name}.{ext}")
        fig.savefig(path, dpi=DPI, metadata={"Date": None} if ext == "svg" else None)
        written.append(path)
    plt.close(fig)
    path = os.path.join(out, f"{name}.json")
    with open(path, "w") as f:
        json.dump(data, f, indent=1, allow_nan=False)
        f.write("\n")
    written.append(path)


def fig_phi_tap(ctx):
    fig, (ax,) = new_figure()
    data = {"series": []}
    for s in ctx.series:
        taps = [r["tap"] for r in s.rows if finite(r.get("phi"))]
        phi = s.column("phi")
        ax.plot(taps, phi, color=ctx.colour[s.name], label=s.name, linewidth=0.6)
        data["series"].append({"name": s.name, "tap": taps, "phi": phi})
    if ctx.args.discard:
        ax.axvspan(0, ctx.args.discard + 0.5, color="grey", alpha=0.15, linewidth=0,
                   label=f"first {ctx.args.discard} taps: discarded")
    data["discarded"] = ctx.args.discard
    ax.set_xlabel("tap")
    ax.set_ylabel(r"volume fraction $\varphi$")
    legend_above(ax, ncol=3)
    return fig, data


def interval(s, key):
    """The autocorrelation-corrected 95 % interval when there is one, else the textbook one."""
    for k in (key + "_ci95_autocorr", key + "_ci95"):
        ci = s.get(k)
        if ci and all(finite(x) for x in ci):
            return k, ci
    return None, None


PROTOCOL_NAMES = {"pulse acceleration (m/s²)": "negative g",
                  "rotation frequency (Hz)": "rotating g"}


def fig_phi_parameter(ctx):
    points = []
    for s in ctx.series:
        a = ctx.primary.get(s.name)
        if s.parameter is None or not a or not finite(a.get("phi_mean")):
            continue
        points.append((s, a))
    if not points:
        raise PlotError("no series has a tap parameter (scene protocol or --parameter)")
    # One column per kind of parameter (both protocols: m/s² and Hz do not share an axis).
    labels = sorted({s.parameter[0] for s, _ in points})
    fig, grid = plt.subplots(2, len(labels), figsize=(WIDTH * (1 if len(labels) == 1 else 2.06),
                                                      HEIGHT * 1.5), dpi=DPI, squeeze=False,
                             layout="constrained", sharex="col", sharey="row")
    data = {"series": []}
    for col, (label, marker) in enumerate(zip(labels, "osd^v")):
        group = sorted([(s, a) for s, a in points if s.parameter[0] == label],
                       key=lambda p: p[0].parameter[1])
        x = [s.parameter[1] for s, _ in group]
        for row, key in enumerate(("phi_mean", "phi_std")):
            y, lo, hi = [], [], []
            for s, a in group:
                _, ci = interval(a, key)
                y.append(a[key])
                lo.append(a[key] - ci[0] if ci else 0.0)
                hi.append(ci[1] - a[key] if ci else 0.0)
            grid[row][col].errorbar(x, y, yerr=[lo, hi], marker=marker, linestyle="-",
                                    label=PROTOCOL_NAMES.get(label, "series"))
        grid[1][col].set_xlabel(label)
        legend_above(grid[0][col], title="95 % CI, corrected for autocorrelation")
        for s, a in group:
            kind, ci = interval(a, "phi_mean")
            skind, sci = interval(a, "phi_std")
            data["series"].append({"name": s.name, "parameter_label": label,
                                   "parameter": s.parameter[1], "phi_mean": a["phi_mean"],
                                   kind or "phi_mean_ci95": ci, "phi_std": a["phi_std"],
                                   skind or "phi_std_ci95": sci})
    grid[0][0].set_ylabel(r"mean volume fraction $\bar\varphi$")
    grid[1][0].set_ylabel(r"fluctuation $\sigma_\varphi$")
    return fig, data


def fig_densities(ctx):
    fig, (ax,) = new_figure()
    data = {"series": [], "discarded": ctx.args.discard}
    for s in ctx.series:
        a = ctx.primary.get(s.name) or {}
        d = a.get("density")
        phi = s.column("phi", ctx.args.discard)
        if not d or not phi:
            continue
        counts, edges = np.histogram(phi, bins="auto", density=True)
        c = ctx.colour[s.name]
        ax.stairs(counts, edges, color=c, alpha=0.5, linewidth=0.6)
        ax.plot(d["phi"], d["pdf"], color=c, linewidth=1.2, label=s.name)
        data["series"].append({"name": s.name, "density": d,
                               "histogram": {"edges": edges.tolist(),
                                             "density": counts.tolist()}})
    if not data["series"]:
        raise PlotError("no series has a density (every series failed the analysis)")
    ax.set_xlabel(r"volume fraction $\varphi$")
    ax.set_ylabel(r"probability density $P(\varphi)$")
    legend_above(ax, ncol=4, title="histogram (thin) and kernel density estimate (thick)")
    return fig, data


def fig_q_v(ctx):
    refs = ctx.references
    fig, axes = new_figure(len(refs), HEIGHT * (0.5 + 0.6 * len(refs)))
    data = {"references": []}
    for ax, ref in zip(axes, refs):
        doc = ctx.docs[ref]
        entry = {"reference": doc.get("reference"), "grain_area": doc.get("grain_area"),
                 "series": []}
        for s in ctx.series:
            a = by_name(doc).get(s.name) or {}
            q, fit = a.get("q_curve"), a.get("overlap")
            if not q or not fit or not q["v"]:
                continue
            c = ctx.colour[s.name]
            ax.plot(q["v"], q["q"], color=c, linewidth=2.0, alpha=0.4)
            lo, hi = fit["v_range"]
            v = [lo, hi]
            err = fit.get("slope_stderr")
            beta = f"{-fit['slope']:.3g}" + (f" ± {err:.2g}" if finite(err) else "")
            ax.plot(v, [fit["intercept"] + fit["slope"] * x for x in v], color=c,
                    linestyle="--", marker="|", markersize=6,
                    label=f"{s.name}: " + r"$\beta_\mathrm{rel}$" + f" = {beta} m⁻²")
            entry["series"].append({"name": s.name, "q_curve": q, "overlap": {
                k: fit[k] for k in ("slope", "slope_stderr", "intercept", "intercept_stderr",
                                    "v_range")}})
        ax.set_ylabel(r"$Q = \ln(P/P_\mathrm{ref})$")
        ax.set_title(f"reference {doc.get('reference')}", loc="right", pad=2)
        if entry["series"]:
            ax.legend(loc="best", title="Q (thick); fit over the 5 % range (dashed, |: its ends)",
                      title_fontsize=5.5)
        else:
            ax.text(0.5, 0.5, "no series overlaps this reference", ha="center",
                    transform=ax.transAxes)
        data["references"].append(entry)
    if not any(r["series"] for r in data["references"]):
        plt.close(fig)
        raise PlotError("no series overlaps the reference(s)")
    axes[-1].set_xlabel(r"test-square volume $V = V_g/\varphi$ (m²)")
    return fig, data


def quadron_points(ctx):
    q = ctx.doc.get("ideal_quadron")
    if not q:
        raise PlotError("no ideal-quadron fit: " +
                        str(ctx.doc.get("ideal_quadron_error", "too few series overlap")))
    if "curve" not in q:
        raise PlotError("the analysis has no ideal_quadron.curve: this edwards binary is older "
                        "than its plotting script")
    pts = [a for a in ctx.doc["series"] if finite(a.get("beta"))]
    return q, pts


def quadron_data(q):
    return {k: q.get(k) for k in ("nz_over_vg", "nz_over_vg_stderr", "beta0", "beta0_stderr",
                                  "phi_rlp", "phi_rcp", "curve")}


def fig_beta_phi(ctx):
    q, pts = quadron_points(ctx)
    fig, (ax,) = new_figure()
    curve = q["curve"]
    ax.plot(curve["phi_mean"], curve["beta"], color="black", linewidth=0.8,
            label=r"ideal quadron, $N\bar z/V_g$ = " + f"{q['nz_over_vg']:.4g} m⁻²")
    data = {"ideal_quadron": quadron_data(q), "series": []}
    for a in pts:
        _, ci = interval(a, "phi_mean")
        xerr = [[a["phi_mean"] - ci[0]], [ci[1] - a["phi_mean"]]] if ci else None
        err = a.get("beta_rel_stderr") if a["name"] != ctx.doc["reference"] else 0.0
        ax.errorbar([a["phi_mean"]], [a["beta"]], xerr=xerr, yerr=[err or 0.0], marker="o",
                    color=ctx.colour.get(a["name"]), linestyle="none", label=a["name"])
        data["series"].append({k: a.get(k) for k in ("name", "phi_mean", "beta", "beta_rel",
                                                     "beta_rel_stderr")})
    ax.set_xlabel(r"mean volume fraction $\bar\varphi$")
    ax.set_ylabel(r"$\beta = \beta_\mathrm{rel} + \beta_0$ (m⁻²)")
    legend_above(ax)
    return fig, data


def fig_ln_z(ctx):
    q, pts = quadron_points(ctx)
    fig, (ax,) = new_figure()
    data = {"ideal_quadron": quadron_data(q), "series": []}
    values = []
    for a in pts:
        if not finite(a.get("ln_z_rel")) or not finite(a.get("ln_z_rel_predicted")):
            continue
        err = a.get("ln_z_rel_stderr") or 0.0
        ax.errorbar([a["ln_z_rel_predicted"]], [a["ln_z_rel"]], yerr=[err], marker="o",
                    linestyle="none", color=ctx.colour.get(a["name"]), label=a["name"])
        values += [a["ln_z_rel"], a["ln_z_rel_predicted"]]
        data["series"].append({k: a.get(k) for k in ("name", "ln_z_rel", "ln_z_rel_stderr",
                                                     "ln_z_rel_predicted")})
    if values:
        lo, hi = min(values), max(values)
        pad = 0.1 * (hi - lo or 1.0)
        ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], color="grey", linestyle=":",
                linewidth=0.8, label="measured = predicted")
    ax.set_xlabel(r"$\ln Z_\mathrm{rel}$ predicted (ideal quadron)")
    ax.set_ylabel(r"$\ln Z_\mathrm{rel}$ measured ($-$intercept of Q)")
    legend_above(ax)
    return fig, data


def fig_sigma_phi(ctx):
    q, pts = quadron_points(ctx)
    fig, (ax,) = new_figure()
    ax.plot(q["curve"]["phi_mean"], q["curve"]["phi_std"], color="black", linewidth=0.8,
            label="ideal quadron, predicted")
    data = {"ideal_quadron": quadron_data(q), "series": []}
    for a in pts:
        _, ci = interval(a, "phi_std")
        yerr = [[a["phi_std"] - ci[0]], [ci[1] - a["phi_std"]]] if ci else None
        ax.errorbar([a["phi_mean"]], [a["phi_std"]], yerr=yerr, marker="o", linestyle="none",
                    color=ctx.colour.get(a["name"]), label=a["name"])
        data["series"].append({k: a.get(k) for k in ("name", "phi_mean", "phi_std",
                                                     "phi_std_predicted")})
    ax.set_xlabel(r"mean volume fraction $\bar\varphi$")
    ax.set_ylabel(r"fluctuation $\sigma_\varphi$")
    legend_above(ax)
    return fig, data


def fig_stress(ctx):
    # The analysis has no stress statistics: the mean over the analysed taps and its plain
    # standard error are the figure's own (and its data file says so).
    fig, axes = new_figure(2, HEIGHT * 1.5)
    data = {"series": [], "discarded": ctx.args.discard,
            "note": "mean over the analysed taps; stderr: standard deviation / sqrt(taps)"}
    found = False
    for k, marker in zip(STRESS, "os^v"):
        ax = axes[0] if k in ("sxx", "syy") else axes[1]
        xs, ys, es = [], [], []
        for s in ctx.series:
            a = ctx.primary.get(s.name) or {}
            values = s.column(k, ctx.args.discard)
            if not values or not finite(a.get("phi_mean")):
                continue
            xs.append(a["phi_mean"])
            ys.append(float(np.mean(values)))
            es.append(float(np.std(values, ddof=1) / math.sqrt(len(values)))
                      if len(values) > 1 else 0.0)
            data["series"].append({"name": s.name, "component": k, "phi_mean": a["phi_mean"],
                                   "mean": ys[-1], "stderr": es[-1], "taps": len(values)})
        if xs:
            found = True
            order = np.argsort(xs)
            # Points only: series of different protocols have no order between them.
            ax.errorbar(np.array(xs)[order], np.array(ys)[order], yerr=np.array(es)[order],
                        marker=marker, linestyle="none", label=rf"$\sigma_{{{k[1:]}}}$")
    if not found:
        raise PlotError("no series has stress columns (measure.stress)")
    axes[0].set_ylabel("normal stress S (N·m)")  # extensive: Σ (s − x) f
    axes[1].set_ylabel("shear stress S (N·m)")
    axes[1].set_xlabel(r"mean volume fraction $\bar\varphi$")
    for ax in axes:
        ax.legend(loc="best", title="test square, mean ± s.e.", title_fontsize=6)
    return fig, data


def fig_segregation(ctx):
    fig = plt.figure(figsize=(WIDTH, HEIGHT * 1.8), dpi=DPI, layout="constrained")
    # The legend gets its own row over both panels (long names would squeeze one panel).
    axes = fig.subplot_mosaic([["key", "key"], ["below", "diff"]], height_ratios=[1, 4],
                              width_ratios=[3, 2])
    ax, diff, key = axes["below"], axes["diff"], axes["key"]
    diff.sharey(ax)
    key.axis("off")
    data = {"series": [], "discarded": ctx.args.discard}
    profile_series = getattr(ctx.args, "profile_series", [])
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, s in enumerate(ctx.series + profile_series):
        # A profile file's configurations are drawn as given (select them when writing it).
        first = 0 if s in profile_series else ctx.args.discard
        profiles = [r["segregation"] for r in s.rows[first:] if r.get("segregation")
                    and r["segregation"].get("heights")]
        if not profiles:
            continue
        # Heights are multiples of one step; a taller pile has more of them. Counts are
        # cumulative, so a shorter profile continues with its total.
        heights = max((p["heights"] for p in profiles), key=len)
        n = len(heights)

        def fraction(key):
            return np.mean([[c / max(p[key][-1], 1) for c in
                             p[key] + [p[key][-1]] * (n - len(p[key]))] for p in profiles],
                           axis=0).tolist()

        small, large = fraction("small_below"), fraction("large_below")
        c = ctx.colour[s.name] if s.name in getattr(ctx, "colour", {}) else \
            palette[k % len(palette)]
        ax.plot(small, heights, color=c, label=s.name)
        ax.plot(large, heights, color=c, linestyle="--")
        # Where the two differ the pile is segregated: zero everywhere for a mixed pile.
        difference = [a - b for a, b in zip(small, large)]
        diff.plot(difference, heights, color=c)
        data["series"].append({"name": s.name, "taps": len(profiles), "heights": heights,
                               "small_fraction_below": small, "large_fraction_below": large,
                               "small_minus_large": difference})
    if not data["series"]:
        raise PlotError("no series has a segregation profile (measure.segregation, run files "
                        "or jobs, or --profiles)")
    diff.axvline(0.0, color="0.6", linewidth=0.6)
    ax.set_xlabel("fraction of the size class\nbelow the height")
    diff.set_xlabel("small − large")
    ax.set_ylabel("height above the floor (m)")
    handles, labels = ax.get_legend_handles_labels()
    key.legend(handles, labels, loc="center", ncol=2 if len(labels) > 3 else 1, frameon=False,
               title="grains below each height (solid: small, dashed: large),\nmean over "
               "configurations", title_fontsize=6)
    diff.tick_params(labelleft=False)
    return fig, data


CONVERGENCE_COLUMNS = {"restitution_error": "restitution error |e − e_ref|",
                       "position_rms": "RMS position error / smallest radius",
                       "kinetic_energy_error": "relative kinetic-energy error"}


def fig_convergence(ctx):
    if not ctx.args.convergence:
        raise PlotError("no --convergence CSV given")
    fig, (ax,) = new_figure()
    data = {"files": []}
    for path in ctx.args.convergence:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        column = next((c for c in CONVERGENCE_COLUMNS if rows and c in rows[0]
                       and any(r[c] not in ("", "0") for r in rows if r["role"] == "run")), None)
        if column is None:
            raise PlotError(f"--convergence {path}: not an `edwards convergence --csv` table")
        entry = {"path": path, "column": column, "integrators": {}}
        for integrator, marker in (("gear6", "o"), ("verlet", "s")):
            pts = sorted((float(r["time_step"]), float(r[column])) for r in rows
                         if r["role"] == "run" and r["integrator"] == integrator and
                         r["status"] == "ok" and r[column] not in ("", "0"))
            if pts:
                what = "" if len(ctx.args.convergence) == 1 else f" ({column})"
                ax.plot(*zip(*pts), marker=marker,
                        label=f"{os.path.basename(path)}: {integrator}{what}")
                entry["integrators"][integrator] = {"time_step": [p[0] for p in pts],
                                                    column: [p[1] for p in pts]}
        data["files"].append(entry)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("time step Δt (s)")
    ax.set_ylabel(CONVERGENCE_COLUMNS[data["files"][0]["column"]] if len(data["files"]) == 1
                  else "error against the reference run")
    ax.legend(loc="best")
    return fig, data


def fig_timestep(ctx):
    if not ctx.args.timestep:
        raise PlotError("no --timestep JSON given (scripts/timestep_study.py report > FILE)")
    with open(ctx.args.timestep) as f:
        rows = json.load(f)
    try:
        for r in rows:  # setting "gear6-1e-05": integrator and time step
            integrator, _, dt = r["setting"].partition("-")
            r["integrator"], r["time_step"] = integrator, float(dt)
    except (KeyError, TypeError, ValueError, AttributeError):
        raise PlotError(f"--timestep {ctx.args.timestep}: not the JSON of "
                        "scripts/timestep_study.py report")
    fig, axes = new_figure(2, HEIGHT * 1.6)
    groups = sorted({r["intensity"] for r in rows})
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, intensity in enumerate(groups):
        for integrator, marker, ls in (("gear6", "o", "-"), ("verlet", "s", "--")):
            sel = sorted([r for r in rows if r["intensity"] == intensity and
                          r["integrator"] == integrator], key=lambda r: r["time_step"])
            if not sel:
                continue
            for ax, key in zip(axes, ("phi_mean", "phi_std")):
                ax.errorbar([r["time_step"] for r in sel], [r[key] for r in sel],
                            yerr=[[r[key] - r[key + "_ci95"][0] for r in sel],
                                  [r[key + "_ci95"][1] - r[key] for r in sel]],
                            marker=marker, linestyle=ls, color=cycle[k % len(cycle)],
                            label=f"{intensity}, {integrator}")
    axes[0].set_xscale("log")
    axes[0].set_ylabel(r"mean volume fraction $\bar\varphi$")
    axes[1].set_ylabel(r"fluctuation $\sigma_\varphi$")
    axes[1].set_xlabel(r"time step $\Delta t$ (s)")
    legend_above(axes[0], ncol=2, title="95 % CI (textbook)")
    return fig, {"rows": rows}


DRAW = {"phi_tap": fig_phi_tap, "phi_parameter": fig_phi_parameter,
        "densities": fig_densities, "q_v": fig_q_v, "beta_phi": fig_beta_phi,
        "ln_z": fig_ln_z, "sigma_phi": fig_sigma_phi, "stress": fig_stress,
        "segregation": fig_segregation, "convergence": fig_convergence,
        "timestep": fig_timestep}
NEEDS_SERIES = set(FIGURES) - {"convergence", "timestep"}
NEEDS_ANALYSIS = NEEDS_SERIES - {"phi_tap", "segregation"}


class Context:
    pass


def parse(argv):
    p = argparse.ArgumentParser(prog="edwards plot", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    # Set by `edwards plot` to its own path; not an option for users.
    p.add_argument("--edwards", required=True, help=argparse.SUPPRESS)
    p.add_argument("--server", help="edwardsd's gRPC address (with --jobs)")
    p.add_argument("--series", action="append", default=[], metavar="NAME=PATH",
                   help="a tap CSV or an `edwards run --out` run file")
    p.add_argument("--jobs", type=lambda s: [x for x in s.split(",") if x], default=[],
                   metavar="ID,ID", help="jobs of --server")
    p.add_argument("--profiles", action="append", default=[], metavar="NAME=PATH",
                   help="segregation profiles (a campaign's segregation/POINT.csv): the "
                        "segregation figure only")
    p.add_argument("--reference", help="the reference series (default: the first)")
    p.add_argument("--references", type=lambda s: [x for x in s.split(",") if x], default=[],
                   metavar="NAME,NAME", help="further references for the Q-V figure")
    p.add_argument("--test-area", type=float, help="A_t (m²), as for edwards analyze")
    p.add_argument("--grain-area", type=float, help="V_g (m²), as for edwards analyze")
    p.add_argument("--discard", type=int, default=0, help="drop each series' first N taps")
    p.add_argument("--bootstrap", type=int, default=200, help="as for edwards analyze")
    p.add_argument("--seed", type=int, default=1, help="as for edwards analyze")
    p.add_argument("--parameter", action="append", default=[], metavar="NAME=VALUE",
                   help="tap parameter of a series (default: from its scene)")
    p.add_argument("--parameter-label", default="tap parameter",
                   help="axis label of --parameter values, with units")
    p.add_argument("--convergence", action="append", default=[], metavar="CSV",
                   help="an `edwards convergence --csv` table")
    p.add_argument("--timestep", metavar="JSON",
                   help="`scripts/timestep_study.py report --json` output")
    p.add_argument("--figures", type=lambda s: [x for x in s.split(",") if x], default=[],
                   metavar="NAME,NAME", help="which figures: " + ", ".join(FIGURES))
    p.add_argument("--out", metavar="DIR", help="folder for the figures")
    p.add_argument("--all", metavar="DIR",
                   help="every figure the inputs allow, into DIR (a missing input skips a "
                        "figure, with a note)")
    a = p.parse_args(argv)
    if a.all and (a.out or a.figures):
        p.error("--all DIR draws every figure: give neither --out nor --figures with it")
    if not a.all and not (a.out and a.figures):
        p.error("give --all DIR, or --figures NAME,... and --out DIR")
    for f in a.figures:
        if f not in DRAW:
            p.error(f"--figures: unknown figure '{f}' (one of {', '.join(FIGURES)})")
    if a.jobs and not a.server:
        p.error("--jobs needs --server ADDR")
    if a.discard < 0:
        p.error("--discard: must be >= 0")
    return a


def main(argv):
    args = parse(argv)
    out = args.all or args.out
    wanted = FIGURES if args.all else args.figures
    os.makedirs(out, exist_ok=True)
    style()
    ctx = Context()
    ctx.args = args
    written, skipped, analysis_error = [], [], None
    with tempfile.TemporaryDirectory(prefix="edwards-plot-") as work:
        ctx.series = load_series(args, work)
        only_profiles = {"segregation"} if args.profile_series else set()
        if not ctx.series and any(f in NEEDS_SERIES - only_profiles for f in args.figures):
            raise PlotError("no series: give --series NAME=PATH or --server ADDR --jobs ID,ID")
        if ctx.series:
            ctx.colour = colours(ctx.series)
            ref = args.reference or ctx.series[0].name
            if args.jobs:
                ref = "jobs/" + job_id(ref)
            ctx.references = [ref] + [("jobs/" + job_id(r)) if args.jobs else r
                                      for r in args.references]
            ctx.docs = {ref: {"series": []}}
            if any(f in NEEDS_ANALYSIS for f in wanted):
                try:
                    ctx.docs = {r: analysis(args, ctx.series, r) for r in ctx.references}
                    if "error" in ctx.docs[ref]:
                        raise PlotError("the analysis failed: " + ctx.docs[ref]["error"])
                except PlotError as e:
                    if not args.all:
                        raise
                    analysis_error = str(e)  # --all: the figures of the taps alone still
            ctx.doc = ctx.docs[ref]
            ctx.primary = by_name(ctx.doc)
        for name in wanted:
            if name in NEEDS_SERIES - only_profiles and not ctx.series:
                skipped.append((name, "no series given"))
                continue
            if name in NEEDS_ANALYSIS and analysis_error:
                skipped.append((name, analysis_error))
                continue
            try:
                fig, data = DRAW[name](ctx)
            except PlotError as e:
                plt.close("all")
                if not args.all:
                    raise PlotError(f"figure {name}: {e}")
                skipped.append((name, str(e)))
                continue
            data["figure"] = name
            save(fig, out, name, data, written)
    for path in written:
        print(path)
    reasons = {}  # one line per reason: a failed analysis skips most figures at once
    for name, why in skipped:
        reasons.setdefault(why, []).append(name)
    for why, names in reasons.items():
        print(f"edwards plot: skipped {', '.join(names)}: {why}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except PlotError as e:
        print(f"edwards plot: {e}", file=sys.stderr)
        sys.exit(2)
