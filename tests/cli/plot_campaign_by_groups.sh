#!/usr/bin/env bash
# tools/plot_campaign.py --by GROUPING on a 3 × 3 grid, shortened (one run per cell, 20 s),
# grouped by cell (9 groups: small multiples and the heat map over the grid) and by one grid
# target (3 groups drawn on the same axes): exit 0 and exactly the expected PNG files, each of a
# sensible pixel size; post hoc by the undeclared grid target (its 3 values, per-run metrics only):
# exit 0 and exactly the per-run figures, titled post hoc; a name that is neither a grouping nor a
# dispersed target exits 2 naming both, and a file without /groups exits 2.
#
# usage: plot_campaign_by_groups.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

cat > "$d/grid.toml" <<'TOML'
[campaign]
name = "grid"
sampling = "grid"
grid_repeats = 1
runs = 9
seed = 20210225
[scenario]
duration_s = 20.0
[record]
full_timeseries_runs = 0
[analysis]
group_by = ["cell", "filters.radar.process_noise_scale"]
[dispersions]
"filters.radar.process_noise_scale" = { grid = [0.5, 1.0, 2.0] }
"filters.radar.r_inflation" = { grid = [1.0, 2.0, 4.0] }
TOML
"$navmc" run "$d/grid.toml" -o "$d/g.h5" -q
plot="$src/tools/plot_campaign.py"
blocks=(pos vel att b_a b_g s_a s_g)

"$python" "$plot" "$d/g.h5" --by cell -o "$d/cell" > /dev/null
expected=()
for b in "${blocks[@]}"; do expected+=("radar_by_cell_mc_$b.png"); done
expected+=(radar_by_cell_anees.png radar_by_cell_anees_summary.png radar_by_cell_rms_runs.png radar_by_cell_heatmap.png)
"$python" "$cli_dir/png_check.py" "$d/cell" "${expected[@]}"

"$python" "$plot" "$d/g.h5" --by filters.radar.process_noise_scale -o "$d/q" > /dev/null
p=radar_by_filters_radar_process_noise_scale
expected=()
for b in "${blocks[@]}"; do expected+=("${p}_mc_$b.png"); done
expected+=("${p}_anees.png" "${p}_anees_summary.png" "${p}_rms_runs.png")   # no heat map: not a 2-D cell grouping
"$python" "$cli_dir/png_check.py" "$d/q" "${expected[@]}"

# Post hoc: a dispersed target the campaign did not declare, grouped after the fact (one group per
# grid value); the per-run figures only (no per-epoch χ² statistics exist for it), said so.
"$python" "$plot" "$d/g.h5" --by filters.radar.r_inflation -o "$d/r" > "$d/out"
said="grouped post hoc from /runs/params/filters.radar.r_inflation .*(one group per value: 1, 2, 4); per-run metrics only"
grep -q "$said" "$d/out" || { cat "$d/out"; echo "FAIL: post hoc grouping not stated"; exit 1; }
p=radar_by_filters_radar_r_inflation
"$python" "$cli_dir/png_check.py" "$d/r" "${p}_rms_runs.png" "${p}_nees_runs.png"

# Neither a grouping nor a dispersed target: exit 2, naming the file's groupings and its dispersed
# targets; nothing drawn.
rc=0
"$python" "$plot" "$d/g.h5" --by sensors.egi.rate_hz -o "$d/bad" 2> "$d/err" || rc=$?
cat "$d/err"
[[ $rc -eq 2 ]] || { echo "FAIL: --by an unknown grouping: exit $rc, expected 2"; exit 1; }
grep -q "this file's groupings: cell, filters.radar.process_noise_scale" "$d/err" || { echo "FAIL: groupings not named"; exit 1; }
grep -q "dispersed targets.*: filters.radar.process_noise_scale, filters.radar.r_inflation" "$d/err" \
  || { echo "FAIL: dispersed targets not named"; exit 1; }
[[ ! -e "$d/bad" ]] || { echo "FAIL: output written for an unknown grouping"; exit 1; }

# A file without /groups: exit 2.
"$python" -c "
import h5py, sys
with h5py.File(sys.argv[1], 'a') as f:
    del f['groups']
" "$d/g.h5"
rc=0
"$python" "$plot" "$d/g.h5" --by cell -o "$d/none" 2> "$d/err2" || rc=$?
cat "$d/err2"
[[ $rc -eq 2 ]] || { echo "FAIL: --by on a file without /groups: exit $rc, expected 2"; exit 1; }
grep -q "has no /groups" "$d/err2" || { echo "FAIL: no reason given"; exit 1; }
echo "plot_campaign --by OK"
