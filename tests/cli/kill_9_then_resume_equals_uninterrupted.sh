#!/usr/bin/env bash
# kill -9 partway through a campaign, then --resume, equals an uninterrupted run bit for bit;
# SIGINT stops cleanly (kill_resume_test.py holds the logic).
#
# usage: kill_9_then_resume_equals_uninterrupted.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$python" "$cli_dir/kill_resume_test.py" "$navmc" "$src/campaigns/paper_case.toml" "$d"
