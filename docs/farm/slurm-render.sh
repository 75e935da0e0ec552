#!/bin/bash
# A Slurm job array that renders one frame range in shards: one array task per shard.
#
#   sbatch --array=0-7 docs/farm/slurm-render.sh scene.glb frames/f.png 0..240
#
# Every task renders its share (`--shard auto` reads SLURM_ARRAY_TASK_ID and the array's
# size from the environment Slurm sets) into a folder all nodes see. Rerunning the array, or
# single tasks of it (`sbatch --array=3 ...`), finishes what a killed or preempted task left
# (`--resume` skips complete frames; no truncated PNG is ever under a final name).
# When all tasks are done: `kinema farm-report frames/`.
#SBATCH --job-name=kinema-render
#SBATCH --cpus-per-task=2
#SBATCH --output=kinema-render-%A_%a.log
#SBATCH --requeue
set -euo pipefail
scene=${1:?scene file}
out=${2:?output, e.g. frames/f.png}
frames=${3:?frame range, e.g. 0..240}
shift 3
mkdir -p "$(dirname "$out")"
# One tracing thread per CPU Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
exec "${KINEMA:-kinema}" render "$scene" --out "$out" --frames "$frames" --shard auto --resume "$@"
