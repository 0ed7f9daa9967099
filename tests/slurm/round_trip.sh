#!/usr/bin/env bash
# The Slurm round trip, for real: starts a private single-node Slurm cluster (munged, slurmctld and
# slurmd on this machine, own key, socket, ports and state, all in a temporary folder), submits an
# emitted sweep with the sbatch command that navcal printed, waits for the job array, merges it and
# checks that the merged results.csv is byte-identical to a local run of the same sweep.
#
#   tests/slurm/round_trip.sh NAVCAL SWEEP.yaml     the round trip
#   tests/slurm/round_trip.sh --smoke-only          only the cluster and a stand-in job array
#
# Exit 0: passed. 77: skipped, with one line "skipped: slurmd cannot run here: <reason>" (not
# root, or Debian's slurmctld/slurmd/slurm-client/munge are not installed). 1: failed, with the
# reason and the tail of the daemons' logs. NAVCAL_SLURM_KEEP=1 keeps the temporary folder.
# NAVCAL_SLURM_WAIT_S bounds the wait for each job array (default 240 s).
set -euo pipefail

smoke_only=0
if [ "${1:-}" = --smoke-only ]; then
  smoke_only=1
elif [ $# -eq 2 ]; then
  navcal=$(realpath "$1")
  sweep=$(realpath "$2")
else
  echo "usage: $0 NAVCAL SWEEP.yaml | $0 --smoke-only" >&2
  exit 2
fi
wait_s=${NAVCAL_SLURM_WAIT_S:-240}

skip() {
  echo "skipped: slurmd cannot run here: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "not root (slurmd must run as root to start job steps)"
export PATH=$PATH:/usr/sbin:/sbin
for tool in munged mungekey munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel python3; do
  command -v "$tool" >/dev/null 2>&1 ||
    skip "$tool not installed (scripts/install-deps.sh installs slurmctld slurmd slurm-client munge)"
done
if [ $smoke_only -eq 0 ]; then
  [ -x "$navcal" ] || { echo "FAIL: $navcal is not an executable" >&2; exit 1; }
  [ -f "$sweep" ] || { echo "FAIL: $sweep does not exist" >&2; exit 1; }
fi

# Nothing of a surrounding Slurm (this test may itself run inside a job) reaches the private one.
while read -r var; do unset "$var"; done < <(compgen -e | grep -E '^(SLURM|SBATCH|SALLOC|SRUN|SQUEUE|SINFO|SCONTROL)_' || true)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/navcal-slurm.XXXXXX")
chmod 0700 "$tmp"
mkdir -p "$tmp"/munge "$tmp"/ctld "$tmp"/spool "$tmp"/log "$tmp"/run
munged_pid="" ctld_pid="" slurmd_pid=""

stop_pid() { # stop_pid PID: SIGTERM, up to 10 s, then SIGKILL; only a process this script started
  local pid=$1
  [ -n "$pid" ] || return 0
  kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}
cleanup() {
  local rc=$?
  set +e
  if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2>/dev/null; then
    # Jobs of this private cluster still queued or running: cancel them so that no slurmstepd
    # outlives the cluster.
    if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
      scancel --full -u root 2>/dev/null
      for _ in $(seq 100); do
        [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  stop_pid "$slurmd_pid"
  stop_pid "$ctld_pid"
  stop_pid "$munged_pid"
  if [ "${NAVCAL_SLURM_KEEP:-0}" = 1 ]; then
    echo "kept $tmp" >&2
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

logs_tail() { # the daemons' logs (their stderr only where the log file is empty: a failed start)
  local name
  for name in munged slurmctld slurmd; do
    if [ -s "$tmp/log/$name.log" ]; then
      echo "--- tail of $name.log ---" >&2
      tail -n 15 "$tmp/log/$name.log" >&2
    elif [ -s "$tmp/log/$name.stderr" ]; then
      echo "--- tail of $name's stderr ---" >&2
      grep -v "Unauthorized credential for client" "$tmp/log/$name.stderr" | tail -n 15 >&2
    fi
  done
}
fail() {
  echo "FAIL: $*" >&2
  logs_tail
  exit 1
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# --- munge: own key, socket, pid, log and seed files -----------------------------------------
mungekey --create --keyfile="$tmp/munge/munge.key" >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge/munge.key"
socket=$tmp/munge/munge.socket
# --force: munged refuses root and a socket folder under a world-writable /tmp otherwise.
munged --foreground --force --socket="$socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munged.seed" >"$tmp/log/munged.stderr" 2>&1 &
munged_pid=$!
for _ in $(seq 100); do
  [ -S "$socket" ] && break
  kill -0 "$munged_pid" 2>/dev/null || fail "munged exited at start"
  sleep 0.1
done
[ -S "$socket" ] || fail "munged did not create its socket $socket in 10 s"
munge --socket="$socket" -n | unmunge --socket="$socket" >/dev/null 2>&1 ||
  fail "munge credential round trip through $socket failed"

# --- slurm.conf --------------------------------------------------------------------------------
node=$(hostname -s)
cpus=$(nproc)
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
export SLURM_CONF=$tmp/slurm.conf
: >"$tmp/plugstack.conf"
cat >"$SLURM_CONF" <<EOF
# A private single-node cluster for navcal's Slurm round trip test.
ClusterName=navcaltest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# Start the next array tasks as soon as a CPU frees (the default delays batch scheduling by 3 s).
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
SlurmdParameters=config_overrides
StateSaveLocation=$tmp/ctld
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$tmp/plugstack.conf
MailProg=/bin/true
TmpFS=$tmp
MinJobAge=600
InactiveLimit=0
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus RealMemory=256 State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# --- slurmctld and slurmd in the foreground of background jobs, so their PIDs are ours ---------
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/log/slurmctld.stderr" 2>&1 &
ctld_pid=$!
for _ in $(seq 100); do
  scontrol ping 2>/dev/null | grep -q UP && break
  kill -0 "$ctld_pid" 2>/dev/null || fail "slurmctld exited at start"
  sleep 0.1
done
scontrol ping 2>/dev/null | grep -q UP || fail "slurmctld did not answer scontrol ping in 10 s"
slurmd -D -f "$SLURM_CONF" -N "$node" >"$tmp/log/slurmd.stderr" 2>&1 &
slurmd_pid=$!
state=""
for _ in $(seq 300); do
  state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  kill -0 "$slurmd_pid" 2>/dev/null || fail "slurmd exited at start"
  sleep 0.1
done
[ "$state" = idle ] || fail "node $node is '$state', not idle, 30 s after slurmd started"
echo "cluster up: node $node ($cpus CPUs) idle, slurmctld port $ctld_port, slurmd port $slurmd_port"

# wait_array JOBID: polls until no task of the array is queued or running, then checks that every
# task completed with exit code 0.
wait_array() {
  local job=$1 start=$SECONDS records bad task state code output
  while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
    [ $((SECONDS - start)) -lt "$wait_s" ] ||
      fail "job $job still queued or running after $wait_s s: $(squeue -j "$job" 2>&1 | tr '\n' ';')"
    kill -0 "$slurmd_pid" 2>/dev/null || fail "slurmd died while job $job ran"
    sleep 0.5
  done
  # One "TASK STATE EXIT STDOUT" line per array task.
  records=$(scontrol -o show job "$job" 2>/dev/null | tr ' ' '\n' | awk -F= '
    $1 == "JobId" { if (n++) print t, s, e, o; t = "-"; s = e = o = "?" }
    $1 == "ArrayTaskId" { t = $2 } $1 == "JobState" { s = $2 } $1 == "ExitCode" { e = $2 }
    $1 == "StdOut" { o = $2 } END { if (n) print t, s, e, o }')
  [ -n "$records" ] || fail "scontrol knows no job $job after it left the queue"
  bad=$(echo "$records" | awk '$2 != "COMPLETED" || $3 != "0:0"')
  if [ -n "$bad" ]; then
    while read -r task state code output; do
      echo "task $task of job $job: $state, exit code $code; its output $output:" >&2
      tail -n 10 "$output" 2>/dev/null | sed 's/^/  /' >&2
    done <<<"$bad"
    fail "job $job: $(echo "$bad" | wc -l) of $(echo "$records" | wc -l) array tasks did not complete with exit code 0"
  fi
  echo "job $job: $(echo "$records" | wc -l) array tasks COMPLETED in $((SECONDS - start)) s"
}

# --- a stand-in job array of trivial tasks: proves the cluster runs arrays ---------------------
mkdir -p "$tmp/smoke"
cat >"$tmp/smoke/array.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=navcal-smoke
#SBATCH --array=0-3
#SBATCH --output=$tmp/smoke/task-%a.log
echo "task \$SLURM_ARRAY_TASK_ID on \$(hostname -s)" >"$tmp/smoke/out-\$SLURM_ARRAY_TASK_ID.txt"
env >"$tmp/smoke/env-\$SLURM_ARRAY_TASK_ID.txt"
EOF
out=$(sbatch "$tmp/smoke/array.sbatch" 2>&1) || fail "sbatch of the stand-in array failed: $out"
job=$(echo "$out" | sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p')
[ -n "$job" ] || fail "sbatch printed no job id: $out"
wait_array "$job"
for t in 0 1 2 3; do
  grep -qx "task $t on $node" "$tmp/smoke/out-$t.txt" 2>/dev/null ||
    fail "stand-in task $t wrote no output ($tmp/smoke/out-$t.txt)"
done
# The submitting shell's environment reaches the tasks (sbatch's default --export=ALL): the
# sanitizer options of an ASan build among it, so that its tasks use scripts/lsan.supp too.
for var in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS MESA_SHADER_CACHE_DIR; do
  [ -n "${!var+set}" ] || continue
  grep -qxF "$var=${!var}" "$tmp/smoke/env-0.txt" || fail "$var did not reach the array tasks"
done
echo "stand-in array: 4 tasks ran on $node"
if [ $smoke_only -eq 1 ]; then
  echo "passed: cluster smoke test"
  exit 0
fi

# --- the emitted sweep through Slurm ----------------------------------------------------------
D=$tmp/slurm-sweep
L=$tmp/local-sweep
emit_out=$("$navcal" sweep "$sweep" --out "$D" --emit slurm --partition debug --array-throttle 2 2>&1) ||
  fail "navcal sweep --emit slurm failed: $emit_out"
[ -s "$D/jobs.txt" ] || fail "emit wrote no $D/jobs.txt"
[ -s "$D/sweep.sbatch" ] || fail "emit wrote no $D/sweep.sbatch"
njobs=$(wc -l <"$D/jobs.txt")
cmd=$(echo "$emit_out" | grep -E '^[[:space:]]*sbatch[[:space:]]' | head -n 1)
[ -n "$cmd" ] || fail "navcal sweep --emit slurm printed no sbatch command: $emit_out"
echo "emitted $njobs jobs; running: $cmd"
# The printed command, as a user would paste it into a shell (with SLURM_CONF of this cluster).
out=$(cd "$tmp" && bash -c "$cmd" 2>&1) || fail "the printed sbatch command failed: $out"
job=$(echo "$out" | sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p')
[ -n "$job" ] || fail "sbatch printed no job id: $out"
wait_array "$job"
ntasks=$(scontrol -o show job "$job" | wc -l)
[ "$ntasks" -eq "$njobs" ] || fail "job $job ran $ntasks tasks for $njobs lines of jobs.txt"

# Every task wrote its own result and log, before anything merged them.
nresults=$(find "$D/jobs" -name '*.json' 2>/dev/null | wc -l)
nlogs=$(find "$D/logs" -name "${job}_*.log" 2>/dev/null | wc -l)
[ "$nresults" -eq "$njobs" ] || fail "the array left $nresults result files in $D/jobs for $njobs jobs"
[ "$nlogs" -eq "$njobs" ] || fail "the array left $nlogs logs in $D/logs for $njobs jobs"
[ ! -e "$D/results.csv" ] || fail "$D/results.csv exists before sweep-merge"

# A lost job: the merge names it and fails, a resubmission of that one array task (as
# docs/sweeps.md advises) brings it back.
lost=$(find "$D/jobs" -name '*.json' | sort | sed -n 2p)
lost_id=$(basename "$lost" .json)
rm "$lost"
if merge_out=$("$navcal" sweep-merge "$D" 2>&1); then
  fail "sweep-merge exited 0 with job $lost_id missing: $merge_out"
fi
grep -q "$lost_id" <<<"$merge_out" || fail "sweep-merge did not name the missing job $lost_id: $merge_out"
out=$(cd "$tmp" && sbatch --array=1 "$D/sweep.sbatch" 2>&1) || fail "resubmitting task 1 failed: $out"
job2=$(echo "$out" | sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p')
[ -n "$job2" ] || fail "sbatch printed no job id: $out"
wait_array "$job2"
[ -s "$lost" ] || fail "the resubmitted task 1 did not write $lost"

merge_out=$("$navcal" sweep-merge "$D" 2>&1) || fail "navcal sweep-merge failed: $merge_out"
[ -s "$D/results.csv" ] || fail "sweep-merge wrote no $D/results.csv"
[ -s "$D/summary.html" ] || fail "sweep-merge wrote no $D/summary.html"

start=$SECONDS
local_out=$("$navcal" sweep "$sweep" --out "$L" --jobs 2 2>&1) || fail "local navcal sweep failed: $local_out"
echo "local run: $((SECONDS - start)) s"
if ! cmp "$D/results.csv" "$L/results.csv"; then
  diff "$D/results.csv" "$L/results.csv" | head -n 20 >&2
  fail "merged results.csv differs from the local run's"
fi
rows=$(($(wc -l <"$D/results.csv") - 1))
echo "passed: $njobs jobs through Slurm (job $lost_id lost and resubmitted), merged results.csv ($rows rows) equals the local run's"
