#!/usr/bin/env bash
# Trains the bundled demo model, weights/bundled/cogstereo-demo.safetensors, from nothing on a
# CPU: the synthetic scenes are its only data (no checkpoint can be downloaded here).
#   1. depth pretraining of its monocular branch (dav2-demo)
#   2. stage 1: the IGEV backbone and the Uncertainty Adapter, DAv2 frozen
#   3. stage 2: also UG-SCA, from stage 1's weights
#   4. the same layers again with the BatchNorms frozen: stages 1 and 2 train them on one pair at a
#      time, normalising by that pair's statistics, while inference (the runtime, as upstream IGEV)
#      uses their running averages; the GRU iterations, which refine under the first, make the
#      disparity worse under the second (weights/train/eval_iterations.py measures it). Trained
#      under the statistics it will run with, the network refines.
# Every step checkpoints in RUNS and resumes: run it again after an interruption and it goes on
# from the last checkpoint to the same bits. UNTIL=N stops the stage in progress at step N (a
# session-sized piece) and exports the weights reached so far to RUNS/stage*/cogstereo-demo.safetensors.
#
#   bash weights/train/demo_recipe.sh RUNS        # e.g. runs/demo
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:?usage: demo_recipe.sh RUNS}
# OpenBLAS for this command only, as the benchmarks use it (docs/design.md §5).
py=(env LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3)
until=()
if [ -n "${UNTIL:-}" ]; then until=(--until "$UNTIL"); fi

dav2=$runs/dav2/dav2-demo.safetensors
if [ ! -f "$dav2" ]; then
  "${py[@]}" -m weights.train.pretrain_dav2 --model dav2-demo --steps 600 --out "$runs/dav2" --resume \
    --export "$dav2"
fi

# 96x224 crops of scenes with disparities up to 72 px (Middlebury at quarter size reaches 60),
# DAv2 at about the crop's own scale (98 px high), 8 GRU iterations, BatchNorms learning.
common=(--model cogstereo-demo --data synthetic:1000000 --size 96x224 --max-disparity 96 --synthetic-disparity 72
        --dav2-size 98 --iters 8 --freeze-bn 0 --checkpoint-every 50)
# Whether a stage's checkpoint has reached the end of its schedule.
finished() {
  "${py[@]}" -c "import sys, torch; s = torch.load(sys.argv[1]); sys.exit(s['step'] != s['config']['steps'])" \
    "$1/last.pt" 2>/dev/null
}

stage1=$runs/stage1/cogstereo-demo.safetensors
if ! finished "$runs/stage1"; then
  "${py[@]}" -m weights.train.train "${common[@]}" --stage 1 --steps 2400 --out "$runs/stage1" --resume \
    --dav2 "$dav2" "${until[@]}" --export "$stage1"
  if [ -n "${UNTIL:-}" ]; then exit 0; fi  # UNTIL was stage 1's
fi

stage2=$runs/stage2/cogstereo-demo.safetensors
if ! finished "$runs/stage2"; then
  "${py[@]}" -m weights.train.train "${common[@]}" --stage 2 --steps 300 --out "$runs/stage2" --resume \
    --init "$stage1" "${until[@]}" --export "$stage2"
  if [ -n "${UNTIL:-}" ]; then exit 0; fi  # UNTIL was stage 2's
fi

# New scenes (seeds from 100000), the BatchNorms in eval mode (--freeze-bn 1), the paper's ADDG.
"${py[@]}" -m weights.train.train "${common[@]}" --freeze-bn 1 --seed 100000 --lr 1e-4 --stage 2 --steps 1500 \
  --out "$runs/frozen-bn" --resume --init "$stage2" "${until[@]}" --export "$runs/frozen-bn/cogstereo-demo.safetensors"
