#!/usr/bin/env bash
# Kills, then --resume, equal an uninterrupted run bit for bit, with no retry
# (kill_resume_test.py holds the logic; MODE and its options are passed on):
#   random --trials N   kill -9 at seeded random instants
#   sweep --shim LIB    kill just before every K-th call that changes a file
#   sigint              SIGINT stops cleanly, --resume completes
#
# usage: kill_9_then_resume_equals_uninterrupted.sh NAVMC PYTHON SOURCE_DIR MODE [OPTIONS...]
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
shift 3
make_workdir

"$python" "$cli_dir/kill_resume_test.py" "$navmc" "$src/campaigns/paper_case.toml" "$d" "$@"
