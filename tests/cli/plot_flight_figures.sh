#!/usr/bin/env bash
# tools/plot_flight.py on `navmc aircraft fly` of the paper case (run 1, 20 s, light turbulence in
# a steady wind): exit 0 and exactly the expected PNG files of a sensible pixel size; a campaign
# results file (not a flight) exits 2 pointing at plot_campaign.py.
#
# usage: plot_flight_figures.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir
c="$src/campaigns/paper_case.toml"

"$navmc" aircraft fly "$c" --run 1 --set scenario.duration_s=20 -o "$d/fly.h5" > /dev/null
"$python" "$src/tools/plot_flight.py" "$d/fly.h5" -o "$d/fig" > /dev/null
"$python" "$cli_dir/png_check.py" "$d/fig" flight_track.png flight_altitude_airspeed.png flight_attitude.png \
  flight_controls.png flight_wind.png

"$navmc" run "$c" --runs 1 --set scenario.duration_s=2 -o "$d/campaign.h5" -q
rc=0
"$python" "$src/tools/plot_flight.py" "$d/campaign.h5" -o "$d/bad" 2> "$d/err" || rc=$?
cat "$d/err"
[[ $rc -eq 2 ]] || { echo "FAIL: a results file: exit $rc, expected 2"; exit 1; }
grep -q "not a \`navmc aircraft fly\` output .*plot_campaign.py" "$d/err" || { echo "FAIL: no hint"; exit 1; }
echo "plot_flight OK"
