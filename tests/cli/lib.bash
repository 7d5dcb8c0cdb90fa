# Sourced by the CLI tests (not a test itself: tests/CMakeLists.txt registers cli/*.sh).
# start_edwardsd LOG ARGS...: starts "$bin/edwardsd ARGS..." with
# stderr into LOG and waits until it names its ports; sets pid, grpc_addr and http_addr
# (empty without --http). Needs $bin and a fail function.
start_edwardsd() {
  local log=$1
  shift
  "$bin/edwardsd" "$@" 2> "$log" &
  pid=$!
  grpc_addr="" http_addr=""
  local want_http=0 a
  for a in "$@"; do [ "$a" = --http ] && want_http=1; done
  for _ in $(seq 1 400); do
    grpc_addr=$(grep -o 'gRPC listening on [0-9.:]*' "$log" | awk '{print $4}' || true)
    http_addr=$(grep -o 'HTTP listening on [0-9.:]*' "$log" | awk '{print $4}' || true)
    [ -n "$grpc_addr" ] && { [ $want_http -eq 0 ] || [ -n "$http_addr" ]; } && return 0
    sleep 0.05
  done
  fail "edwardsd did not start"
}
