#!/usr/bin/env bash
# One shard of an auv-energy sweep per task of a Slurm job array: task K of N runs the
# combinations numbered K-1 modulo N and writes them to $OUT/shard-K. Submitted by submit.sh,
# which also queues the merge (merge.sbatch) to run after every shard has finished.
#SBATCH --job-name=auv-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${SCENARIO:?the scenario file}" "${OUT:?the output directory}"
BIN=${AUV_ENERGY:-auv-energy}
K=$SLURM_ARRAY_TASK_ID
N=$SLURM_ARRAY_TASK_COUNT
# SWEEP_FLAGS: the sweep's axes, e.g. "--launch-window 0,43200,3600 --hotel-w 15,20,30".
# shellcheck disable=SC2086
"$BIN" sweep "$SCENARIO" ${SWEEP_FLAGS:-} --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$K/$N" --out "$OUT/shard-$K"
