#!/usr/bin/env bash
# `navmc aircraft fly` (the 6-DOF truth of one run): the paper case's run 2 for 20 s writes an
# HDF5 file whose trajectories, flight log, passes and trim agree with the JSON's figures; the
# same run again is the same truth bit for bit, another run another one; an existing output is
# refused (exit 2) unless --overwrite; a kinematic campaign is refused (exit 2).
#
# usage: aircraft_fly_h5_json.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir
c="$src/campaigns/paper_case.toml"

"$navmc" aircraft fly "$c" --run 2 --set scenario.duration_s=20 -o "$d/a.h5" --json > "$d/a.json"
"$navmc" aircraft fly "$c" --run 2 --set scenario.duration_s=20 -o "$d/b.h5" > /dev/null
"$navmc" aircraft fly "$c" --run 3 --set scenario.duration_s=20 -o "$d/c.h5" > /dev/null
"$python" -c "
import h5py, json, sys, numpy as np
j = json.load(open(sys.argv[1]))
a, b, c = (h5py.File(p, 'r') for p in sys.argv[2:5])
n = a['body/t_s'].shape[0]
assert (n == 2001 and a['radar_imu/lat'].shape == (n,) and a['radar_imu/q_b_n'].shape == (n, 4)
        and a['body/v_eb_n'].shape == (n, 3) and a['body/euler'].shape == (n, 3)
        and a['radar_imu/imu/dv_ib_b'].shape == (n - 1, 3)), list(a['body'])
assert (a['flight/log/airspeed'].shape == (round(20 * a.attrs['dynamics_rate_hz']),)
        and j['dynamics_steps'] == a['flight/log/t_s'].shape[0]
        and abs(a['flight/log/airspeed'][()].mean() - 200) < 2
        and a['flight/log/load_factor'].attrs['units'] == '1'), a['flight/log/airspeed'][()].mean()
p = a['flight/passes/lateral_miss'][()]
assert len(p) == j['waypoints_passed'] == 1 and abs(abs(p).max() - j['max_lateral_miss_m']) < 1e-12, (p, j)
assert (a['flight'].attrs['saturated_steps'] == j['saturated_steps']
        and a['flight/trim'].attrs['residual'] == j['trim_residual'] and j['wall_time_s'] > 0), j
assert abs(a['flight/trim'].attrs['throttle'] - 0.2359) < 1e-3
assert a.attrs['run'] == 2 and a.attrs['turbulence'] == 'light'
assert all(np.array_equal(a[k][()], b[k][()])
           for k in ('body/lat', 'body/h', 'radar_imu/v_eb_n', 'flight/log/elevator'))
assert not np.array_equal(a['body/h'][()], c['body/h'][()])
" "$d/a.json" "$d/a.h5" "$d/b.h5" "$d/c.h5"

# An existing output: refused with exit 2 unless --overwrite.
rc=0
"$navmc" aircraft fly "$c" --set scenario.duration_s=20 -o "$d/a.h5" 2> "$d/err" || rc=$?
test "$rc" -eq 2
grep -q 'exists; pass --overwrite' "$d/err"
"$navmc" aircraft fly "$c" --set scenario.duration_s=20 -o "$d/a.h5" --overwrite > /dev/null

# A kinematic truth on a campaign with 6-DOF keys (scenario.wind): refused, naming the key.
if "$navmc" aircraft fly "$c" --set scenario.truth=kinematic --set scenario.route=paper_weave_north 2> "$d/err2"; then
  exit 1
fi
cat "$d/err2"
grep -q 'scenario.wind' "$d/err2"

# A kinematic campaign file: refused with exit 2.
rc=0
"$navmc" aircraft fly "$src/campaigns/imu_grade_sweep.toml" 2> "$d/err3" || rc=$?
test "$rc" -eq 2
grep -q 'must be "aircraft_6dof"' "$d/err3"
