#!/usr/bin/env bash
# The soak of issue 13: the load of bench/load_service (64 clients, gRPC and HTTP) for MINUTES
# against an edwardsd killed with SIGKILL every KILL_EVERY seconds and restarted on the same
# database; the clients retry by request_id. Afterwards every job's taps must run 1..n and
# equal `edwards run` of its scene. Exit 0 only with no client error and no such fault.
# Usage: bench/soak.sh [BIN_DIR] [MINUTES] [KILL_EVERY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin}
minutes=${2:-10}
kill_every=${3:-60}
exec "$bin/load_service" --soak-minutes "$minutes" --kill-every "$kill_every"
