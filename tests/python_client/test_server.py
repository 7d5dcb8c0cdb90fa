"""edwardsd driven by the Python client package client/python (from the source tree, stubs
generated at import): the same calls as the C++ integration tests, many concurrent clients
while the workers run, and what the package adds (DataFrames, analysis, sweeps, errors).
Args: BIN_DIR SOURCE_DIR"""
import csv
import io
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import grpc

BIN, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
sys.path.insert(0, os.path.join(SOURCE, "client", "python"))
import edwards_client  # noqa: E402
from edwards_client import Client, EdwardsError  # noqa: E402

PB = edwards_client.pb


def small_scene(taps, checkpoint_every=10):
    with open(os.path.join(SOURCE, "scenes", "small", "negative-g.json")) as f:
        s = json.load(f)
    s["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
                   {"count": 15, "sides": 10, "circumradius": 0.00636}]
    s["box"]["width"] = 0.1
    s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
    s["protocol"].update({"taps": taps, "period": 0.5, "pulse_accel": 15, "settle": "fixed",
                          "preparation_time": 1.0})
    s["checkpoint_every"] = checkpoint_every
    return json.dumps(s)


class Server:
    """edwardsd on a free loopback port with a temporary database."""

    def __init__(self, work, *args):
        self.log_path = os.path.join(work, "server.log")
        self.log = open(self.log_path, "a")
        start = os.path.getsize(self.log_path)
        self.process = subprocess.Popen(
            [os.path.join(BIN, "edwardsd"), "--db", os.path.join(work, "server.sqlite"),
             "--grpc", "127.0.0.1:0", *args], stderr=self.log)
        deadline = time.time() + 20
        while time.time() < deadline:
            with open(self.log_path) as f:
                f.seek(start)
                m = re.search(r"gRPC listening on (127\.0\.0\.1:\d+)", f.read())
            if m:
                self.address = m.group(1)
                return
            if self.process.poll() is not None:
                raise RuntimeError("edwardsd exited: " + open(self.log_path).read())
            time.sleep(0.02)
        raise RuntimeError("edwardsd did not start")

    def stop(self):
        self.process.send_signal(signal.SIGTERM)
        return self.process.wait(timeout=30)


