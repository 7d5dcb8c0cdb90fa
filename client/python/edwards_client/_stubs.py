"""The generated modules: those installed with the package (setup.py generates them into
_generated/), or, from a source tree on the python path, generated now into a temporary
folder removed at exit."""
import atexit
import importlib
import os
import shutil
import sys
import tempfile

from . import _protoc

_HERE = os.path.dirname(os.path.abspath(__file__))


def _generated_dir():
    installed = os.path.join(_HERE, "_generated")
    if os.path.isfile(os.path.join(installed, "edwards", "v1", "edwards_pb2.py")):
        return installed
    out = tempfile.mkdtemp(prefix="edwards-pystubs-")
    atexit.register(shutil.rmtree, out, True)
    _protoc.generate(_protoc.find_proto_dir(_HERE), out)
    return out


_dir = _generated_dir()
# The generated modules import each other as top-level `edwards.v1`.
if _dir not in sys.path:
    sys.path.insert(0, _dir)
edwards_pb2 = importlib.import_module("edwards.v1.edwards_pb2")
edwards_pb2_grpc = importlib.import_module("edwards.v1.edwards_pb2_grpc")
try:
    health_pb2 = importlib.import_module("health_pb2")
    health_pb2_grpc = importlib.import_module("health_pb2_grpc")
except ImportError:  # Debian's grpc-proto is not installed: no health check
    health_pb2 = health_pb2_grpc = None
