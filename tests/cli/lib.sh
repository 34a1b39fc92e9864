# shellcheck shell=bash
# Shared by the CLI test scripts in this folder (sourced, not run): strict mode, the folder
# of the python helpers, a temporary work directory removed on exit, the layout check.
#
# usage, first line of a script:  source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
# Scripts are registered in CMakeLists.txt as  bash SCRIPT.sh NAVMC [PYTHON] [SOURCE_DIR] ...
# where NAVMC is the program under test, PYTHON the interpreter with h5py, numpy and
# matplotlib (CMake's NAVMC_PYTHON, default /usr/bin/python3; never a bare python3 from PATH)
# and SOURCE_DIR the project's source tree. Each script names its own arguments.

set -euo pipefail

# The folder holding this file and the python helpers (check_results_layout.py, ...).
cli_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# make_workdir: sets d to a fresh temporary directory, removed when the script exits.
make_workdir() {
  d="$(mktemp -d)"
  trap 'rm -rf "$d"' EXIT
}

# check_layout FILE.h5 (with $python set): the results file passes the documented-layout check (results/README.md).
check_layout() {
  "${python:?}" "$cli_dir/check_results_layout.py" "$1"
}
