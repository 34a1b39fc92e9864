#!/usr/bin/env bash
# Submits a campaign as a Slurm array of N shards and a merge job that runs after all of them
# succeed (tools/cluster/README.md).
#
# usage: slurm_submit.sh CAMPAIGN.toml OUT.h5 N [navmc run arguments: --runs, --seed, --set ...]
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 CAMPAIGN.toml OUT.h5 N [navmc run arguments]..." >&2
  exit 2
fi
campaign="$1"; out="$2"; n="$3"; shift 3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mkdir -p "$out.parts"
array=$(sbatch --parsable --array="0-$((n - 1))" --job-name="navmc-shards" \
  "$here/slurm_shard.sbatch" "$campaign" "$out" "$n" "$@")
sbatch --dependency="afterok:${array}" --job-name="navmc-merge" "$here/slurm_merge.sbatch" "$out" "$n"
echo "submitted shards ${array} (0-$((n - 1))) and their merge into $out"
