#!/usr/bin/env bash
# The paper's campaign with the EGI loosely coupled, shortened: the results file passes the
# documented-layout check and the summary reports the EGI filter; the same with aiding outages
# (see below).
#
# usage: run_loosely_coupled_layout.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

run_and_check_layout "$src/campaigns/paper_case.toml" "$d/l.h5" --runs 8 --set scenario.duration_s=20 \
  --set sensors.egi.mode=loosely_coupled
summary="$("$navmc" summarize "$d/l.h5")"
grep -q '^egi filter' <<<"$summary"

# With aiding outages (a GNSS outage of the EGI filter with a dispersed start, an EGI outage of
# the radar filter) and a 2 Hz record between the 1 Hz GNSS fixes: the outage and a priori
# columns and the aided flags pass the layout check, a rerun reproduces a row bit for bit, and
# a file missing an outage column fails the check.
run_and_check_layout "$src/campaigns/paper_case.toml" "$d/o.h5" --runs 6 --set scenario.duration_s=20 \
  --set sensors.egi.mode=loosely_coupled --set record.timeseries_rate_hz=2 \
  --set 'scenario.outages=[{aiding="gnss",start_s=5.0,duration_s=6.0},{aiding="egi",start_s=14.5,duration_s=2.25}]' \
  --set 'dispersions={"truth.sensors.radar_imu.lever_arm_m"={normal={mean=[6.2,0.0,0.4],sigma=0.01}},"scenario.outages[0].start_s"={uniform=[4.0,8.0]}}'
"$navmc" rerun "$d/o.h5" --run 3 | grep 'bit-identical: all'
"$python" -c "
import h5py, numpy as np, sys
f = h5py.File(sys.argv[1], 'r')
assert f['runs/status'][()].tolist() == [0] * 6
for flt in ('egi', 'radar'):
    for k in ('0', '1'):
        assert np.all(np.isfinite(f[f'runs/{flt}/outage/{k}/final/pos'][()])), (flt, k)
aided = f['timeseries/egi/aided'][()]
assert aided.shape == (6, 40) and set(np.unique(aided)) == {0, 1}, aided
assert np.all(aided[:, 0::2] == 0)  # the 0.5 s epochs between the 1 Hz fixes: propagated
" "$d/o.h5"
cp "$d/o.h5" "$d/o_broken.h5"
"$python" -c "
import h5py, sys
f = h5py.File(sys.argv[1], 'a')
del f['runs/radar/outage/1/nees_end']
" "$d/o_broken.h5"
if check_layout "$d/o_broken.h5" >/dev/null; then
  exit 1
fi
