# shellcheck shell=bash
# shellcheck disable=SC2034  # navmc, python, src and rc are set here for the sourcing script
# Shared by the CLI test scripts in this folder (sourced, not run): strict mode, the folder
# of the python helpers, a temporary work directory removed on exit, the layout check, and
# running navmc on a bad campaign file.
#
# usage, first line of a script:  source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
# Scripts are registered in CMakeLists.txt as  bash SCRIPT.sh NAVMC [PYTHON] [SOURCE_DIR] ...
# where NAVMC is the program under test, PYTHON the interpreter with h5py, numpy and
# matplotlib (CMake's NAVMC_PYTHON, default /usr/bin/python3; never a bare python3 from PATH)
# and SOURCE_DIR the project's source tree. Each script names its own arguments.

set -euo pipefail

# The folder holding this file and the python helpers (check_results_layout.py, ...).
cli_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# navmc_python_src NAVMC PYTHON SOURCE_DIR: names the arguments most scripts take (navmc, python,
# src); PYTHON defaults to /usr/bin/python3.
navmc_python_src() {
  navmc="$1"
  python="${2:-/usr/bin/python3}"
  src="$3"
}

# make_workdir: sets d to a fresh temporary directory, removed when the script exits.
make_workdir() {
  d="$(mktemp -d)"
  trap 'rm -rf "$d"' EXIT
}

# check_layout FILE.h5 (with $python set): the results file passes the documented-layout check (results/README.md).
check_layout() {
  "${python:?}" "$cli_dir/check_results_layout.py" "$1"
}

# run_and_check_layout CAMPAIGN.toml OUT.h5 ARGS... (with navmc and python set): `navmc run` on
# the campaign with ARGS, quietly, into OUT.h5, which must pass the documented-layout check.
run_and_check_layout() {
  local campaign="$1" out="$2"
  shift 2
  "${navmc:?}" run "$campaign" "$@" -o "$out" -q
  check_layout "$out"
}

# run_on_bad_toml TEXT CMD... (after make_workdir): writes TEXT and a newline to $d/bad.toml,
# runs CMD (which names that file) with its stderr kept in $d/err, prints that stderr to stderr
# and sets rc to CMD's exit status, so that a failing CMD does not end the script.
run_on_bad_toml() {
  printf '%s\n' "$1" > "$d/bad.toml"
  shift
  rc=0
  "$@" 2> "$d/err" || rc=$?
  cat "$d/err" >&2
}
