"""`edwards plot` as a user runs it: every figure from fixed small inputs (tests/plot/data: four
synthetic tap CSVs with stress columns, a convergence table, a time-step report; a short run
file with stress and segregation; two jobs of a real edwardsd), each a PNG and an SVG of the
expected size, and each data file equal to `edwards analyze --json --curves` of the same
inputs. Args: BIN_DIR SOURCE_DIR [OUT_DIR: keep the figures there]"""
import csv
import json
import os
import re
import shutil
import signal
import sqlite3
import struct
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

BIN, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
KEEP = os.path.abspath(sys.argv[3]) if len(sys.argv) > 3 else None
EDWARDS = os.path.join(BIN, "edwards")
DATA = os.path.join(SOURCE, "tests", "plot", "data")
SERIES = [f"s{i}" for i in range(1, 5)]
TEST_AREA, DISCARD = "0.0025", "10"
# Figure sizes in pixels (3.4 in wide at 300 dpi; heights per figure) and in SVG points.
W, H = 1020, 780


def expected_height(name, references=2):
    return {"phi_parameter": 1170, "stress": 1170, "timestep": 1248, "segregation": 1404,
            "q_v": round(2.6 * (0.5 + 0.6 * references) * 300)}.get(name, H)


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise AssertionError(f"{path}: not a PNG")
    return struct.unpack(">II", head[16:24])


def svg_size(path):
    root = ET.parse(path).getroot()
    if not root.tag.endswith("svg"):
        raise AssertionError(f"{path}: not an SVG")
    return tuple(float(root.get(k).removesuffix("pt")) for k in ("width", "height"))


def run(*args, check=True, **kw):
    p = subprocess.run(list(args), capture_output=True, text=True, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"{args[:3]} exited {p.returncode}: {p.stderr}")
    return p


