#!/usr/bin/env bash
# One task of a Slurm job array: shard $SLURM_ARRAY_TASK_ID of $SHARDS of a `cogstereo eval`
# over a dataset, its scene results kept in $RESULTS (docs/cluster.md). submit_eval.sh submits
# it as --array=0-(N-1) with the merge after it; by hand:
#   sbatch --array=0-7 --gres=gpu:1 --export=ALL,COGSTEREO=/opt/cogstereo/bin/cogstereo,SHARDS=8,\
#     DATASET=kitti2015,ROOT=/data/kitti15/training,RESULTS=/shared/run1,EVAL_ARGS="--weights w.safetensors" \
#     scripts/slurm/eval_shard.sbatch
# SHARDS, not SLURM_ARRAY_TASK_COUNT: a rerun of task I alone (--array=I) is still shard I of N,
# and runs only the scenes the killed task had not finished. EVAL_ARGS may not hold commas
# (sbatch --export splits on them). COGSTEREO_CACHE_DIR on shared storage lets every task reuse
# the pipelines the first one compiled.
#SBATCH --job-name=cogstereo-eval
#SBATCH --ntasks=1
set -euo pipefail
: "${COGSTEREO:?set COGSTEREO to the cogstereo command}" "${DATASET:?set DATASET}" "${ROOT:?set ROOT}"
: "${RESULTS:?set RESULTS to the results directory}" "${SHARDS:?set SHARDS to the number of shards}"
: "${SLURM_ARRAY_TASK_ID:?run this as a job array task}"
# EVAL_ARGS holds further eval options (--weights W --iters N ...), split on spaces.
read -r -a extra <<< "${EVAL_ARGS:-}"
exec "$COGSTEREO" eval --dataset "$DATASET" --root "$ROOT" --results "$RESULTS" \
  --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" "${extra[@]}"
