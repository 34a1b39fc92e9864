#!/usr/bin/env bash
# A results file that outgrows the file-size limit (ulimit -f, what a full disk does to a
# write): the campaign ends with exit 1 and one error naming the file and "File too large",
# not on the SIGXFSZ signal (nothing said) nor with a crash in HDF5's shutdown at exit (it
# segfaulted closing the half-written file a second time).
#
# usage: file_too_large_exits_cleanly.sh NAVMC SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
src="$2"
make_workdir

rc=0
(ulimit -f 400 && exec "$navmc" run "$src/campaigns/paper_case.toml" --runs 200 -o "$d/full.h5" -q) \
  > /dev/null 2> "$d/err" || rc=$?
cat "$d/err" >&2
test "$rc" -eq 1
grep -q "^navmc: error: $d/full.h5: .*File too large" "$d/err"
! grep -qi "segmentation\|infinite loop\|HDF5-DIAG" "$d/err"