def close(a, b, path="$"):
    """Equal as the analysis printed them; floats written back by Python's json round-trip."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) <= set(b), f"{path}: {a!r} vs {b!r}"
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


class PlotTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="edwards-plot-test-")
        cls.out = KEEP or os.path.join(cls.work, "figures")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work)

    def check_figure(self, out, name, references=2):
        width, height = png_size(os.path.join(out, name + ".png"))
        self.assertEqual((width, height), (W, expected_height(name, references)), name)
        w, h = svg_size(os.path.join(out, name + ".svg"))
        self.assertAlmostEqual(w, width / 300 * 72, places=3)
        self.assertAlmostEqual(h, height / 300 * 72, places=3)
        with open(os.path.join(out, name + ".json")) as f:
            data = json.load(f)  # json.load refuses NaN only when asked: check the text too
        with open(os.path.join(out, name + ".json")) as f:
            self.assertNotRegex(f.read(), r"\bNaN\b|Infinity")
        self.assertEqual(data["figure"], name)
        return data

    def analysis(self, reference):
        args = [EDWARDS, "analyze", "--json", "--curves", "--discard", DISCARD, "--test-area",
                TEST_AREA, "--reference", reference]
        for i, s in enumerate(SERIES, start=1):
            args += ["--series", f"{s}={os.path.join(DATA, f'series{i}.csv')}"]
        return json.loads(run(*args).stdout)

    def test_all_from_csv(self):
        out = os.path.join(self.out, "csv")
        args = [EDWARDS, "plot", "--reference", "s1", "--references", "s3", "--test-area",
                TEST_AREA, "--discard", DISCARD, "--parameter-label",
                "pulse acceleration (m/s²)",
                "--convergence", os.path.join(DATA, "convergence-drop.csv"),
                "--timestep", os.path.join(DATA, "timestep.json"), "--all", out]
        for i, s in enumerate(SERIES, start=1):
            args += ["--series", f"{s}={os.path.join(DATA, f'series{i}.csv')}",
                     "--parameter", f"{s}={4 + 2 * i}"]
        p = run(*args)
        listed = p.stdout.split()
        expected = ["phi_tap", "phi_parameter", "densities", "q_v", "beta_phi", "ln_z",
                    "sigma_phi", "stress", "convergence", "timestep"]
        for name in expected:
            for ext in ("png", "svg", "json"):
                self.assertIn(os.path.join(out, f"{name}.{ext}"), listed)
        self.assertIn("skipped segregation", p.stderr)  # CSVs have no profile
        figures = {n: self.check_figure(out, n) for n in expected}
        a1, a3 = self.analysis("s1"), self.analysis("s3")
        by1 = {s["name"]: s for s in a1["series"]}

        # phi against tap: the CSV's column.
        for s, d in zip(SERIES, figures["phi_tap"]["series"]):
            with open(os.path.join(DATA, f"series{SERIES.index(s) + 1}.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(d["phi"], [float(r["phi"]) for r in rows])
            self.assertEqual(d["tap"], [int(r["tap"]) for r in rows])
        # Means, fluctuations and their intervals, densities: the analysis's.
        for d in figures["phi_parameter"]["series"]:
            a = by1[d["name"]]
            self.assertEqual(d["parameter"], 4 + 2 * int(d["name"][1:]))
            for k in ("phi_mean", "phi_std", "phi_mean_ci95_autocorr", "phi_std_ci95_autocorr"):
                close(d[k], a[k])
        for d in figures["densities"]["series"]:
            close(d["density"], by1[d["name"]]["density"])
            self.assertAlmostEqual(sum(
                (e1 - e0) * p for e0, e1, p in zip(d["histogram"]["edges"],
                                                   d["histogram"]["edges"][1:],
                                                   d["histogram"]["density"])), 1.0)
        # Q against V for both references.
        refs = figures["q_v"]["references"]
        self.assertEqual([r["reference"] for r in refs], ["s1", "s3"])
        for r, a in zip(refs, (a1, a3)):
            by = {s["name"]: s for s in a["series"]}
            self.assertEqual(len(r["series"]), 3)
            for d in r["series"]:
                close(d["q_curve"], by[d["name"]]["q_curve"])
                close(d["overlap"], by[d["name"]]["overlap"])
        # The ideal-quadron figures: points and curve.
        q = a1["ideal_quadron"]
        self.assertEqual(len(q["curve"]["beta"]), 100)
        for name, keys in (("beta_phi", ("phi_mean", "beta", "beta_rel", "beta_rel_stderr")),
                           ("ln_z", ("ln_z_rel", "ln_z_rel_stderr", "ln_z_rel_predicted")),
                           ("sigma_phi", ("phi_mean", "phi_std", "phi_std_predicted"))):
            d = figures[name]
            close(d["ideal_quadron"], {k: q[k] for k in d["ideal_quadron"]})
            close(d["ideal_quadron"]["curve"], q["curve"])
            self.assertEqual(len(d["series"]), 4, name)  # the reference too: ln Z_rel = 0
            for s in d["series"]:
                close({k: s[k] for k in keys}, by1[s["name"]])
        # The model curve passes through the series' predictions.
        for s in a1["series"]:
            b = s["beta"]
            betas, phis = q["curve"]["beta"], q["curve"]["phi_mean"]
            k = max(i for i in range(len(betas) - 1) if betas[i] <= b)
            t = (b - betas[k]) / (betas[k + 1] - betas[k])
            self.assertAlmostEqual(phis[k] + t * (phis[k + 1] - phis[k]),
                                   s["phi_mean_predicted"], places=5)
        # Stress: the mean of the analysed taps (the analysis has none).
        for d in figures["stress"]["series"]:
            with open(os.path.join(DATA, f"series{SERIES.index(d['name']) + 1}.csv")) as f:
                values = [float(r[d["component"]]) for r in csv.DictReader(f)][int(DISCARD):]
            self.assertAlmostEqual(d["mean"], sum(values) / len(values), places=12)
            self.assertEqual(d["phi_mean"], by1[d["name"]]["phi_mean"])
        self.assertEqual(len(figures["stress"]["series"]), 16)
        # Tables: the rows of the inputs.
        conv = figures["convergence"]["files"][0]
        self.assertEqual(conv["column"], "restitution_error")
        with open(os.path.join(DATA, "convergence-drop.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["role"] == "run" and r["status"] == "ok"
                    and r["integrator"] == "gear6" and r["restitution_error"] not in ("", "0")]
        self.assertEqual(conv["integrators"]["gear6"]["time_step"],
                         sorted(float(r["time_step"]) for r in rows))
        with open(os.path.join(DATA, "timestep.json")) as f:
            close(json.load(f), [{k: r[k] for k in r if k not in ("integrator", "time_step")}
                                 for r in figures["timestep"]["rows"]])

    def test_run_file_segregation_and_stress(self):
        with open(os.path.join(SOURCE, "scenes", "small", "negative-g.json")) as f:
            scene = json.load(f)
        scene["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
                           {"count": 15, "sides": 10, "circumradius": 0.00636}]
        scene["box"]["width"] = 0.1
        scene["measure"] = {"test_volume": {"x": 0.025, "y": 0.015, "size": 0.05},
                            "stress": True, "segregation": True}
        scene["protocol"].update({"taps": 55, "period": 0.5, "pulse_accel": 12,
                                  "settle": "fixed", "preparation_time": 1.0})
        path = os.path.join(self.work, "scene.json")
        with open(path, "w") as f:
            json.dump(scene, f)
        run_file = os.path.join(self.work, "run.sqlite")
        run(EDWARDS, "run", path, "--out", run_file)
        out = os.path.join(self.out, "run-file")
        run(EDWARDS, "plot", "--series", f"r={run_file}", "--figures",
            "phi_tap,segregation,stress,densities,phi_parameter", "--out", out)
        db = sqlite3.connect(run_file)
        phi = [r[0] for r in db.execute("SELECT phi FROM taps ORDER BY tap")]
        self.assertEqual(self.check_figure(out, "phi_tap")["series"][0]["phi"], phi)
        seg = self.check_figure(out, "segregation")["series"][0]
        profiles = [json.loads(r[0]) for r in db.execute(
            "SELECT segregation FROM taps ORDER BY tap")]
        self.assertEqual(seg["taps"], 55)
        n = max(len(p["heights"]) for p in profiles)
        self.assertEqual(len(seg["heights"]), n)
        for k, key in (("small_fraction_below", "small_below"),
                       ("large_fraction_below", "large_below")):
            want = [sum(p[key][min(i, len(p[key]) - 1)] / p[key][-1] for p in profiles) /
                    len(profiles) for i in range(n)]
            for x, y in zip(seg[k], want):
                self.assertAlmostEqual(x, y, places=12)
        self.assertAlmostEqual(seg["small_fraction_below"][-1], 1.0, places=12)
        for a, b, d in zip(seg["small_fraction_below"], seg["large_fraction_below"],
                           seg["small_minus_large"]):
            self.assertAlmostEqual(d, a - b, places=12)
        # The same profiles as a campaign keeps them (segregation/POINT.csv, docs/campaign.md):
        # taps 10 and 20 twice over in one file (configurations are blocks starting at height
        # 0, so repeated tap counts are kept apart), and tap 30 alone; the curves are their means.
        chosen = {10: profiles[9], 20: profiles[19], 30: profiles[29]}
        two, one = os.path.join(self.work, "two.csv"), os.path.join(self.work, "one.csv")
        for path, taps in ((two, (10, 20, 10, 20)), (one, (30,))):
            with open(path, "w") as f:
                f.write("taps_done,time,height,small_below,large_below\n")
                for t in taps:
                    p = chosen[t]
                    for h, a, b in zip(p["heights"], p["small_below"], p["large_below"]):
                        f.write(f"{t},{float(t)!r},{h!r},{a},{b}\n")
        out_p = os.path.join(self.out, "profiles")
        run(EDWARDS, "plot", "--profiles", f"two={two}", "--profiles", f"one={one}",
            "--figures", "segregation", "--out", out_p)
        got = {d["name"]: d for d in self.check_figure(out_p, "segregation")["series"]}
        for name, taps in (("two", (10, 20, 10, 20)), ("one", (30,))):
            sel = [chosen[t] for t in taps]
            self.assertEqual(got[name]["taps"], len(taps))
            n = max(len(p["heights"]) for p in sel)
            want = [sum(p["small_below"][min(i, len(p["small_below"]) - 1)] /
                        p["small_below"][-1] for p in sel) / len(sel) for i in range(n)]
            for x, y in zip(got[name]["small_fraction_below"], want):
                self.assertAlmostEqual(x, y, places=12)
        with open(one) as f:
            bad_text = f.read().replace("taps_done,", "tap,", 1)
        bad = os.path.join(self.work, "bad.csv")
        with open(bad, "w") as f:
            f.write(bad_text)
        p = run(EDWARDS, "plot", "--profiles", f"b={bad}", "--figures", "segregation", "--out",
                out_p, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn(f"--profiles b={bad}: the header is not taps_done,time,height", p.stderr)
        stress = self.check_figure(out, "stress")
        sxx = [r[0] for r in db.execute("SELECT sxx FROM taps ORDER BY tap")]
        self.assertAlmostEqual(next(d for d in stress["series"] if d["component"] == "sxx")
                               ["mean"], sum(sxx) / len(sxx), places=12)
        # The tap parameter and the test area come from the run file's scene.
        par = self.check_figure(out, "phi_parameter")["series"][0]
        self.assertEqual((par["parameter_label"], par["parameter"]),
                         ("pulse acceleration (m/s²)", 12.0))
        dens = self.check_figure(out, "densities")["series"][0]
        self.assertEqual(len(dens["density"]["phi"]), 200)

    def test_server_jobs(self):
        work = os.path.join(self.work, "server")
        os.makedirs(work)
        log = open(os.path.join(work, "server.log"), "w")
        server = subprocess.Popen([os.path.join(BIN, "edwardsd"), "--db",
                                   os.path.join(work, "db.sqlite"), "--grpc", "127.0.0.1:0",
                                   "--workers", "2"], stderr=log)
        try:
            address = None
            for _ in range(1000):
                with open(log.name) as f:
                    m = re.search(r"gRPC listening on (127\.0\.0\.1:\d+)", f.read())
                if m:
                    address = m.group(1)
                    break
                self.assertIsNone(server.poll(), "edwardsd exited")
                time.sleep(0.02)
            self.assertIsNotNone(address)
            with open(os.path.join(SOURCE, "scenes", "small", "negative-g.json")) as f:
                scene = json.load(f)
            scene["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
                               {"count": 15, "sides": 10, "circumradius": 0.00636}]
            scene["box"]["width"] = 0.1
            scene["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
            scene["protocol"].update({"taps": 60, "period": 0.5, "settle": "fixed",
                                      "preparation_time": 1.0})
            sweep = os.path.join(work, "sweep.json")
            with open(sweep, "w") as f:
                json.dump({"base": scene, "sweep": {"protocol.pulse_accel": [12, 15]}}, f)
            ids = run(EDWARDS, "--server", address, "submit", sweep).stdout.split()
            for i in ids:
                run(EDWARDS, "--server", address, "watch", i)
            out = os.path.join(self.out, "server")
            run(EDWARDS, "--server", address, "plot", "--jobs", ",".join(ids), "--discard",
                "5", "--figures", "phi_tap,phi_parameter,densities,q_v", "--out", out)
            a = json.loads(run(EDWARDS, "--server", address, "analyze", "--jobs",
                               ",".join(ids), "--reference", ids[0], "--discard", "5",
                               "--curves", "--json").stdout)
            by = {s["name"]: s for s in a["series"]}
            for d in self.check_figure(out, "densities")["series"]:
                close(d["density"], by[d["name"]]["density"])
            par = self.check_figure(out, "phi_parameter")["series"]
            self.assertEqual([d["parameter"] for d in par], [12.0, 15.0])
            q = self.check_figure(out, "q_v", references=1)["references"][0]
            self.assertEqual(q["reference"], "jobs/" + ids[0])
            close(q["series"][0]["overlap"], by["jobs/" + ids[1]]["overlap"])
            taps = json.loads(run(EDWARDS, "--server", address, "taps", ids[1]).stdout)
            self.assertEqual(self.check_figure(out, "phi_tap")["series"][1]["phi"],
                             [t["phi"] for t in taps["taps"]])
        finally:
            server.send_signal(signal.SIGTERM)
            server.wait(timeout=30)
            log.close()

    def test_bad_input_names_the_flag(self):
        out = os.path.join(self.work, "bad")
        series = ["--series", f"s1={os.path.join(DATA, 'series1.csv')}"]
        p = run(EDWARDS, "plot", *series, "--figures", "phi_tap,nope", "--out", out,
                check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--figures: unknown figure 'nope'", p.stderr)
        p = run(EDWARDS, "plot", "--series", "s1=/nonexistent.csv", "--all", out, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--series s1: no file /nonexistent.csv", p.stderr)
        p = run(EDWARDS, "plot", *series, "--figures", "densities", "--out", out, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--test-area", p.stderr)
        p = run(EDWARDS, "plot", *series, "--figures", "segregation", "--out", out,
                check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("figure segregation: no series has a segregation profile", p.stderr)
        # --all with too few taps for the analysis: the taps' figure, the rest skipped.
        p = run(EDWARDS, "plot", *series, "--test-area", TEST_AREA, "--discard", "260",
                "--all", out)
        self.assertEqual(p.stdout.split(), [os.path.join(out, f"phi_tap.{e}")
                                            for e in ("png", "svg", "json")])
        self.assertRegex(p.stderr, r"skipped phi_parameter, densities, q_v, beta_phi, ln_z, "
                         r"sigma_phi, stress: the analysis failed: .*at least 50 are needed")
        p = run(EDWARDS, "plot", "--help")
        self.assertIn("--all DIR", p.stdout)
        env = dict(os.environ, EDWARDS_PLOT_SCRIPT="/nonexistent/plot.py")
        p = run(EDWARDS, "plot", "--all", out, check=False, env=env)
        self.assertEqual(p.returncode, 1)
        self.assertIn("the plotting script is missing", p.stderr)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
