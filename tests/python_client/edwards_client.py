"""A second, independent client of edwardsd in Python (Debian's python3-grpcio).

Stubs are generated at run time from proto/ with protoc and grpc_python_plugin into a
temporary folder, so nothing generated is kept in the repository.
"""
import atexit
import importlib
import os
import shutil
import subprocess
import sys
import tempfile

import grpc

HEALTH_PROTO_DIR = "/usr/share/grpc-proto/grpc/health/v1"


def load_stubs(source_dir):
    """Generates and imports the edwards.v1 and grpc.health.v1 modules.

    Returns (edwards_pb2, edwards_pb2_grpc, health_pb2, health_pb2_grpc).
    """
    out = tempfile.mkdtemp(prefix="edwards-pystubs-")
    atexit.register(shutil.rmtree, out, True)
    # Debian's protoc (3.21, which knows proto3 `optional`) with gRPC's Python plugin; the
    # protoc inside python3-grpc-tools is older.
    subprocess.run(
        ["protoc", "--plugin=protoc-gen-grpc_python=/usr/bin/grpc_python_plugin",
         "-I" + os.path.join(source_dir, "proto"), "-I" + HEALTH_PROTO_DIR, "-I/usr/include",
         "--python_out=" + out, "--grpc_python_out=" + out,
         os.path.join(source_dir, "proto", "edwards", "v1", "edwards.proto"),
         os.path.join(HEALTH_PROTO_DIR, "health.proto")],
        check=True)
    sys.path.insert(0, out)
    return (importlib.import_module("edwards.v1.edwards_pb2"),
            importlib.import_module("edwards.v1.edwards_pb2_grpc"),
            importlib.import_module("health_pb2"),
            importlib.import_module("health_pb2_grpc"))


class Client:
    """The calls of the edwards.v1 API, with the bearer token on submit and cancel."""

    def __init__(self, stubs, address, token=None):
        self.pb, pb_grpc, self.health_pb, health_grpc = stubs
        self.channel = grpc.insecure_channel(address)
        self.jobs = pb_grpc.JobsStub(self.channel)
        self.results = pb_grpc.ResultsStub(self.channel)
        self.health = health_grpc.HealthStub(self.channel)
        self.metadata = [("authorization", "Bearer " + token)] if token else []

    def close(self):
        self.channel.close()

    def serving(self):
        response = self.health.Check(self.health_pb.HealthCheckRequest(), timeout=10)
        return response.status == self.health_pb.HealthCheckResponse.SERVING

    def submit(self, scene_json, request_id="", priority=0, labels=None):
        request = self.pb.SubmitJobRequest(scene_json=scene_json, request_id=request_id,
                                           priority=priority, labels=labels or {})
        return self.jobs.SubmitJob(request, metadata=self.metadata, timeout=30)

    def get(self, name):
        return self.jobs.GetJob(self.pb.GetJobRequest(name=name), timeout=10)

    def list_all(self, page_size=0, state=0, label=""):
        """Every job, following next_page_token; returns (jobs, number of pages)."""
        jobs, token, pages = [], "", 0
        while True:
            response = self.jobs.ListJobs(
                self.pb.ListJobsRequest(page_size=page_size, page_token=token, state=state,
                                        label=label), timeout=10)
            jobs.extend(response.jobs)
            pages += 1
            token = response.next_page_token
            if not token:
                return jobs, pages

    def cancel(self, name):
        return self.jobs.CancelJob(self.pb.CancelJobRequest(name=name), metadata=self.metadata,
                                   timeout=10)

    def watch(self, name):
        """Every progress message until the job ends."""
        return list(self.jobs.WatchJob(self.pb.WatchJobRequest(name=name), timeout=120))

    def taps(self, name, page_size=0):
        taps, token = [], ""
        while True:
            response = self.results.ListTaps(
                self.pb.ListTapsRequest(parent=name, page_size=page_size, page_token=token),
                timeout=30)
            taps.extend(response.taps)
            token = response.next_page_token
            if not token:
                return taps
