#!/usr/bin/env bash
# --shard i/N for N = 1, 2, 3, 7 merged equals one machine's file bit for bit; merge refuses
# missing, duplicated and foreign runs; status and --runs-only fill a gap
# (shard_merge_test.py holds the logic).
#
# usage: shards_merge_equal_one_machine.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$python" "$cli_dir/shard_merge_test.py" "$navmc" "$src/campaigns/imu_grade_sweep.toml" "$d"
