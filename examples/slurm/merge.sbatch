#!/usr/bin/env bash
# Joins the shards of a sweep (run by sweep-array.sbatch) into $OUT/merged: exactly what one
# `auv-energy sweep` process would have written.
#SBATCH --job-name=auv-sweep-merge
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${OUT:?the output directory}"
BIN=${AUV_ENERGY:-auv-energy}
"$BIN" sweep-merge "$OUT"/shard-* --out "$OUT/merged"
