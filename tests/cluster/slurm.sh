#!/usr/bin/env bash
# A sweep on a real Slurm, started here: munged, slurmctld and slurmd on this machine (one node,
# two CPUs, loopback, a temporary folder with its own key, ports, state and logs). Then what a
# user does: `edwards emit slurm`, `sbatch`, wait with squeue; one task is sent the time-limit
# signal (it checkpoints and requeues itself), one is scancel'ed midway and submitted again with
# `sbatch --array=I` (both resume their checkpoints); `--max-parallel 1` keeps one task running
# at a time; `edwards merge` into a database that edwardsd serves, and over HTTP every job's
# taps equal `edwards run` of its sweep point byte for byte. Every daemon it started is stopped
# by pid, also on failure. No accounting storage is configured (no slurmdbd): the final states
# come from `scontrol show job` (MinJobAge keeps ended jobs for 10 minutes), not sacct.
# Args: BIN_DIR SOURCE_DIR. Exit 77 (skipped) where Slurm cannot run here.
set -euo pipefail
bin=$1
src=$2
source "$src/tests/cluster/slurm_lib.bash"
slurm_require
pid="" refs="" scancel_pid=""
cleanup() {
  if [ -n "$pid" ]; then stop_pid "$pid"; fi
  if [ -n "$scancel_pid" ]; then stop_pid "$scancel_pid"; fi
  if [ -n "$refs" ]; then  # the reference runs: their edwards, then the subshell
    local c
    for c in $(ps -o pid= --ppid "$refs" 2> /dev/null || true); do stop_pid "$c"; done
    stop_pid "$refs"
  fi
  stop_slurm
  rm -rf "$work"
}
trap cleanup EXIT
slurm_init
fail() {
  echo "FAIL: $*" >&2
  for f in log/slurmctld.log log/slurmd.log server.log array/logs/*.log; do
    [ -f "$f" ] && { echo "--- $f (last lines)" >&2; grep -v "pmix\|^tap " "$f" | tail -40 >&2; }
  done
  exit 1
}
e() { "$bin/edwards" "$@"; }
say() { echo "\$ $*"; }  # the commands as a user types them, for docs/cluster.md
taps_in() {               # RUN.sqlite: number of stored taps (0 while the file is being made)
  # -readonly: never create the file (edwards would take an empty one for a start killed at once)
  sqlite3 -readonly -cmd '.timeout 2000' "$1" 'select count(*) from taps' 2> /dev/null || echo 0
}

# 30 grains in a 0.1 m box, 60 one-second taps per point, a checkpoint every 3 taps; three sweep
# points, and each point as a scene of its own for the reference runs (run meanwhile).
/usr/bin/python3 "$src/tests/cli/tiny_sweep.py" "$src" "Slurm Test" 60 3
(for i in 0 1 2; do e run "point$i.json" --csv "ref$i.csv" > "ref$i.log" 2>&1 || exit 1; done) &
refs=$!

start_slurm
say sinfo
sinfo
# --- What a user does.
say "edwards emit slurm sweep.json --dir $here/array --max-parallel 1 --time 00:10:00 --requeue-margin 60"
e emit slurm sweep.json --dir "$here/array" --max-parallel 1 --time 00:10:00 --requeue-margin 60 ||
  fail "emit slurm"
script=$here/array/edwards-array.sbatch
grep -qxF '#SBATCH --signal=B:USR1@60' "$script" || fail "no --signal line: $(cat "$script")"
say sbatch --parsable "$script"
array=$(sbatch --parsable "$script") || fail "sbatch"
echo "$array"

# Poll until the array and the resubmitted task have ended. Task 0 gets the time-limit signal
# once it has stored 3 taps; task 1 is cancelled then, and submitted again when it is gone.
signalled="" requeued_at="" released="" cancelled="" again="" max_running=0 throttled="" transcript=""
deadline=$((SECONDS + 300))
while :; do
  [ $SECONDS -lt $deadline ] || fail "the jobs did not end in 300 s: $(squeue)"
  queue=$(squeue -h -r -o '%K %t %r' -j "$array${again:+,$again}" 2> /dev/null) ||
    fail "squeue: $queue"
  array_queue=$(squeue -h -r -o '%K %t %r %A %M' -j "$array")
  running=$(grep -c ' R ' <<< "$array_queue" || true)
  [ "$running" -le "$max_running" ] || max_running=$running
  grep -q JobArrayTaskLimit <<< "$array_queue" && throttled=yes
  state_of() { awk -v i="$1" '$1 == i {print $2, $3}' <<< "$array_queue"; }
  job_of() { awk -v i="$1" '$1 == i {print $4}' <<< "$array_queue"; }
  # Seconds task I has been running (squeue's M:SS); Slurm refuses to signal a batch job in its
  # first second ("Job can not be altered now"), though it may deliver the signal.
  runtime_of() { awk -v i="$1" '$1 == i {n = split($5, t, ":"); print t[n] + 60 * t[n - 1]}' <<< "$array_queue"; }
  if [ -z "$signalled" ] && [ "$(state_of 0)" = "R None" ] && [ "$(runtime_of 0)" -ge 3 ] &&
    [ "$(taps_in array/tasks/task-0.sqlite)" -ge 3 ]; then
    # What Slurm does --requeue-margin seconds before the time limit (#SBATCH --signal).
    job0=$(job_of 0)
    # Slurm 22.05 delivers it, but scancel may answer "Job can not be altered now" and retry
    # for a minute: its answer is not checked, the task's log and Restarts=1 are.
    say scancel --batch --signal=USR1 "$job0  # task ${array}_0"
    timeout 15 scancel --batch --signal=USR1 "$job0" > scancel.out 2>&1 &
    scancel_pid=$!
    signalled=yes
  fi
  if [ -n "$signalled" ] && [ -z "$requeued_at" ] && [ "$(state_of 0)" = "PD BeginTime" ]; then
    transcript+="$(scontrol -o show job "${array}_0" | grep -o 'JobState=[A-Z]* Reason=[A-Za-z]*')"$'\n'
    # Requeued: scancel, if it is still retrying, must not signal the task's next run.
    stop_pid "$scancel_pid"
    requeued_at=$SECONDS
  fi
  # A requeued job waits two minutes before it may start again: cut short here, but only after
  # 10 s, as a start right after the requeue can fail ("Job credential revoked").
  if [ -n "$requeued_at" ] && [ -z "$released" ] && [ $((SECONDS - requeued_at)) -ge 10 ]; then
    say scontrol update JobId="${array}_0" StartTime=now
    scontrol update JobId="${array}_0" StartTime=now || fail "scontrol update StartTime"
    released=yes
  fi
  if [ -z "$cancelled" ] && [ "$(state_of 1)" = "R None" ] && [ "$(runtime_of 1)" -ge 3 ] &&
    [ "$(taps_in array/tasks/task-1.sqlite)" -ge 3 ]; then
    say scancel "${array}_1"
    scancel "${array}_1" || fail "scancel"
    cancelled=yes
  fi
  if [ -n "$cancelled" ] && [ -z "$again" ] && [ -z "$(state_of 1)" ]; then
    [ "$(sqlite3 array/tasks/task-1.sqlite 'select status from run')" = running ] ||
      fail "task 1 was not cancelled midway: $(cat array/logs/task-1.log)"
    say sbatch --parsable --array=1 "$script"
    again=$(sbatch --parsable --array=1 "$script") || fail "sbatch --array=1"
    echo "$again"
  fi
  [ -n "$released" ] && [ -n "$again" ] && [ -z "$queue" ] && break
  if [ -z "$queue" ] && { [ -z "$signalled" ] || [ -z "$cancelled" ]; }; then
    fail "the array ended before tasks 0 and 1 could be interrupted (signalled '$signalled', cancelled '$cancelled')"
  fi
  sleep 0.1
done
printf '%s' "$transcript"
echo "(scancel --batch --signal=USR1 said: $(cat scancel.out))"
scancel_pid=""

# --- How each job ended.
job_state() { scontrol -o show job "$1" | grep -o 'JobState=[A-Z]*\|Restarts=[0-9]*\|ExitCode=[0-9:]*' | tr '\n' ' '; }
say "scontrol -o show job ... | grep -o 'JobState=...|Restarts=...|ExitCode=...'"
for j in "${array}_0" "${array}_1" "${array}_2" "${again}_1"; do
  echo "$j: $(job_state "$j")"
done
[[ "$(job_state "${array}_0")" == "JobState=COMPLETED Restarts=1 ExitCode=0:0 " ]] ||
  fail "task 0 after its requeue: $(job_state "${array}_0")"
[[ "$(job_state "${array}_1")" == "JobState=CANCELLED "* ]] || fail "task 1: $(job_state "${array}_1")"
[[ "$(job_state "${array}_2")" == "JobState=COMPLETED Restarts=0 ExitCode=0:0 " ]] ||
  fail "task 2: $(job_state "${array}_2")"
[[ "$(job_state "${again}_1")" == "JobState=COMPLETED Restarts=0 ExitCode=0:0 " ]] ||
  fail "task 1 submitted again: $(job_state "${again}_1")"
[ "$max_running" -eq 1 ] || fail "--max-parallel 1: $max_running tasks ran at once"
[ -n "$throttled" ] || fail "no task ever waited with reason JobArrayTaskLimit"

say grep -h "'requeueing\|resuming\|CANCELLED\|task . of'" array/logs/task-0.log array/logs/task-1.log
grep -h 'requeueing\|resuming\|CANCELLED\|task . of' array/logs/task-0.log array/logs/task-1.log
grep -q 'checkpointed before its time limit (exit 130); requeueing it' array/logs/task-0.log ||
  fail "task 0 did not requeue itself: $(cat array/logs/task-0.log)"
[ "$(grep -c 'resuming' array/logs/task-0.log)" -eq 1 ] || fail "task 0 did not resume once"
grep -q 'CANCELLED' array/logs/task-1.log || fail "task 1's log has no cancel: $(cat array/logs/task-1.log)"
[ "$(grep -c 'resuming' array/logs/task-1.log)" -eq 1 ] || fail "task 1 did not resume once"
! grep -q 'resuming' array/logs/task-2.log || fail "task 2 resumed, but it never stopped"
for i in 0 1 2; do
  [ "$(sqlite3 "array/tasks/task-$i.sqlite" 'select status, count(*) from run, taps')" = \
    "finished|60" ] || fail "task $i: not 60 taps, finished"
done

# --- Merged into a database that edwardsd serves; over HTTP, equal to `edwards run`.
source "$src/tests/cli/lib.bash"
start_edwardsd server.log --db server.sqlite --grpc 127.0.0.1:0 --http 127.0.0.1:0 --workers 1
say edwards merge --db server.sqlite --label sweep=slurm-test "$here/array/tasks/task-*.sqlite"
e merge --db server.sqlite --label sweep=slurm-test array/tasks/task-*.sqlite | tee merge.txt ||
  fail "merge"
[ "$(grep -c ': merged as jobs/' merge.txt)" -eq 3 ] || fail "merge: $(cat merge.txt)"
wait $refs || fail "the reference runs: $(cat ref*.log)"
refs=""
curl -sfG "http://$http_addr/v1/jobs" --data-urlencode label=sweep=slurm-test > jobs.json ||
  fail "GET /v1/jobs"
/usr/bin/python3 - jobs.json << 'PY' > ids.txt || fail "the merged jobs: $(cat jobs.json)"
import json, sys
jobs = json.load(open(sys.argv[1]))["jobs"]
assert len(jobs) == 3, jobs
for j in jobs:
    assert j["state"] == "SUCCEEDED" and j["taps_done"] == 60, j
    print(j["id"], j["labels"]["sweep_index"])
PY
say "curl -s http://$http_addr/v1/jobs/ID/taps?format=csv | cmp - ref.csv   # for each job"
while read -r id index; do
  curl -sf "http://$http_addr/v1/jobs/$id/taps?format=csv" > "job$index.csv" || fail "taps of job $id"
  cmp "job$index.csv" "ref$index.csv" || fail "job $id (sweep point $index) differs from edwards run"
  echo "jobs/$id (task $index): $(($(wc -l < "job$index.csv") - 1)) taps, equal to edwards run"
done < ids.txt
[ "$(wc -l < ids.txt)" -eq 3 ] || fail "ids: $(cat ids.txt)"
echo "slurm: ok"
