#!/usr/bin/env bash
# One shard of a campaign, as a task of a Slurm array (submitted by slurm_submit.sh).
# Re-submitting a task resumes its shard: it runs only what an earlier attempt did not commit.
#
# usage: sbatch --array=0-(N-1) slurm_shard.sbatch CAMPAIGN.toml OUT.h5 N [navmc run arguments]...
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=navmc-shard-%A_%a.log
set -euo pipefail
campaign="$1"; out="$2"; n="$3"; shift 3
i="${SLURM_ARRAY_TASK_ID:?run this under sbatch --array}"
part="$out.parts/shard_$i.h5"
resume=()
if [ -e "$part" ] || [ -d "$part.segments" ]; then resume=(--resume); fi
# Slurm sends SIGTERM at the time limit: navmc commits the runs in flight and exits 143.
exec navmc run "$campaign" --shard "$i/$n" -o "$part" -j "${SLURM_CPUS_PER_TASK:-1}" --no-summary "${resume[@]}" "$@"
