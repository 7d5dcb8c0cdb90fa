"""edwardsd driven by the Python client: the same calls as the C++ integration tests, and
many concurrent clients while the workers run. Args: BIN_DIR SOURCE_DIR"""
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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import edwards_client  # noqa: E402

BIN, SOURCE = sys.argv[1], sys.argv[2]
STUBS = edwards_client.load_stubs(SOURCE)
PB = STUBS[0]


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
        self.client = edwards_client.Client(STUBS, self.server.address, token="py-token")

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
        progress = self.client.watch(job.name)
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
        self.assertEqual([t.phi for t in self.client.taps(job.name)], reference)
        self.assertEqual([t.phi for t in self.client.taps(job.name, page_size=3)], reference)

        long_job = self.client.submit(small_scene(500))
        jobs, pages = self.client.list_all(page_size=1)
        self.assertEqual([j.name for j in jobs], [job.name, long_job.name])
        self.assertEqual(pages, 2)
        labelled, _ = self.client.list_all(label="from=python")
        self.assertEqual([j.name for j in labelled], [job.name])
        self.client.cancel(long_job.name)
        self.assertEqual(self.client.watch(long_job.name)[-1].state, PB.Job.CANCELLED)
        with self.assertRaises(grpc.RpcError) as e:
            self.client.cancel(long_job.name)
        self.assertEqual(e.exception.code(), grpc.StatusCode.FAILED_PRECONDITION)

    def test_errors(self):
        with self.assertRaises(grpc.RpcError) as e:
            self.client.get("jobs/4242")
        self.assertEqual(e.exception.code(), grpc.StatusCode.NOT_FOUND)
        bad = json.loads(small_scene(4))
        bad["time_step"] = -1e-5
        with self.assertRaises(grpc.RpcError) as e:
            self.client.submit(json.dumps(bad))
        self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("time_step", e.exception.details())
        self.assertIn(("field", "time_step"), list(e.exception.trailing_metadata()))
        anonymous = edwards_client.Client(STUBS, self.server.address)
        with self.assertRaises(grpc.RpcError) as e:
            anonymous.submit(small_scene(1))
        self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
        anonymous.close()

    def test_many_concurrent_clients(self):
        scene = small_scene(1)
        names, errors = [], []
        lock = threading.Lock()

        def client_thread(k):
            c = edwards_client.Client(STUBS, self.server.address, token="py-token")
            try:
                for i in range(2):
                    job = c.submit(scene, request_id="c%d-%d" % (k, i))
                    c.submit(scene, request_id="c%d-%d" % (k, i))  # a retry: no new job
                    c.list_all(page_size=5)
                    last = c.watch(job.name)[-1]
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
        jobs, _ = self.client.list_all(state=PB.Job.SUCCEEDED)
        self.assertEqual(len(jobs), 16)
        phi = {tuple(t.phi for t in self.client.taps(n)) for n in names}
        self.assertEqual(len(phi), 1)  # one scene, one series, whichever worker ran it
        self.assertEqual(self.server.stop(), 0)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
