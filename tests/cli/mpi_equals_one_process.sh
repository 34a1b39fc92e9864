#!/usr/bin/env bash
# navmc run --mpi with 1, 2 and 3 ranks equals one process's file bit for bit; a rank killed
# mid-campaign, then --resume (under MPI, and on one machine), too (mpi_test.py holds the logic).
#
# usage: mpi_equals_one_process.sh NAVMC PYTHON SOURCE_DIR MPIRUN
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
mpirun="$4"
make_workdir

"$python" "$cli_dir/mpi_test.py" "$navmc" "$mpirun" "$src/campaigns/paper_case.toml" "$d"
