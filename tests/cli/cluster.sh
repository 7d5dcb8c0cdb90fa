#!/usr/bin/env bash
# edwards emit / task / merge: a sweep emitted as a Slurm job array and a Kubernetes Indexed
# Job; the generated array script run here as the array's tasks (concurrent processes, one
# killed with kill -9 and run again, one through JOB_COMPLETION_INDEX); the task files merged
# into a server database, twice and while edwardsd serves it; the merged jobs over HTTP equal
# `edwards run` of each sweep point byte for byte; bad input names what is wrong.
# Args: BIN_DIR SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
work=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill -9 "$pid" 2>/dev/null || true; fi
  local p  # the background scripts and their edwards children
  for p in $(jobs -p); do kill -9 $(ps -o pid= --ppid "$p") "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
cd "$work"
here=$(pwd -P)
fail() { echo "FAIL: $*" >&2; cat server.log >&2 2>/dev/null || true; exit 1; }
e() { "$bin/edwards" "$@"; }

expect_error() {  # EXIT_CODE PATTERN COMMAND...: fails with that code and one line naming PATTERN
  local code=$1 pattern=$2 rc=0
  shift 2
  "$@" > /dev/null 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || fail "$*: exit $rc, expected $code: $(cat err.txt)"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "$*: not one line: $(cat err.txt)"
  grep -q -- "$pattern" err.txt || fail "$*: no '$pattern' in: $(cat err.txt)"
}

taps_in() {  # RUN.sqlite: number of stored taps (0 while the file is being made)
  # -readonly: never create the file (edwards would take an empty one for a start killed at once)
  sqlite3 -readonly -cmd '.timeout 2000' "$1" 'select count(*) from taps' 2>/dev/null || echo 0
}

# 30 grains in a 0.1 m box, 1 s taps (a tenth of a second each), 20 taps. Three sweep points,
# and each point as a scene of its own for the reference runs.
python3 "$src/tests/cli/tiny_sweep.py" "$src" "Cluster Test" 20 2 --bad

# References: each point run plainly, one after the other, while nothing else runs.
for i in 0 1 2; do
  e run "point$i.json" --csv "ref$i.csv" > "ref$i.log" 2>&1 || fail "reference run $i: $(cat "ref$i.log")"
done

# (a) The files for both schedulers.
e emit slurm sweep.json --dir array --max-parallel 2 --time 00:10:00 --mem 1G --partition short \
  > emit.txt || fail "emit slurm"
[ "$(head -1 emit.txt)" = "3 tasks" ] || fail "emit slurm printed: $(cat emit.txt)"
script=array/edwards-array.sbatch
bash -n "$script" || fail "the sbatch script is not bash"
for line in '#SBATCH --array=0-2%2' '#SBATCH --cpus-per-task=1' '#SBATCH --job-name=cluster-test' \
  "#SBATCH --output=$here/array/logs/task-%a.log" '#SBATCH --time=00:10:00' '#SBATCH --mem=1G' \
  '#SBATCH --partition=short'; do
  grep -qxF -- "$line" "$script" || fail "no line '$line' in: $(cat "$script")"
done
grep -qxF 'index=${SLURM_ARRAY_TASK_ID:?is not set: submit this script with sbatch}' "$script" &&
  grep -qF "task $here/array/sweep.json --index \"\$index\" --out-dir $here/array/tasks &" "$script" ||
  fail "the script does not run edwards task: $(cat "$script")"
# With --time, Slurm signals the task --requeue-margin seconds before the limit (default 120).
grep -qxF '#SBATCH --signal=B:USR1@120' "$script" || fail "no --signal line: $(cat "$script")"
e emit slurm sweep.json --dir array --max-parallel 2 --time 2-0 --requeue-margin 0 > /dev/null ||
  fail "emit slurm --requeue-margin 0"
! grep -q '^#SBATCH --signal' "$script" || fail "--requeue-margin 0 still signals: $(cat "$script")"
e emit slurm sweep.json --dir array --max-parallel 2 > /dev/null || fail "emit without --time"
! grep -q '^#SBATCH --signal' "$script" || fail "a --signal line without --time: $(cat "$script")"
expect_error 2 "\-\-requeue-margin 120 s is not shorter than \-\-time 2:00 (120 s)" \
  e emit slurm sweep.json --dir array --time 2:00
expect_error 2 "\-\-time '1h' is not a Slurm time limit" e emit slurm sweep.json --dir array --time 1h
e emit slurm sweep.json --dir array --max-parallel 2 --time 00:10:00 --mem 1G --partition short \
  > /dev/null || fail "emit slurm again"
cmp sweep.json array/sweep.json || fail "array/sweep.json is not a copy of the sweep"
[ -d array/logs ] && [ -d array/tasks ] || fail "no logs/ or tasks/ directory"
e emit slurm sweep.json --dir array --max-parallel 2 > /dev/null || fail "emit again into the same dir"
expect_error 2 "holds another sweep" e emit slurm point0.json --dir array

