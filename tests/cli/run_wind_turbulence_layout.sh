#!/usr/bin/env bash
# The 6-DOF campaign with dispersed wind, turbulence severity and centre of gravity, shortened:
# every run ends ok, the results file passes the layout check, and the summary's flight
# figures (routes complete, runs saturated, worst lateral miss) agree with /runs/flight.
#
# usage: run_wind_turbulence_layout.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

run_and_check_layout "$src/campaigns/wind_turbulence.toml" "$d/w.h5" --runs 6 --set scenario.duration_s=30
"$navmc" summarize "$d/w.h5" --json | "$python" -c "
import json, sys, h5py, numpy as np
d = json.load(sys.stdin)
assert d['ok'] == 6, d
f = d['flight']
assert f['routes_complete'] == 0 and f['max_lateral_miss_m'] is None, f
r = h5py.File(sys.argv[1], 'r')['runs/flight']
assert (f['routes_complete'] == int(r['route_complete'][()].sum())
        and f['runs_saturated'] == int((r['saturated_steps'][()] > 0).sum())), (f, r['saturated_steps'][()])
lat = r['max_lateral_miss_m'][()]
assert (f['max_lateral_miss_m'] is None) == bool(np.isnan(lat).all()), (f, lat)
" "$d/w.h5"
