#!/usr/bin/env bash
# Runs a sweep as a Slurm job array of SHARDS tasks, then merges it:
#   SCENARIO=examples/tidal-out-and-back.toml OUT=/scratch/sweep SHARDS=8 \
#   SWEEP_FLAGS="--launch-window 0,43200,3600 --hotel-w 15,20,30" examples/slurm/submit.sh
# The merged result is in $OUT/merged (sweep.csv, summary.csv, summary.json). With WAIT=1 the
# script waits for the merge and exits with its status. AUV_ENERGY names the binary if it is
# not on the PATH of the compute nodes; OUT must be on a file system they share.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
: "${SCENARIO:?the scenario file}" "${OUT:?the output directory}"
SHARDS=${SHARDS:-4}
export SCENARIO OUT SWEEP_FLAGS="${SWEEP_FLAGS:-}" AUV_ENERGY="${AUV_ENERGY:-auv-energy}"
mkdir -p "$OUT"
cd "$OUT"
array=$(sbatch --parsable --array="1-$SHARDS" --export=ALL "$here/sweep-array.sbatch")
wait_flag=()
if [ "${WAIT:-0}" = 1 ]; then wait_flag=(--wait); fi
sbatch --parsable "${wait_flag[@]}" --dependency="afterok:${array%%;*}" --kill-on-invalid-dep=yes \
    --export=ALL "$here/merge.sbatch"