e emit kubernetes sweep.json --dir kube --image registry.example.org/edwards:test --parallelism 2 \
  --storage-claim edwards-runs > emit-k.txt || fail "emit kubernetes"
[ "$(head -1 emit-k.txt)" = "3 tasks" ] || fail "emit kubernetes printed: $(cat emit-k.txt)"
/usr/bin/python3 - kube/edwards-indexed-job.yaml sweep.json <<'PY' || fail "the Indexed Job manifest"
import json, sys, yaml
config_map, job = list(yaml.safe_load_all(open(sys.argv[1])))
assert config_map["kind"] == "ConfigMap" and config_map["apiVersion"] == "v1", config_map
assert json.loads(config_map["data"]["sweep.json"]) == json.load(open(sys.argv[2]))
assert job["apiVersion"] == "batch/v1" and job["kind"] == "Job", job
spec = job["spec"]
assert spec["completionMode"] == "Indexed" and spec["completions"] == 3, spec
assert spec["parallelism"] == 2 and spec["backoffLimitPerIndex"] == 3, spec
assert "backoffLimit" not in spec, spec  # no Job-wide limit unless --backoff-limit
rules = spec["podFailurePolicy"]["rules"]
assert rules[0] == {"action": "FailIndex",
                    "onExitCodes": {"containerName": "task", "operator": "In", "values": [2, 3]}}
assert rules[1] == {"action": "Ignore",
                    "onPodConditions": [{"type": "DisruptionTarget", "status": "True"}]}
pod = spec["template"]["spec"]
assert pod["restartPolicy"] == "Never", pod
(container,) = pod["containers"]
assert container["image"] == "registry.example.org/edwards:test", container
assert container["command"] == ["edwards", "task", "/sweep/sweep.json", "--out-dir", "/data/tasks"]
mounts = {m["name"]: m["mountPath"] for m in container["volumeMounts"]}
assert mounts == {"sweep": "/sweep", "data": "/data"}, mounts
volumes = {v["name"]: v for v in pod["volumes"]}
assert volumes["sweep"]["configMap"]["name"] == config_map["metadata"]["name"]
assert volumes["data"]["persistentVolumeClaim"]["claimName"] == "edwards-runs"
PY
expect_error 2 "protocol.kind" e emit kubernetes badsweep.json --dir kube2 --image i
expect_error 2 "storage-claim" e emit kubernetes sweep.json --dir kube2 --image i --storage-claim No_Way

# (b) The array's tasks as Slurm would start them: the generated script, SLURM_ARRAY_TASK_ID set.
# Tasks 0 and 1 at once; task 1 killed with kill -9 mid-run, then run again (a requeue).
SLURM_ARRAY_TASK_ID=0 bash "$script" > task0.log 2>&1 &
p0=$!
SLURM_ARRAY_TASK_ID=1 bash "$script" > task1.log 2>&1 &
p1=$!
for _ in $(seq 1 1200); do
  [ "$(taps_in array/tasks/task-1.sqlite)" -ge 3 ] && break
  sleep 0.1
done
# The script runs edwards as its child: kill both, as Slurm kills a job's processes.
kill -9 $p1 $(ps -o pid= --ppid $p1) 2>/dev/null || true  # dead already: the check below says so
wait $p1 2>/dev/null || true
[ "$(sqlite3 array/tasks/task-1.sqlite 'select status from run')" = running ] ||
  fail "task 1 was not killed mid-run: $(cat task1.log)"
cp array/tasks/task-1.sqlite unfinished.sqlite  # for (d); the writer is dead: its WAL is done
[ -f array/tasks/task-1.sqlite-wal ] && cp array/tasks/task-1.sqlite-wal unfinished.sqlite-wal
wait $p0 || fail "task 0: $(cat task0.log)"
SLURM_ARRAY_TASK_ID=1 bash "$script" > task1-again.log 2>&1 || fail "task 1 again: $(cat task1-again.log)"
grep -q "resuming" task1-again.log || fail "task 1 did not resume: $(cat task1-again.log)"
# Task 2 as an Indexed Job's pod runs it (JOB_COMPLETION_INDEX, no --index), after a first
# start that was killed before its first commit and left an empty file.
: > array/tasks/task-2.sqlite
JOB_COMPLETION_INDEX=2 e task array/sweep.json --out-dir array/tasks > task2.log 2>&1 ||
  fail "task 2: $(cat task2.log)"
grep -q "starting over" task2.log || fail "task 2 did not replace the empty file: $(cat task2.log)"
# A finished task run again (a retry) recomputes nothing.
SLURM_ARRAY_TASK_ID=0 bash "$script" > task0-again.log 2>&1 || fail "task 0 again"
grep -q "already finished: 20 taps" task0-again.log || fail "task 0 again: $(cat task0-again.log)"
# Two processes never run one task: the second waits for the first's lock, then finds it done.
flock array/tasks/task-0.lock sleep 1 &
sleep 0.3
SLURM_ARRAY_TASK_ID=0 bash "$script" > task0-locked.log 2>&1 || fail "task 0 behind a lock"
grep -q "running in another process" task0-locked.log && grep -q "already finished" task0-locked.log ||
  fail "task 0 behind a lock: $(cat task0-locked.log)"
