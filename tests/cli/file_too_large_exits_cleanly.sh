#!/usr/bin/env bash
# A full disk (a file-size limit, ulimit -f: what ENOSPC/EFBIG does to a write), at a segment
# and at the final assembly: exit 1 with one line naming the results file and "File too
# large" (not the SIGXFSZ signal, nor a crash in HDF5's shutdown at exit), the committed
# segments intact, and --resume after space is freed completes the campaign bit for bit
# (disk_full_test.py holds the logic).
#
# usage: file_too_large_exits_cleanly.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$python" "$cli_dir/disk_full_test.py" "$navmc" "$src/campaigns/paper_case.toml" "$d"
