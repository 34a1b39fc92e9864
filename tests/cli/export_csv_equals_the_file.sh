#!/usr/bin/env bash
# `navmc export --csv` of small real campaigns (the paper case, and its loosely coupled variant
# with the EGI filter's columns) holds every /runs and /timing value bit for bit
# (check_export_csv.py, csv module only); -o writes the same bytes as standard output; a file
# cut back to fewer committed runs (as a kill leaves it) exports only those; a string with a
# comma, a quote and a line break survives the CSV quoting.
#
# usage: export_csv_equals_the_file.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

"$navmc" run "$src/campaigns/paper_case.toml" --set campaign.runs=6 --set scenario.duration_s=20 -o "$d/pc.h5" -q
"$navmc" export "$d/pc.h5" --csv > "$d/pc.csv"
"$python" "$cli_dir/check_export_csv.py" "$d/pc.csv" "$d/pc.h5"
"$navmc" export "$d/pc.h5" --csv -o "$d/pc_o.csv"
cmp "$d/pc.csv" "$d/pc_o.csv"
rc=0
"$navmc" export "$d/pc.h5" --csv -o "$d/pc_o.csv" 2> /dev/null || rc=$?
test "$rc" -eq 2  # exists: --overwrite needed

"$navmc" run "$src/campaigns/paper_case.toml" --set campaign.runs=6 --set scenario.duration_s=20 \
  --set sensors.egi.mode=loosely_coupled --set sensors.gnss.source=gauss_markov -o "$d/lc.h5" -q
"$navmc" export "$d/lc.h5" --csv > "$d/lc.csv"
# the EGI filter's columns too: more than the paper case's
"$python" "$cli_dir/check_export_csv.py" "$d/lc.csv" "$d/lc.h5" "$(( $(head -1 "$d/pc.csv" | tr ',' '\n' | wc -l) + 50 ))"

# As a killed file: 4 of the 6 rows committed, a reason that needs quoting.
"$python" - "$d/pc.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    f.attrs.modify("runs_committed", f.attrs["runs_committed"].dtype.type(4))
    f["runs/reason"][1] = 'diverged, "badly"\nat t = 3 s'
PY
"$navmc" export "$d/pc.h5" --csv > "$d/cut.csv"
"$python" "$cli_dir/check_export_csv.py" "$d/cut.csv" "$d/pc.h5"
test "$(wc -l < "$d/cut.csv")" -eq 6  # header, 4 rows, the quoted line break