for i in 0 1 2; do
  [ "$(sqlite3 "array/tasks/task-$i.sqlite" 'select status, count(*) from run, taps')" = \
    "finished|20" ] || fail "task $i: not 20 taps, finished"
done

# (c) Merge into a fresh server database, then again while edwardsd serves it.
e merge --db server.sqlite array/tasks/task-0.sqlite array/tasks/task-1.sqlite --label run=c1 \
  > merge1.txt || fail "merge: $(cat merge1.txt)"
[ "$(grep -c 'merged as jobs/' merge1.txt)" -eq 2 ] || fail "merge: $(cat merge1.txt)"
source "$src/tests/cli/lib.bash"
start_edwardsd server.log --db server.sqlite --grpc 127.0.0.1:0 --http 127.0.0.1:0 --workers 1
http=$http_addr
e merge --db server.sqlite --label run=c1 array/tasks/task-*.sqlite > merge2.txt ||
  fail "merge while edwardsd runs: $(cat merge2.txt)"
[ "$(grep -c 'already merged as' merge2.txt)" -eq 2 ] && [ "$(grep -c ': merged as' merge2.txt)" -eq 1 ] ||
  fail "second merge: $(cat merge2.txt)"
e merge --db server.sqlite array/tasks/task-*.sqlite > merge3.txt || fail "third merge"
[ "$(grep -c 'already merged as' merge3.txt)" -eq 3 ] || fail "third merge: $(cat merge3.txt)"
[ "$(sqlite3 server.sqlite 'select count(*) from jobs')" -eq 3 ] || fail "duplicated jobs"

version=$(e --version)
curl -sf "http://$http/v1/jobs" > jobs.json || fail "GET /v1/jobs"
/usr/bin/python3 - jobs.json "$version" <<'PY' > ids.txt || fail "the merged jobs: $(cat jobs.json)"
import json, sys
jobs = json.load(open(sys.argv[1]))["jobs"]
assert len(jobs) == 3, jobs
for j in jobs:
    assert j["state"] == "SUCCEEDED", j
    assert j["code_version"] == sys.argv[2], (j["code_version"], sys.argv[2])
    assert j["seed"] == "11", j["seed"]  # uint64: a string in the JSON mapping
    assert j["taps_done"] == 20 and j["summary"]["n"] == 20, j
    assert j["labels"]["source"] == "merge" and j["labels"]["run"] == "c1", j["labels"]
    value = [12, 15, 18][int(j["labels"]["sweep_index"])]
    assert j["scene_name"] == f"Cluster Test-pulse_accel={value}", j["scene_name"]
    print(j["id"], j["labels"]["sweep_index"])
PY
while read -r id index; do
  curl -sf "http://$http/v1/jobs/$id/taps?format=csv" > "job$index.csv" || fail "taps of job $id"
  cmp "job$index.csv" "ref$index.csv" || fail "job $id (sweep point $index) differs from edwards run"
done < ids.txt
[ "$(wc -l < ids.txt)" -eq 3 ] || fail "ids: $(cat ids.txt)"

# (d) Bad input: one line naming what is wrong, nothing changed.
expect_error 2 "SLURM_ARRAY_TASK_ID.*JOB_COMPLETION_INDEX" \
  env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX "$bin/edwards" task sweep.json --out-dir bad
expect_error 2 "\-\-index 3 is out of range: sweep.json has 3 tasks" \
  e task sweep.json --index 3 --out-dir bad
expect_error 2 "SLURM_ARRAY_TASK_ID=7 is out of range.*3 tasks" \
  env SLURM_ARRAY_TASK_ID=7 "$bin/edwards" task sweep.json --out-dir bad
expect_error 2 "SLURM_ARRAY_TASK_ID='-1'" env SLURM_ARRAY_TASK_ID=-1 "$bin/edwards" task sweep.json --out-dir bad
expect_error 2 "another scene" e task point0.json --index 0 --out-dir array/tasks
[ ! -e bad ] || fail "a refused task made its --out-dir"
before=$(sqlite3 server.sqlite .dump | md5sum)
expect_error 1 "merge sweep.json: .*not an SQLite database" e merge --db server.sqlite sweep.json
expect_error 1 "merge unfinished.sqlite: unfinished run" e merge --db server.sqlite unfinished.sqlite
expect_error 1 "merge server.sqlite: .*not an edwards run file" e merge --db server.sqlite server.sqlite
[ "$(sqlite3 server.sqlite .dump | md5sum)" = "$before" ] || fail "a refused merge changed the database"
expect_error 1 "\-\-db array/tasks/task-0.sqlite: .*not an edwardsd store" \
  e merge --db array/tasks/task-0.sqlite unfinished.sqlite

kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[ $rc -eq 0 ] || fail "edwardsd exit $rc after SIGTERM"
echo "cluster: ok"
