#!/usr/bin/env bash
# Runs a campaign as one shard per host with GNU parallel over ssh, then merges here
# (tools/cluster/README.md). Every host must see the same paths and have the same navmc build.
# Run it again after a failure: each shard resumes what it committed.
#
# usage: parallel_shards.sh CAMPAIGN.toml OUT.h5 "HOST1 HOST2 ..." [navmc run arguments]...
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 CAMPAIGN.toml OUT.h5 \"HOST...\" [navmc run arguments]..." >&2
  exit 2
fi
campaign="$(realpath "$1")"; out="$(realpath -m "$2")"; read -r -a hosts <<< "$3"; shift 3
n=${#hosts[@]}
mkdir -p "$out.parts"
logins=$(IFS=,; echo "${hosts[*]/#/1/}")  # one job at a time per host
extra=$(printf ' %q' "$@")
seq 0 $((n - 1)) | parallel --sshlogin "$logins" --halt never --line-buffer \
  "part=$out.parts/shard_{}.h5; r=; { [ -e \$part ] || [ -d \$part.segments ]; } && r=--resume; \
   cd $(printf %q "$PWD") && navmc run $(printf %q "$campaign") --shard {}/$n -o \$part --no-summary \$r$extra"
parts=()
for ((i = 0; i < n; i++)); do parts+=("$out.parts/shard_$i.h5"); done
navmc status "${parts[@]}"
navmc merge "$out" "${parts[@]}"
