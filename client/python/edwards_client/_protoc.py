"""Generates the Python modules of proto/ (edwards.v1, and grpc.health.v1 when Debian's
grpc-proto is installed). Used by setup.py at build time and, for a source tree on the
python path, at import time; nothing generated is kept in the repository."""
import os
import shutil
import subprocess
import sys

HEALTH_PROTO_DIR = "/usr/share/grpc-proto/grpc/health/v1"
EDWARDS_PROTO = os.path.join("edwards", "v1", "edwards.proto")


def find_proto_dir(start):
    """$EDWARDS_PROTO_DIR, else the proto/ folder of the source tree above `start`."""
    env = os.environ.get("EDWARDS_PROTO_DIR")
    candidates = [env] if env else []
    d = os.path.abspath(start)
    for _ in range(4):
        candidates.append(os.path.join(d, "proto"))
        d = os.path.dirname(d)
    for c in candidates:
        if c and os.path.isfile(os.path.join(c, EDWARDS_PROTO)):
            return c
    raise RuntimeError("edwards_client: cannot find proto/edwards/v1/edwards.proto (looked in "
                       + ", ".join(c for c in candidates if c) + "); set EDWARDS_PROTO_DIR")


def _command():
    # Debian's protoc (3.21, which knows proto3 `optional`) with gRPC's Python plugin
    # (protobuf-compiler-grpc); else grpcio-tools' bundled protoc.
    plugin = shutil.which("grpc_python_plugin")
    if shutil.which("protoc") and plugin:
        return ["protoc", "--plugin=protoc-gen-grpc_python=" + plugin], ["-I/usr/include"]
    try:
        import grpc_tools
    except ImportError:
        raise RuntimeError("edwards_client: needs protoc and grpc_python_plugin (Debian: "
                           "protobuf-compiler protobuf-compiler-grpc) or grpcio-tools")
    include = os.path.join(os.path.dirname(grpc_tools.__file__), "_proto")
    return [sys.executable, "-m", "grpc_tools.protoc"], ["-I" + include]


def generate(proto_dir, out_dir):
    """Writes edwards/v1/edwards_pb2*.py (and health_pb2*.py) under out_dir."""
    os.makedirs(out_dir, exist_ok=True)
    command, includes = _command()
    files = [os.path.join(proto_dir, EDWARDS_PROTO)]
    includes = ["-I" + proto_dir] + includes
    if os.path.isfile(os.path.join(HEALTH_PROTO_DIR, "health.proto")):
        includes.append("-I" + HEALTH_PROTO_DIR)
        files.append(os.path.join(HEALTH_PROTO_DIR, "health.proto"))
    subprocess.run(command + includes + ["--python_out=" + out_dir,
                                         "--grpc_python_out=" + out_dir] + files, check=True)
    for d in ("edwards", os.path.join("edwards", "v1")):
        open(os.path.join(out_dir, d, "__init__.py"), "a").close()
