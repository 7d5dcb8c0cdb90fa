"""pip install ./client/python: generates the gRPC modules from ../../proto (or
$EDWARDS_PROTO_DIR) into edwards_client/_generated at build time."""
import importlib.util
import os

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))


class BuildWithStubs(build_py):
    def run(self):
        super().run()
        spec = importlib.util.spec_from_file_location(
            "_protoc", os.path.join(HERE, "edwards_client", "_protoc.py"))
        protoc = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(protoc)
        protoc.generate(protoc.find_proto_dir(HERE),
                        os.path.join(self.build_lib, "edwards_client", "_generated"))


setup(cmdclass={"build_py": BuildWithStubs})