class PythonClientTest(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp(prefix="edwards-py-")
        with open(os.path.join(self.work, "token"), "w") as f:
            f.write("py-token\n")
        self.server = Server(self.work, "--workers", "2", "--token-file",
                             os.path.join(self.work, "token"))
        self.client = Client(self.server.address, token="py-token")

    def tearDown(self):
        self.client.close()
        if self.server.process.poll() is None:
            self.server.process.kill()
            self.server.process.wait()
        self.server.log.close()
        shutil.rmtree(self.work)

    def test_submit_watch_list_taps_cancel(self):
        self.assertTrue(self.client.serving())
        scene = small_scene(4)
        job = self.client.submit(scene, request_id="py-1", labels={"from": "python"})
        self.assertEqual(job.name, "jobs/" + job.id)
        self.assertEqual(self.client.submit(scene, request_id="py-1").name, job.name)
        progress = list(self.client.watch(job))
        self.assertEqual(progress[-1].state, PB.Job.SUCCEEDED)
        self.assertEqual(progress[-1].taps_done, 4)

        # The taps equal `edwards run` of the same scene, read from its run file.
        scene_path = os.path.join(self.work, "scene.json")
        with open(scene_path, "w") as f:
            f.write(scene)
        run_file = os.path.join(self.work, "ref.sqlite")
        subprocess.run([os.path.join(BIN, "edwards"), "run", scene_path, "--out", run_file],
                       check=True, capture_output=True)
        reference = [r[0] for r in sqlite3.connect(run_file).execute(
            "SELECT phi FROM taps ORDER BY tap")]
        self.assertEqual([t.phi for t in self.client.tap_messages(job.name)], reference)
        self.assertEqual([t.phi for t in self.client.tap_messages(job.id, page_size=3)],
                         reference)
        self.assertEqual(list(self.client.taps(job)["phi"]), reference)

        # More taps: the finished job goes on to 6, equal to a 6-tap run from the start.
        extended = self.client.extend(job, 6)
        self.assertEqual(extended.taps_total, 6)
        self.assertEqual(self.client.wait(job).state, PB.Job.SUCCEEDED)
        with open(scene_path, "w") as f:
            f.write(small_scene(6))
        longer = os.path.join(self.work, "ref6.sqlite")
        subprocess.run([os.path.join(BIN, "edwards"), "run", scene_path, "--out", longer],
                       check=True, capture_output=True)
        self.assertEqual([t.phi for t in self.client.tap_messages(job.name)],
                         [r[0] for r in sqlite3.connect(longer).execute(
                             "SELECT phi FROM taps ORDER BY tap")])
        with self.assertRaises(EdwardsError) as e:
            self.client.extend(job, 6)
        self.assertEqual(e.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        with self.assertRaises(ValueError):
            self.client.analysis([job], discard="some")

        long_job = self.client.submit(small_scene(500))
        jobs = self.client.jobs(page_size=1)
        self.assertEqual([j.name for j in jobs], [job.name, long_job.name])
        labelled = self.client.jobs(label="from=python")
        self.assertEqual([j.name for j in labelled], [job.name])
        self.client.cancel(long_job.name)
        self.assertEqual(self.client.wait(long_job).state, PB.Job.CANCELLED)
        with self.assertRaises(EdwardsError) as e:
            self.client.cancel(long_job.name)
        self.assertEqual(e.exception.code, grpc.StatusCode.FAILED_PRECONDITION)
        self.assertEqual(e.exception.status, "FAILED_PRECONDITION")

    def test_errors(self):
        with self.assertRaises(EdwardsError) as e:
            self.client.job("jobs/4242")
        self.assertEqual(e.exception.code, grpc.StatusCode.NOT_FOUND)
        bad = json.loads(small_scene(4))
        bad["time_step"] = -1e-5
        with self.assertRaises(EdwardsError) as e:
            self.client.submit(bad)
        self.assertEqual(e.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertEqual(e.exception.status, "INVALID_ARGUMENT")
        self.assertIn("time_step", e.exception.message)
        self.assertEqual(e.exception.field, "time_step")
        anonymous = Client(self.server.address, token="")
        with self.assertRaises(EdwardsError) as e:
            anonymous.submit(small_scene(1))
        self.assertEqual(e.exception.code, grpc.StatusCode.UNAUTHENTICATED)
        with self.assertRaises(EdwardsError) as e:
            list(anonymous.watch("jobs/4242"))
        self.assertEqual(e.exception.code, grpc.StatusCode.NOT_FOUND)
        anonymous.close()

    def test_many_concurrent_clients(self):
        scene = small_scene(1)
        names, errors = [], []
        lock = threading.Lock()

        def client_thread(k):
            c = Client(self.server.address, token="py-token")
            try:
                for i in range(2):
                    job = c.submit(scene, request_id="c%d-%d" % (k, i))
                    c.submit(scene, request_id="c%d-%d" % (k, i))  # a retry: no new job
                    c.jobs(page_size=5)
                    last = list(c.watch(job.name))[-1]
                    if last.state != PB.Job.SUCCEEDED:
                        raise AssertionError("%s ended %s" % (job.name, last.state))
                    with lock:
                        names.append(job.name)
            except Exception as e:  # reported below, with the thread's number
                with lock:
                    errors.append("client %d: %r" % (k, e))
            finally:
                c.close()

        threads = [threading.Thread(target=client_thread, args=(k,)) for k in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(errors, [])
        self.assertEqual(len(set(names)), 16)
        jobs = self.client.jobs(state="SUCCEEDED")
        self.assertEqual(len(jobs), 16)
        phi = {tuple(t.phi for t in self.client.tap_messages(n)) for n in names}
        self.assertEqual(len(phi), 1)  # one scene, one series, whichever worker ran it
        self.assertEqual(self.server.stop(), 0)


class PackageTest(unittest.TestCase):
    """What the package adds over the raw calls, checked against the edwards command line."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="edwards-pypkg-")
        cls.server = Server(cls.work, "--workers", "2")
        cls.client = Client(cls.server.address, token="")

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.stop()
        cls.server.log.close()
        shutil.rmtree(cls.work)

    def edwards(self, *args):
        return subprocess.run([os.path.join(BIN, "edwards"), "--server", self.server.address,
                               *args], check=True, capture_output=True, text=True).stdout

    def test_sweep_taps_frame_and_analysis(self):
        sweep = {"base": json.loads(small_scene(60)),
                 "sweep": {"protocol.pulse_accel": [12.0, 15], "seed": [1]}}
        path = os.path.join(self.work, "sweep.json")
        with open(path, "w") as f:
            json.dump(sweep, f)
        expanded = [json.loads(line) for line in
                    subprocess.run([os.path.join(BIN, "edwards"), "expand", path], check=True,
                                   capture_output=True, text=True).stdout.splitlines()]
        self.assertEqual(edwards_client.expand_sweep(sweep), expanded)
        jobs = self.client.submit(path, labels={"sweep": "py"}, request_id="sw")
        self.assertEqual([j.scene_name for j in jobs], [e["name"] for e in expanded])
        self.assertEqual([j.name for j in self.client.submit(sweep, request_id="sw")],
                         [j.name for j in jobs])  # a retried sweep makes no new jobs
        for j in jobs:
            self.assertEqual(edwards_client.State.Name(self.client.wait(j).state), "SUCCEEDED")
        self.assertEqual([j.name for j in self.client.jobs(label="sweep=py")],
                         [j.name for j in jobs])

        frame = self.client.taps(jobs[1])
        rows = list(csv.DictReader(io.StringIO(self.edwards("taps", jobs[1].id, "--csv"))))
        self.assertEqual(len(frame), 60)
        for column in rows[0]:
            self.assertEqual([float(v) for v in frame[column]],
                             [float(r[column]) for r in rows], column)
        self.assertEqual(list(frame["tap"]), list(range(1, 61)))

        ids = ",".join(j.id for j in jobs)
        expected = json.loads(self.edwards("analyze", "--jobs", ids, "--reference", jobs[0].id,
                                           "--discard", "5", "--curves", "--json"))
        got = self.client.analysis(jobs, reference=jobs[0], discard=5, curves=True)
        self.assertEqual(got, expected)
        self.assertEqual(got["series"][1]["n"], 55)
        self.assertIn("density", got["series"][0])
        with self.assertRaises(EdwardsError) as e:
            self.client.analysis(jobs, reference="jobs/4242")
        self.assertEqual(e.exception.status, "INVALID_ARGUMENT")

    def test_example_script(self):
        """docs/python_client_example.py, as a reader runs it, against this server."""
        out = os.path.join(self.work, "example")
        scene = os.path.join(self.work, "example-scene.json")  # 30 grains: seconds, not minutes
        with open(scene, "w") as f:
            f.write(small_scene(60))
        env = dict(os.environ, EDWARDS_EXAMPLE_SCENE=scene, PYTHONPATH=os.path.join(SOURCE, "client", "python"),
                   EDWARDS_SERVER=self.server.address, EDWARDS_EXAMPLE_TAPS="60",
                   EDWARDS_EXAMPLE_OUT=out)
        r = subprocess.run([sys.executable, os.path.join(SOURCE, "docs",
                                                         "python_client_example.py")],
                           env=env, capture_output=True, text=True, timeout=240)
        self.assertEqual(r.returncode, 0, r.stderr)
        png = os.path.join(out, "densities.png")
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertIn(png, r.stdout)

    def test_pip_install(self):
        """pip install ./client/python into a virtual environment (Debian's grpcio and
        protobuf through --system-site-packages): stubs generated at install time, none in
        the source tree, and the package works from outside it."""
        venv = os.path.join(self.work, "venv")
        subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", venv],
                       check=True)
        python = os.path.join(venv, "bin", "python")
        # A copy, so that setuptools' build/ and egg-info stay out of the source tree (which
        # other tests may be reading); EDWARDS_PROTO_DIR points the copy at proto/.
        package = os.path.join(self.work, "python")
        shutil.copytree(os.path.join(SOURCE, "client", "python"), package,
                        ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
        r = subprocess.run([python, "-m", "pip", "install", "--no-build-isolation",
                            "--no-deps", "--no-index", package], capture_output=True,
                           text=True, env=dict(os.environ,
                                               EDWARDS_PROTO_DIR=os.path.join(SOURCE, "proto")))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        code = ("import edwards_client, json, sys; "
                "assert '_generated' in edwards_client._stubs._dir, edwards_client._stubs._dir; "
                "c = edwards_client.Client(sys.argv[1], token=''); "
                "print(json.dumps([j.name for j in c.jobs()]))")
        r = subprocess.run([python, "-c", code, self.server.address], cwd=self.work,
                           capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=""))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout), [j.name for j in self.client.jobs()])
        tracked = subprocess.run(["git", "-C", SOURCE, "ls-files", "client/python"],
                                 capture_output=True, text=True).stdout
        self.assertNotIn("_pb2", tracked)  # nothing generated is committed


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
