#!/usr/bin/env bash
# `export --format snakemake` on a real scheduler (issue 16, item 8): this test starts a
# single-node SLURM cluster of its own (munged, slurmctld and slurmd on this machine, with a
# fresh munge key, config, state and spool in a temporary folder, on two free ports), runs the
# exported Snakefile through it with `snakemake --cluster sbatch` (Debian's snakemake 7.21), and
# checks that
#   - every node rule ran as a SLURM job (one job log per node, each ending in the node's
#     status line), and
#   - the published outputs are byte-identical to a native `run` on another cache.
# Every daemon it started is stopped on exit (trap), and any job still queued is cancelled.
# Skips, saying why, only when a SLURM or munge program is missing or the cluster does not come
# up (the daemons' last log lines are printed).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
for p in munged slurmctld slurmd sbatch sinfo squeue scancel snakemake; do
  command -v "$p" > /dev/null || {
    echo "SKIP: $p is not installed (scripts/setup installs slurm-wlm, munge and snakemake)"
    exit 0
  }
done
tmp="$(mktemp -d)"
chmod 755 "$tmp"
pids=()
cleanup() {
  scancel --quiet --full --user="$(id -un)" 2> /dev/null || true
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  chmod -R u+w "$tmp" 2> /dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$tmp"

# --- The cluster. -------------------------------------------------------------------------
mkdir -p munge_key munge_run state spool log jobs
chmod 700 munge_key
head -c 1024 /dev/urandom > munge_key/munge.key
chmod 400 munge_key/munge.key
munged -F -f --socket="$tmp/munge_run/socket" --key-file="$tmp/munge_key/munge.key" \
  --log-file="$tmp/log/munged.log" --pid-file="$tmp/munge_run/munged.pid" \
  --seed-file="$tmp/munge_run/seed" > "$tmp/log/munged.out" 2>&1 &
pids+=($!)
read -r port1 port2 < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host=$(hostname -s)
cat > slurm.conf <<CONF
ClusterName=relighttest
SlurmctldHost=$host
SlurmctldPort=$port1
SlurmdPort=$port2
AuthType=auth/munge
AuthInfo=socket=$tmp/munge_run/socket
CredType=cred/munge
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=30
KillWait=5
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=relight Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
cannot_start() {
  echo "SKIP: SLURM cannot start on this machine: $*"
  for f in log/munged.out log/slurmctld.out log/slurmd.out log/slurmctld.log log/slurmd.log; do
    [ -s "$f" ] && { echo "--- $f"; tail -n 5 "$f"; }
  done
  exit 0
}
for _ in $(seq 50); do [ -S "$tmp/munge_run/socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge_run/socket" ] || cannot_start "munged made no socket"
slurmctld -D -f "$SLURM_CONF" > "$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2> /dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.2
done
[ "$state" = "idle" ] || cannot_start "the node is '${state:-unreachable}' after 20 s, not idle"
echo "SLURM up: node $host idle (slurmctld port $port1, slurmd port $port2)"

# --- The workflow: one small capture, one env map. -----------------------------------------
"$bin" synth --kind light_stage --lights 16 --size 32x24 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"
sed -e "s#envmaps: \[envmaps/tiny_sky.hdr\]#envmaps: [$src/pipelines/envmaps/tiny_sky.hdr]#" \
  -e 's/rotations: 24/rotations: 2/' -e 's/video: auto/video: false/' \
  "$src/pipelines/light_stage.yaml" > "$tmp/ls.yaml"
grep -q "rotations: 2" "$tmp/ls.yaml" || fail "could not set 2 rotations"
"$bin" run "$tmp/ls.yaml" --capture "$tmp/cap/capture.yaml" --cache "$tmp/ncache" \
  --out "$tmp/native" > "$tmp/native.log" 2>&1 || { cat "$tmp/native.log"; fail "native run"; }
nodes=$(grep -o '^ran [0-9]* of [0-9]*' "$tmp/native.log" | awk '{print $4}')
"$bin" export "$tmp/ls.yaml" --capture "$tmp/cap/capture.yaml" --cache "$tmp/scache" \
  --out "$tmp/smk" --format snakemake > "$tmp/Snakefile" || fail "export"
name=$(sed -n 's/^capture: *//p' "$tmp/cap/capture.yaml")
rules=$(grep -c '^rule n_' "$tmp/Snakefile")
[ "$rules" = "$nodes" ] || fail "$rules node rules for $nodes nodes"
t0=$(date +%s.%N)
snakemake -s "$tmp/Snakefile" -d "$tmp/wd" --jobs 4 --latency-wait 30 \
  --cluster "sbatch --parsable --cpus-per-task=1 --output=$tmp/jobs/%j.out" \
  --cluster-cancel scancel > "$tmp/smk.log" 2>&1 || {
  tail -n 40 "$tmp/smk.log"
  for f in "$tmp"/jobs/*.out; do echo "--- $f"; tail -n 10 "$f"; done
  fail "snakemake --cluster sbatch"
}
t1=$(date +%s.%N)

# Every node rule ran as a SLURM job: one job log per node rule, each with the node's
# status line ("[1/1] KIND ID T s" from run --node).
jobs=$(ls "$tmp/jobs" | wc -l)
[ "$jobs" -ge "$rules" ] || fail "$jobs SLURM jobs for $rules node rules"
ran=$(cat "$tmp"/jobs/*.out | grep -c '^\[1/1\] ' || true)
[ "$ran" -ge "$rules" ] || fail "$ran node status lines in the SLURM job logs for $rules rules"
diff -r -x run.json -x report.html "$tmp/native" "$tmp/smk/$name" > "$tmp/diff.txt" ||
  { head -n 20 "$tmp/diff.txt"; fail "the SLURM run's outputs differ from a native run"; }
[ -s "$tmp/smk/$name/frames/tiny_sky/0001.exr" ] || fail "no frame 0001 from the SLURM run"
awk -v a="$t0" -v b="$t1" -v r="$rules" -v j="$jobs" \
  'BEGIN { printf "snakemake --cluster sbatch: %d node rules as %d SLURM jobs in %.1f s; outputs identical to a native run\n", r, j, b - a }'
echo "ok"
