#!/usr/bin/env bash
# tools/plot_compare.py on the paper's campaign, shortened (6 runs, 20 s), EKF against UKF, and
# without against with the nose vibration's mode states: exit 0 and exactly the expected PNG
# files of a sensible pixel size; files that are not comparable exit 2
# naming the difference: other record epochs (a 10 s campaign), other filters (the loosely coupled
# EGI adds its own), and a file that is not a results file.
#
# usage: plot_compare_files.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir
c="$src/campaigns/paper_case.toml"
compare="$src/tools/plot_compare.py"

"$navmc" run "$c" --runs 6 --set scenario.duration_s=20 -o "$d/ekf.h5" -q
"$navmc" run "$c" --runs 6 --set scenario.duration_s=20 --set filters.radar.type=ukf -o "$d/ukf.h5" -q
"$python" "$compare" "$d/ekf.h5" "$d/ukf.h5" --labels EKF UKF -o "$d/cmp" > /dev/null
expected=()
for b in pos vel att b_a b_g s_a s_g; do expected+=("compare_radar_mc_$b.png"); done
expected+=(compare_radar_anees.png compare_radar_anees_blocks.png compare_radar_anis.png compare_radar_rms_runs.png)
"$python" "$cli_dir/png_check.py" "$d/cmp" "${expected[@]}"
# A filter carrying more states (the nose vibration's modes, 29) against one without (21):
# compared on the inertial blocks, with the inertial states' ANEES drawn besides the whole's.
"$navmc" run "$c" --runs 6 --set scenario.duration_s=20 --set sensors.radar_imu.vibration=nose -o "$d/nose.h5" -q
"$python" "$compare" "$d/ekf.h5" "$d/nose.h5" --labels rigid nose -o "$d/cmp_nose" > /dev/null
"$python" "$cli_dir/png_check.py" "$d/cmp_nose" "${expected[@]}" compare_radar_anees_inertial.png

# expect_2 PATTERN FILE...: plot_compare.py on the files exits 2 with PATTERN on stderr, drawing nothing.
expect_2() {
  local pattern="$1" rc=0
  shift
  "$python" "$compare" "$@" -o "$d/bad" 2> "$d/err" || rc=$?
  cat "$d/err"
  [[ $rc -eq 2 ]] || { echo "FAIL: $*: exit $rc, expected 2"; exit 1; }
  grep -q "$pattern" "$d/err" || { echo "FAIL: '$pattern' not in the message"; exit 1; }
  [[ ! -e "$d/bad" ]] || { echo "FAIL: output written for files that are not comparable"; exit 1; }
}
"$navmc" run "$c" --runs 2 --set scenario.duration_s=10 -o "$d/short.h5" -q
expect_2 "different record epochs /stats/radar/t_s" "$d/ekf.h5" "$d/short.h5"
"$navmc" run "$c" --runs 2 --set scenario.duration_s=20 --set sensors.egi.mode=loosely_coupled -o "$d/lc.h5" -q
expect_2 "different filters" "$d/ekf.h5" "$d/lc.h5"
printf 'not HDF5\n' > "$d/text.h5"
expect_2 "cannot open as HDF5" "$d/ekf.h5" "$d/text.h5"
echo "plot_compare OK"
