#!/usr/bin/env bash
# Grouped statistics end to end on the tuning grid, shortened (2 process-noise scales × 2 R
# inflations, 3 runs per cell, 20 s): the results file passes the layout check (/groups and
# /runs/group included); `navmc summarize --json` has one group per cell whose run counts add
# up to the campaign's and whose per-run medians are those of the cell's runs in /runs; every
# χ² line carries a verdict; the text prints the compact cell table and verdicts; `--by` groups
# any dispersed target after the fact (per-run metrics only) and refuses an unknown one (exit 2).
#
# usage: summarize_groups.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

cat > "$d/grid.toml" <<'TOML'
[campaign]
name = "grid"
sampling = "grid"
grid_repeats = 3
runs = 12
seed = 20210225
[scenario]
duration_s = 20.0
[record]
full_timeseries_runs = 0
[dispersions]
"filters.radar.process_noise_scale" = { grid = [0.5, 2.0] }
"filters.radar.r_inflation" = { grid = [1.0, 4.0] }
TOML
run_and_check_layout "$d/grid.toml" "$d/g.h5"
"$navmc" summarize "$d/g.h5" --json | "$python" -c "
import json, sys, h5py, numpy as np
d = json.load(sys.stdin)
(g,) = d['groupings']
assert g['name'] == 'cell' and g['method'] == 'cell' and not g['post_hoc'], g
assert [x['label'] for x in g['groups']] == [
    'process_noise_scale = 0.5, r_inflation = 1', 'process_noise_scale = 2, r_inflation = 1',
    'process_noise_scale = 0.5, r_inflation = 4', 'process_noise_scale = 2, r_inflation = 4'], g
for k in ('ok', 'diverged', 'failed'):
    assert sum(x[k] for x in g['groups']) == d[k], (k, d)
f = h5py.File(sys.argv[1], 'r')
cell, status, rms = f['runs/group/cell'][()], f['runs/status'][()], f['runs/radar/rms/pos'][()]
for k, x in enumerate(g['groups']):
    sel = (cell == k) & (status == 0)
    assert x['ok'] == int(sel.sum()), (k, x['ok'])
    want = float(np.median(rms[sel]))
    got = x['filters']['radar']['blocks']['pos']['rms_median']
    assert abs(got - want) <= 1e-12 * abs(want), (k, got, want)
    an = x['filters']['radar']['anees']
    assert an['verdict'] in ('consistent', 'optimistic', 'pessimistic', 'marginal', 'no data'), an
    assert abs(an['time_average'] - f[f'groups/cell/{k}/radar/anees'].attrs['time_average']) == 0, an
assert d['filters']['radar']['anees']['verdict'] in ('consistent', 'optimistic', 'pessimistic', 'marginal'), d
" "$d/g.h5"
"$navmc" summarize "$d/g.h5" > "$d/text.txt"
grep -q "by cell (cell; each group's χ² bounds are for its own number of runs)" "$d/text.txt" || { echo "FAIL: no cell table"; exit 1; }
grep -q "^  verdict: " "$d/text.txt" || { echo "FAIL: no verdict line"; exit 1; }
grep -q "pos    cm " "$d/text.txt" || { echo "FAIL: position not in cm"; exit 1; }
grep -q "b_g    deg/h" "$d/text.txt" || { echo "FAIL: gyro bias not in deg/h"; exit 1; }
grep -q "b_a    µg" "$d/text.txt" || { echo "FAIL: accelerometer bias not in µg"; exit 1; }
"$navmc" summarize "$d/g.h5" --by filters.radar.r_inflation --json | "$python" -c "
import json, sys
(g,) = json.load(sys.stdin)['groupings']
assert g['post_hoc'] and [x['label'] for x in g['groups']] == ['1', '4'], g
assert all(x['ok'] + x['diverged'] + x['failed'] == 6 for x in g['groups']), g
assert all('anees' not in x['filters']['radar'] for x in g['groups']), 'post-hoc groups have no chi2 statistics'
"
"$navmc" summarize "$d/g.h5" --by filters.radar.r_inflation | grep -q "grouped after the fact" || { echo "FAIL: post-hoc note"; exit 1; }
set +e
"$navmc" summarize "$d/g.h5" --by sensors.radar_imu.grade 2> "$d/err.txt"
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "FAIL: --by an undispersed target: exit $rc, expected 2"; exit 1; }
grep -q "is neither a grouping of this file nor a dispersed target" "$d/err.txt" || { cat "$d/err.txt"; exit 1; }
echo "summarize groups OK"
