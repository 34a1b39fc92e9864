#!/usr/bin/env bash
# navmc run / rerun / summarize on the paper's campaign, shortened: the results file passes the
# documented-layout check (and a copy missing /runs/status fails it), a rerun reproduces its row
# bit for bit and its file passes the check too (truth, estimate, innovations with their S; a
# tampered NIS fails it), the rerun plots and the campaign plots are drawn, the summary carries
# the run count and a finite ANEES, and an existing results file is refused.
#
# usage: run_rerun_summarize_layout_plots.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

run_and_check_layout "$src/campaigns/paper_case.toml" "$d/p.h5" --runs 24 --set scenario.duration_s=20

# The layout check is not vacuous: without /runs/status the file fails it.
cp "$d/p.h5" "$d/broken.h5"
"$python" -c "
import h5py, sys
f = h5py.File(sys.argv[1], 'a')
del f['runs/status']
" "$d/broken.h5"
if check_layout "$d/broken.h5" >/dev/null; then
  exit 1
fi

"$navmc" rerun "$d/p.h5" --run 7 | grep 'bit-identical: all'
# The rerun file holds what explains the run (truth, estimate, every innovation with its S):
# its layout check passes, and fails once one stored NIS no longer equals νᵀ S⁻¹ ν.
check_layout "$d/p_run7.h5"
cp "$d/p_run7.h5" "$d/rerun_broken.h5"
"$python" -c "
import h5py, sys
with h5py.File(sys.argv[1], 'a') as f:
    f['timeseries/radar/innovations/egi_velocity/nis'][5] *= 1.01
" "$d/rerun_broken.h5"
if check_layout "$d/rerun_broken.h5" > "$d/broken.txt"; then
  exit 1
fi
grep -q "innovations/egi_velocity/nis: not" "$d/broken.txt"
"$python" "$src/tools/plot_rerun.py" "$d/p_run7.h5" -o "$d/rerun" >/dev/null
expected=()
for b in pos vel att b_a b_g s_a s_g; do expected+=("radar_rerun_$b.png"); done
for ty in egi_position egi_velocity egi_attitude; do expected+=("radar_rerun_innovations_$ty.png"); done
expected+=(radar_rerun_nees.png radar_rerun_truth.png radar_rerun_sensors.png)
"$python" "$cli_dir/png_check.py" "$d/rerun" "${expected[@]}"
# A campaign file is not a rerun file: exit 2, nothing drawn.
rc=0
"$python" "$src/tools/plot_rerun.py" "$d/p.h5" -o "$d/not_rerun" 2> "$d/err" || rc=$?
[[ $rc -eq 2 ]] && grep -q "not a rerun file" "$d/err" && [[ ! -e "$d/not_rerun" ]]
"$navmc" summarize "$d/p.h5" --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['ok'] == 24, d
assert 0 < d['filters']['radar']['anees']['time_average'] < 100, d
"
"$python" "$src/tools/plot_campaign.py" "$d/p.h5" -o "$d/plots" >/dev/null
plots="$(ls "$d/plots")"
grep -q png <<<"$plots"

# The same output again (no --overwrite): refused.
if "$navmc" run "$src/campaigns/paper_case.toml" --runs 24 -o "$d/p.h5" -q 2>/dev/null; then
  exit 1
fi
