#!/usr/bin/env bash
# SIGINT during `navmc run` with overrides: the resume hint repeats them and resumes to an
# uninterrupted file (sigint_hint_test.py holds the logic).
#
# usage: sigint_hint_resumes.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$python" "$cli_dir/sigint_hint_test.py" "$navmc" "$src/campaigns/paper_case.toml" "$d"
