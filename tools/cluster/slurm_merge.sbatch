#!/usr/bin/env bash
# Merges the N shards of slurm_submit.sh into OUT.h5 (refused, naming the runs, if any is
# missing: see navmc status) and prints its summary.
#
# usage: sbatch slurm_merge.sbatch OUT.h5 N
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=navmc-merge-%j.log
set -euo pipefail
out="$1"; n="$2"
parts=()
for ((i = 0; i < n; i++)); do parts+=("$out.parts/shard_$i.h5"); done
navmc status "${parts[@]}"
navmc merge "$out" "${parts[@]}"
navmc summarize "$out"
