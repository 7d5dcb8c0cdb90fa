# The preamble of the command-line tests that take BIN_DIR SOURCE_DIR (sourced first thing):
# strict mode, BIN and SRC from the arguments, a private TMP removed at exit, fail MESSAGE.
set -euo pipefail
BIN="$1"
SRC="$2"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
