# The set-up of the scripts/campaign tests (sourced first thing; args BIN_DIR SOURCE_DIR): strict
# mode; bin, src and a private work folder (the current directory), removed at exit after every
# campaign and edwardsd the test started is killed (campaign_pid, and the servers the campaigns
# in work/*/camp* name in .work/server.json); fail MESSAGE, which prints those campaigns' logs; campaign ARGS, campaign_bg ARGS (its pid in campaign_pid), e ARGS
# (edwards); git of the test only, never the source repository's or the user's.
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
campaign_pid=""
cleanup() {
  if [ -n "$campaign_pid" ]; then kill -9 "$campaign_pid" 2> /dev/null || true; fi
  local f
  for f in "$work"/*/camp*/.work/server.json; do
    if [ -f "$f" ]; then
      kill -9 "$(sed -n 's/.*"pid": \([0-9]*\).*/\1/p' "$f")" 2> /dev/null || true
    fi
  done
  rm -rf "$work"
  return 0
}
trap cleanup EXIT
cd "$work"
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*/camp*/.work/campaign.log; do
    [ -f "$f" ] && { echo "--- $f" >&2; cat "$f" >&2; }
  done
  exit 1
}
campaign() { python3 "$src/scripts/campaign" "$@"; }
campaign_bg() {  # in the background, $campaign_pid the script's own pid (not a subshell's)
  python3 "$src/scripts/campaign" "$@" &
  campaign_pid=$!
}
e() { "$bin/edwards" "$@"; }
export GIT_CONFIG_GLOBAL="$work/gitconfig" GIT_CONFIG_NOSYSTEM=1 GIT_CEILING_DIRECTORIES="$work"
export EDWARDS_BIN="$bin"
# DIR: a new git repository with the test's user (what a campaign commits with); clone_repo
# FROM DIR: a clone of one, with the same user.
test_user() {
  git -C "$1" config user.name "campaign test"
  git -C "$1" config user.email "test@example.invalid"
}
new_repo() {
  mkdir -p "$1"
  git -C "$1" init -q
  test_user "$1"
}
clone_repo() {
  git clone -q "$1" "$2"
  test_user "$2"
}
# PID...: waits for each (a bare `wait` returns 0 whatever its children did); fails naming the
# logs ref-*.log when one of them did.
wait_all() {
  local pid rc=0
  for pid in "$@"; do wait "$pid" || rc=$?; done
  [ $rc -eq 0 ] || fail "a reference run failed: $(cat ref-*.log)"
}
