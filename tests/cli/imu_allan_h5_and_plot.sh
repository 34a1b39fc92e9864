#!/usr/bin/env bash
# `navmc imu allan -o FILE.h5` writes the Allan experiment's HDF5 file, which
# tools/plot_allan.py reads and draws (a non-empty PNG); an existing output file is refused
# (the experiment never overwrites results silently).
#
# usage: imu_allan_h5_and_plot.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$navmc" imu allan --grade consumer --hours 0.2 -o "$d/a.h5" >/dev/null
"$python" "$src/tools/plot_allan.py" "$d/a.h5" -o "$d/a.png" >/dev/null
test -s "$d/a.png"

# The same output again: refused.
if "$navmc" imu allan --grade consumer --hours 0.2 -o "$d/a.h5" >/dev/null 2>&1; then
  exit 1
fi
