#!/usr/bin/env bash
# The time limit on a real Slurm (tests/cluster/slurm_lib.bash): a task of `edwards emit slurm
# --time 00:02:00 --requeue-margin 60` longer than its limit. Slurm sends it USR1 about a minute
# before the limit (#SBATCH --signal=B:USR1@60); edwards checkpoints, the script requeues the
# task, and it resumes, as often as needed, until it finishes: COMPLETED, never TIMEOUT. A few
# minutes: labelled long (ctest -L long). Slurm's two-minute wait before a requeued job may start
# again is cut short with `scontrol update StartTime=now` (10 s after the requeue).
# Args: BIN_DIR SOURCE_DIR. Exit 77 (skipped) where Slurm cannot run here.
set -euo pipefail
bin=$1
src=$2
source "$src/tests/cluster/slurm_lib.bash"
slurm_require
cleanup() {
  stop_slurm
  rm -rf "$work"
}
trap cleanup EXIT
slurm_init
fail() {
  echo "FAIL: $*" >&2
  for f in log/slurmctld.log log/slurmd.log array/logs/*.log; do
    [ -f "$f" ] && { echo "--- $f (last lines)" >&2; grep -v "pmix\|^tap " "$f" | tail -40 >&2; }
  done
  exit 1
}
say() { echo "\$ $*"; }

# 30 grains, 3000 one-second taps: about 3 minutes of one core, more than a 2-minute limit.
/usr/bin/python3 "$src/tests/cli/tiny_sweep.py" "$src" "Time Limit Test" 3000 100 --single
start_slurm
say "edwards emit slurm scene.json --dir $here/array --time 00:02:00 --requeue-margin 60"
"$bin/edwards" emit slurm scene.json --dir "$here/array" --time 00:02:00 --requeue-margin 60 ||
  fail "emit slurm"
script=$here/array/edwards-array.sbatch
say sbatch --parsable "$script"
job=$(sbatch --parsable "$script") || fail "sbatch"
echo "$job"
deadline=$((SECONDS + 1500))
requeued_at=""
while :; do
  [ $SECONDS -lt $deadline ] || fail "the task did not finish in 1500 s: $(squeue)"
  state=$(scontrol -o show job "${job}_0" | grep -o 'JobState=[A-Z_]* Reason=[A-Za-z]*')
  case "$state" in
  "JobState=PENDING Reason=BeginTime")
    # Not at once: a start right after the requeue can fail ("Job credential revoked").
    if [ -z "$requeued_at" ]; then
      requeued_at=$SECONDS
    elif [ $((SECONDS - requeued_at)) -ge 10 ]; then
      echo "$(date +%T) ${job}_0 $state: scontrol update JobId=${job}_0 StartTime=now"
      scontrol update JobId="${job}_0" StartTime=now || fail "scontrol update"
      requeued_at=""
    fi
    ;;
  JobState=COMPLETED*) break ;;
  JobState=PENDING* | JobState=RUNNING* | JobState=CONFIGURING* | JobState=COMPLETING* | \
    JobState=SIGNALING* | \
    JobState=REQUEUED*) ;;
  *) fail "task 0: $state" ;;
  esac
  sleep 1
done
say scontrol -o show job "${job}_0" "| grep -o 'JobState=...|Restarts=...|TimeLimit=...'"
scontrol -o show job "${job}_0" | grep -o 'JobState=[A-Z]*\|Restarts=[0-9]*\|TimeLimit=[0-9:]*'
say grep -h "'requeueing\|resuming\|DUE TO'" array/logs/task-0.log
grep -h 'requeueing\|resuming\|DUE TO' array/logs/task-0.log
requeues=$(scontrol -o show job "${job}_0" | grep -o 'Restarts=[0-9]*' | cut -d= -f2)
[ "$requeues" -ge 1 ] || fail "never requeued"
[ "$(grep -c 'checkpointed before its time limit (exit 130); requeueing it' array/logs/task-0.log)" -eq \
  "$requeues" ] || fail "the log's requeues differ from the $requeues seen"
[ "$(grep -c 'resuming' array/logs/task-0.log)" -eq "$requeues" ] || fail "not one resume per requeue"
! grep -q 'DUE TO TIME LIMIT' array/logs/task-0.log || fail "the task hit its time limit"
[ "$(sqlite3 array/tasks/task-0.sqlite 'select status, count(*) from run, taps')" = "finished|3000" ] ||
  fail "not 3000 taps, finished"
echo "slurm_time_limit: ok ($requeues requeues)"
