#!/usr/bin/env bash
# The build enforces the layers (cmake/layers.cmake): a file of a layer compiled with that
# layer's include folder cannot include a header of a layer above or beside it, and can include
# the layers below. Usage: check.sh CXX BUILD_DIR SOURCE_DIR
set -uo pipefail
cxx=$1 build=$2 src=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# compiles LAYER HEADER: 0 when a file including HEADER compiles against LAYER's folder.
compiles() {
  local layer=$1 header=$2
  [ -d "$build/layers/$layer" ] || fail "no include folder for layer $layer"
  printf '#include "%s"\n' "$header" > "$tmp/probe.cpp"
  "$cxx" -std=c++20 -fsyntax-only -isystem "$build/proto/generated" -isystem /usr/include/eigen3 \
    -I "$build/layers/$layer" "$tmp/probe.cpp" 2> "$tmp/err"
}
allowed() {
  compiles "$1" "$2" || { cat "$tmp/err" >&2; fail "$1 may include $2, but it does not compile"; }
}
refused() {
  compiles "$1" "$2" && fail "$1 includes $2, a layer it must not see, and it compiled"
  grep -q "$2: No such file" "$tmp/err" || { cat "$tmp/err" >&2; fail "$1 + $2: another error"; }
}

allowed dynamics engine/geometry/vec2.h
refused geometry engine/dynamics/world.h
refused dynamics engine/experiment/scene.h
allowed experiment engine/dynamics/world.h
refused experiment storage/run_file.h
refused experiment engine/analysis/stats.h
refused analysis engine/experiment/scene.h
allowed storage engine/experiment/run.h
refused storage server/store.h
allowed jobs server/store.h
refused jobs server/grpc_service.h
refused jobs client/commands.h
allowed client server/merge.h
refused client server/grpc_service.h
refused server client/commands.h
echo "layers: all checks passed"
