# Sourced by tests/cluster/slurm*.sh (not a test itself): a one-node Slurm started here, in a
# temporary folder with its own munge key and socket, ports, state, spool and logs; loopback only.
#   slurm_require        exit 77 (skipped) unless Slurm can run here (root, the programs)
#   slurm_init           makes and enters the folder: sets work, here, SLURM_CONF
#   start_slurm          munged, slurmctld, slurmd; waits until the node is idle
#   stop_slurm           cancels the jobs, then stops every daemon it started, by pid
# The caller defines fail and calls stop_slurm from its EXIT trap. No accounting storage (no
# slurmdbd, so no sacct): ended jobs stay in `scontrol show job` for MinJobAge (10 minutes).
PATH=$PATH:/usr/sbin:/sbin
munge_pid="" ctld_pid="" slurmd_pid=""

slurm_require() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "SKIP: slurmd must run as root to start jobs (uid $(id -u))"
    exit 77
  fi
  local c
  for c in munged mungekey slurmctld slurmd sbatch squeue scontrol scancel sinfo sqlite3 curl; do
    if ! command -v "$c" > /dev/null; then
      echo "SKIP: no $c (scripts/setup installs slurm-wlm, munge, sqlite3, curl)"
      exit 77
    fi
  done
}

slurm_init() {
  work=$(mktemp -d)
  chmod 755 "$work"  # munged wants every directory above its socket searchable by all
  cd "$work"
  here=$(pwd -P)
  export SLURM_CONF=$here/slurm.conf
}

stop_pid() {  # PID: TERM, then KILL after 10 s
  kill -TERM "$1" 2> /dev/null || return 0
  for _ in $(seq 1 100); do
    kill -0 "$1" 2> /dev/null || { wait "$1" 2> /dev/null || true; return 0; }
    sleep 0.1
  done
  kill -KILL "$1" 2> /dev/null || true
  wait "$1" 2> /dev/null || true
}

free_ports() {  # N free TCP ports on the loopback
  /usr/bin/python3 - "$1" << 'PY'
import socket, sys
socks = [socket.socket() for _ in range(int(sys.argv[1]))]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in socks))
PY
}

start_slurm() {
  mkdir -m 700 munge
  mkdir -m 755 run
  mkdir log state spool
  mungekey -c -k munge/munge.key
  munged -F --socket="$here/run/munge.socket" --key-file="$here/munge/munge.key" \
    --log-file="$here/log/munged.log" --pid-file="$here/run/munged.pid" \
    --seed-file="$here/munge/munged.seed" > log/munged.out 2>&1 &
  munge_pid=$!
  for _ in $(seq 1 100); do [ -S run/munge.socket ] && break; sleep 0.1; done
  [ -S run/munge.socket ] || fail "munged did not start: $(cat log/munged.out)"

  # The daemons bind to the address the host name resolves to (NoInAddrAny for slurmd,
  # NoCtldInAddrAny for slurmctld), not to 0.0.0.0; every client connects to 127.0.0.1.
  read -r ctld_port slurmd_port < <(free_ports 2)
  host=$(hostname -s)
  cat > slurm.conf << CONF
ClusterName=edwardstest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$here/run/munge.socket
CredType=cred/munge
StateSaveLocation=$here/state
SlurmdSpoolDir=$here/spool
SlurmctldPidFile=$here/run/slurmctld.pid
SlurmdPidFile=$here/run/slurmd.pid
SlurmctldLogFile=$here/log/slurmctld.log
SlurmdLogFile=$here/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
KillWait=10
InactiveLimit=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  slurmctld -D -f "$SLURM_CONF" > log/slurmctld.out 2>&1 &
  ctld_pid=$!
  slurmd -D -f "$SLURM_CONF" > log/slurmd.out 2>&1 &
  slurmd_pid=$!
  for _ in $(seq 1 300); do
    [ "$(sinfo -h -o %T 2> /dev/null || true)" = idle ] && break
    kill -0 "$ctld_pid" 2> /dev/null && kill -0 "$slurmd_pid" 2> /dev/null ||
      fail "a Slurm daemon exited: $(cat log/slurmctld.out log/slurmd.out)"
    sleep 0.1
  done
  [ "$(sinfo -h -o %T)" = idle ] || fail "the node is not idle: $(sinfo)"
}

stop_slurm() {
  if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2> /dev/null; then
    # The jobs first: their processes would outlive slurmd.
    local ids
    ids=$(squeue -h -o %A 2> /dev/null || true)
    # shellcheck disable=SC2086 # job ids are words
    [ -z "$ids" ] || scancel $ids 2> /dev/null || true
    for _ in $(seq 1 100); do
      [ -z "$(squeue -h -o %A 2> /dev/null || true)" ] && break
      sleep 0.1
    done
  fi
  # A job process left behind (a daemon died first): ours by its SLURM_CONF, killed by pid.
  local p
  for p in /proc/[0-9]*; do
    if tr '\0' '\n' 2> /dev/null < "$p/environ" | grep -qxF "SLURM_CONF=$SLURM_CONF" &&
      tr '\0' '\n' 2> /dev/null < "$p/environ" | grep -q '^SLURM_JOB_ID='; then
      kill -KILL "${p#/proc/}" 2> /dev/null || true
    fi
  done
  for p in "$slurmd_pid" "$ctld_pid" "$munge_pid"; do
    if [ -n "$p" ]; then stop_pid "$p"; fi
  done
  munge_pid="" ctld_pid="" slurmd_pid=""
}
