#!/usr/bin/env bash
# Every command that reads a results file exits 2 with one line naming the file when it is not
# an HDF5 file (text, empty) or an HDF5 file that is not a results file, as for any bad input.
#
# usage: not_hdf5_exits_2.sh NAVMC PYTHON
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"
make_workdir

printf 'index,status\n0,0\n' > "$d/text.h5"
: > "$d/empty.h5"
"$python" -c "import h5py, sys; h5py.File(sys.argv[1], 'w').create_dataset('x', data=[1.0])" "$d/other.h5"
for file in "$d/text.h5" "$d/empty.h5" "$d/other.h5"; do
  for cmd in "summarize" "summarize --json" "export --csv" "sensitivity" "rerun --run 0"; do
    rc=0
    # shellcheck disable=SC2086  # cmd is words
    "$navmc" $cmd "$file" > /dev/null 2> "$d/err" || rc=$?
    cat "$d/err" >&2
    test "$rc" -eq 2
    test "$(wc -l < "$d/err")" -eq 1
    grep -qF "navmc: error: $file: " "$d/err"
  done
done
grep -q "not an HDF5 file (it is empty)" <("$navmc" summarize "$d/empty.h5" 2>&1 || true)
grep -q "not a navmc results file" <("$navmc" summarize "$d/other.h5" 2>&1 || true)
