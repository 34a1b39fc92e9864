#!/usr/bin/env bash
# tools/cluster's Slurm scripts, run here as Slurm would run them (SLURM_ARRAY_TASK_ID set per
# task): three shard tasks, one re-submitted (it resumes and runs nothing), then the merge job;
# the merged file equals one machine's run bit for bit.
#
# usage: cluster_scripts_merge.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

export PATH="$(dirname "$navmc"):$PATH"
args=(--runs 18 --set scenario.duration_s=10 --checkpoint-runs 4 -q)
"$navmc" run "$src/campaigns/paper_case.toml" -o "$d/one.h5" "${args[@]}"
mkdir -p "$d/c.h5.parts"
task() {
  SLURM_ARRAY_TASK_ID=$1 SLURM_CPUS_PER_TASK=2 \
    bash "$src/tools/cluster/slurm_shard.sbatch" "$src/campaigns/paper_case.toml" "$d/c.h5" 3 "${args[@]}"
}
for i in 0 1 2; do task $i; done
# A re-submitted task resumes its whole part: it runs nothing and leaves the file as it is.
before=$(sha256sum < "$d/c.h5.parts/shard_1.h5")
task 1
test "$before" = "$(sha256sum < "$d/c.h5.parts/shard_1.h5")"
test ! -e "$d/c.h5.parts/shard_1.h5.segments"
bash "$src/tools/cluster/slurm_merge.sbatch" "$d/c.h5" 3 > "$d/merge.log"
grep -q "missing        0: none" "$d/merge.log"
"$python" -c "
import sys; sys.path.insert(0, '$cli_dir')
from h5compare import differences
bad, n = differences('$d/one.h5', '$d/c.h5')
print(f'slurm scripts: {n - len(bad)} of {n} datasets identical to one machine')
sys.exit(1 if bad else 0)"
