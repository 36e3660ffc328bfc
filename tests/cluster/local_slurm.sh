#!/usr/bin/env bash
# The Slurm job-array recipe (scripts/slurm/) run for real: a single-node Slurm on localhost
# (munged, slurmctld and slurmd with a slurm.conf written here, on ports of their own), a small
# Middlebury-layout dataset, scripts/slurm/submit_eval.sh with N shards and the merge after
# them, and the merged table, CSV and JSON compared with one process's. Every daemon it started
# is stopped on the way out, whatever happens.
#   tests/cluster/local_slurm.sh BUILD_DIR [SCENES] [SHARDS]
# Needs Debian's slurm-wlm and munge (scripts/setup.sh --slurm) and root (the daemons run as it).
# ctest runs it under the label "slurm", outside the default run (README, Clusters).
set -euo pipefail
repo="$(cd "$(dirname "$0")/../.." && pwd)"
build="$(realpath "${1:?give the build directory}")"
scenes="${2:-12}"
shards="${3:-3}"
cogstereo="$build/cogstereo"
for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" > /dev/null || { echo "local_slurm: $tool is missing: run scripts/setup.sh --slurm" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "local_slurm: the daemons run as root here; run it as root" >&2; exit 1; }
[ "$shards" -ge 2 ] && [ "$scenes" -gt "$shards" ] || { echo "local_slurm: give more scenes than shards, and 2 shards or more" >&2; exit 2; }

work="$(mktemp -d /tmp/cogstereo_slurm.XXXXXX)"
export SLURM_CONF="$work/slurm.conf"
stop() {
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -s "$pidfile" ]; then kill "$(cat "$pidfile")" 2> /dev/null || true; fi
  done
  sleep 1
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -s "$pidfile" ]; then kill -9 "$(cat "$pidfile")" 2> /dev/null || true; fi
  done
  if [ "${KEEP:-0}" = 1 ]; then echo "local_slurm: kept $work"; else rm -rf "$work"; fi
}
trap stop EXIT
fail() {
  echo "local_slurm: $*" >&2
  for log in slurmctld slurmd munged; do
    [ -f "$work/$log.log" ] && { echo "--- $log.log (last lines)" >&2; tail -n 15 "$work/$log.log" >&2; }
  done
  exit 1
}

# munge: a key of our own, a socket of our own (not the system's /run/munge).
mkdir -p "$work/state" "$work/spool"
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge.key"
munged --force --key-file="$work/munge.key" --socket="$work/munge.sock" --pid-file="$work/munged.pid" \
  --log-file="$work/munged.log" --seed-file="$work/munge.seed" || fail "munged did not start"

# One node, this machine as slurmd -C sees it (less 512 MB of memory, which slurmd keeps).
node=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]*/NodeName=localhost/' -e 's/ UpTime=.*//')
memory=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<< "$node")
node=$(sed "s/RealMemory=[0-9]*/RealMemory=$((memory - 512))/" <<< "$node")
cat > "$SLURM_CONF" << EOF
ClusterName=cogstereo-test
SlurmctldHost=localhost
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$work/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
# A merge whose array failed is cancelled, not left pending: the wait below ends either way.
SchedulerParameters=kill_invalid_depend
ReturnToService=2
MpiDefault=none
$node State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -i || fail "slurmctld did not start"
slurmd -N localhost || fail "slurmd did not start"
for _ in $(seq 60); do
  state=$(sinfo -h -N -o '%T' 2> /dev/null | head -n 1)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || fail "the node did not come up (state '$state')"

# The dataset, and the run to compare with: one process over every scene.
tree="$work/MiddEval3/trainingQ"
/usr/bin/python3 "$repo/tests/cluster/make_tree.py" "$tree" --scenes "$scenes" --size 64x96
model=(--weights "$repo/weights/bundled/cogstereo-demo.safetensors" --iters 4)
ms_since() { echo $((($(date +%s%N) - $1) / 1000000)); }
start=$(date +%s%N)
"$cogstereo" eval --dataset middlebury --root "$tree" "${model[@]}" --csv "$work/one.csv" --json "$work/one.json" \
  > "$work/one.txt" 2> "$work/one.err" || fail "the one-process run failed: $(cat "$work/one.err")"
single=$(ms_since "$start")

# The job array and its merge, through the documented script; one CPU task each, no GPU here.
start=$(date +%s%N)
jobs=$("$repo/scripts/slurm/submit_eval.sh" --shards "$shards" --dataset middlebury --root "$tree" \
  --results "$work/results" --gpus-per-task 0 --cogstereo "$cogstereo" -- "${model[@]}") || fail "sbatch failed"
read -r _ array _ merge <<< "$jobs"  # "array ID merge ID"
for _ in $(seq 600); do
  [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -o %i)" ] || fail "jobs still queued after 10 minutes: $(squeue)"
wall=$(ms_since "$start")
merge_state=$(scontrol show job "$merge" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
[ -s "$work/results/merged.txt" ] ||
  fail "the merge wrote nothing (job $merge ${merge_state:-gone}): $(cat "$work/results/logs/"*.out 2> /dev/null)"

# The merged table, CSV and JSON are the one run's, bit for bit (timings aside in the JSON).
cmp "$work/one.txt" "$work/results/merged.txt" || fail "the merged table differs from the one-process run's"
cmp "$work/one.csv" "$work/results/merged.csv" || fail "the merged CSV differs from the one-process run's"
untimed() { sed -E 's/"inference_ms": [0-9.]+/"inference_ms": T/' "$1"; }
cmp <(untimed "$work/one.json") <(untimed "$work/results/merged.json") ||
  fail "the merged JSON differs from the one-process run's beyond its timings"
summaries=$(ls "$work/results"/shard-*-of-"$shards".json | wc -l)
[ "$summaries" -eq "$shards" ] || fail "$summaries shard summaries, expected $shards"

# Task 1 killed after its first scene: its summary and its second scene's record are gone. The
# task reruns alone (--tasks 1), runs that one scene, and the merge after it is the same again.
rm "$work/results/shard-1-of-$shards.json" "$work/results/scenes/$(printf %06d $((1 + shards))).json"
mv "$work/results/merged.txt" "$work/first_merge.txt"
start=$(date +%s%N)
jobs=$("$repo/scripts/slurm/submit_eval.sh" --shards "$shards" --tasks 1 --dataset middlebury --root "$tree" \
  --results "$work/results" --gpus-per-task 0 --cogstereo "$cogstereo" -- "${model[@]}") || fail "sbatch failed"
for _ in $(seq 300); do
  [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
  sleep 1
done
rerun=$(ms_since "$start")
cmp "$work/one.txt" "$work/results/merged.txt" || fail "the merge after the rerun differs from the one-process run's"
owned=0  # shard 1's scenes: 1, 1 + shards, ...
for ((i = 1; i < scenes; i += shards)); do owned=$((owned + 1)); done
grep -q "shard 1/$shards ($((owned - 1)) from " "$work/results/logs/shard-1.out" ||
  fail "the rerun task did not reuse its finished scene: $(cat "$work/results/logs/shard-1.out")"
echo "local_slurm: $scenes pairs, $shards shards (job array $array, merge $merge): $wall ms from submitting to" \
  "the merged table; one process: $single ms; task 1 killed and rerun alone, with its merge: $rerun ms"
echo "local_slurm: merged table, CSV and JSON equal the one-process run's, before and after the rerun"
