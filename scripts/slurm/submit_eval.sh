#!/usr/bin/env bash
# Submits a sharded `cogstereo eval` to Slurm: a job array of N tasks (eval_shard.sbatch, one
# GPU each by default), then the merge, which starts once every task has succeeded
# (--dependency=afterok) and writes RESULTS/merged.{txt,csv,json}, a single run's table, CSV and
# JSON. Prints the two job ids. docs/cluster.md has the whole picture.
#   scripts/slurm/submit_eval.sh --shards 8 --dataset middlebury --root MiddEval3/trainingQ \
#       --results /shared/run1 [--gpus-per-task 1] [--cogstereo PATH] [--partition P] [--tasks 3,5] \
#       -- --weights W.safetensors
# --tasks: rerun only those shards (a Slurm --array list) after they failed or were killed; each
# runs just the scenes it had not finished, and the merge follows them.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cogstereo="$here/../../build/cogstereo"
shards="" dataset="" root="" results="" gpus=1 partition=() tasks=""
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --dataset) dataset="$2"; shift 2 ;;
    --root) root="$2"; shift 2 ;;
    --results) results="$2"; shift 2 ;;
    --gpus-per-task) gpus="$2"; shift 2 ;;
    --cogstereo) cogstereo="$2"; shift 2 ;;
    --partition) partition=(--partition "$2"); shift 2 ;;
    --tasks) tasks="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "submit_eval: unknown option $1" >&2; exit 2 ;;
  esac
done
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]] || [ -z "$dataset" ] || [ -z "$root" ] || [ -z "$results" ]; then
  echo "submit_eval: give --shards N (N >= 1), --dataset, --root and --results" >&2
  exit 2
fi
if ! [[ "$gpus" =~ ^[0-9]+$ ]]; then
  echo "submit_eval: --gpus-per-task must be a whole number, got '$gpus'" >&2
  exit 2
fi
cogstereo="$(realpath "$cogstereo")"
mkdir -p "$results/logs"
results="$(realpath "$results")"
gres=()
if [ "$gpus" -gt 0 ]; then gres=(--gres="gpu:$gpus"); fi
array=$(sbatch --parsable "${partition[@]}" "${gres[@]}" --array="${tasks:-0-$((shards - 1))}" \
  --output="$results/logs/shard-%a.out" \
  --export="ALL,COGSTEREO=$cogstereo,SHARDS=$shards,DATASET=$dataset,ROOT=$(realpath "$root"),RESULTS=$results,EVAL_ARGS=$*" \
  "$here/eval_shard.sbatch")
array="${array%%;*}"  # --parsable prints "jobid[;cluster]"
merge=$(sbatch --parsable "${partition[@]}" --dependency="afterok:$array" --job-name=cogstereo-merge \
  --output="$results/merged.txt" --error="$results/logs/merge.err" \
  --wrap="'$cogstereo' eval --merge '$results' --csv '$results/merged.csv' --json '$results/merged.json'")
echo "array $array merge ${merge%%;*}"
