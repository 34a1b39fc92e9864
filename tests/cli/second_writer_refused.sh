#!/usr/bin/env bash
# A second writer into a running campaign's output is refused and changes nothing; summarize
# and h5py read the committed runs while it runs (second_writer_test.py holds the logic).
#
# usage: second_writer_refused.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$python" "$cli_dir/second_writer_test.py" "$navmc" "$src/campaigns/paper_case.toml" "$d"
