#!/usr/bin/env bash
# navmc compare: two comparable files side by side (JSON: every metric with one value per file,
# the reference's against itself unchanged), a filter carrying states beyond the inertial ones
# (the nose vibration's modes) against one without them on the blocks they share and the
# inertial ANEES, and files whose record epochs differ refused with exit 2 and the reason.
#
# usage: compare_files.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

short=(--runs 4 --set scenario.duration_s=20 -q)
"$navmc" run "$src/campaigns/paper_case.toml" "${short[@]}" -o "$d/a.h5"
"$navmc" run "$src/campaigns/paper_case.toml" "${short[@]}" --set filters.radar.r_inflation=2.0 -o "$d/b.h5"
"$navmc" run "$src/campaigns/paper_case.toml" "${short[@]}" --set record.timeseries_rate_hz=0.5 -o "$d/c.h5"
"$navmc" compare "$d/a.h5" "$d/b.h5" "$d/a.h5" --json | "$python" -c "
import json, sys, math
d = json.load(sys.stdin)
assert [f['ok'] for f in d['files']] == [4, 4, 4], d['files']
rows = d['filters']['radar']
names = [r['metric'] for r in rows]
assert 'pos RMS median' in names and 'ANEES time average' in names and 'ANEES verdict' in names, names
for r in rows:
    assert len(r['values']) == 3, r
    a, b, c = r['values']
    assert a == c, ('the same file twice must agree', r)
an = next(r for r in rows if r['metric'] == 'ANEES time average')['values']
assert an[1] < an[0], ('inflating R makes the filter pessimistic: its ANEES falls', an)
"
"$navmc" compare "$d/a.h5" "$d/b.h5" | grep -q "relative change against \[0\]" || { echo "FAIL: no text table"; exit 1; }
"$navmc" run "$src/campaigns/paper_case.toml" "${short[@]}" --set sensors.radar_imu.vibration=nose -o "$d/v.h5"
"$navmc" compare "$d/a.h5" "$d/v.h5" --json | "$python" -c "
import json, sys, math
rows = {r['metric']: r['values'] for r in json.load(sys.stdin)['filters']['radar']}
assert rows['states'] == [21, 29], rows['states']
assert 'pos RMS median' in rows and 'radar_modes RMS median' not in rows, sorted(rows)
ins, whole = rows['ANEES inertial (21 states)'], rows['ANEES time average']
assert ins[0] == whole[0], ('without other states the inertial ANEES is the whole', ins, whole)
assert math.isfinite(ins[1]) and ins[1] != whole[1], ('with the modes it is their marginal', ins, whole)
"
set +e
"$navmc" compare "$d/a.h5" "$d/c.h5" 2> "$d/err.txt"
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "FAIL: incomparable files: exit $rc, expected 2"; exit 1; }
grep -q "are not comparable: the radar filter's record epochs differ" "$d/err.txt" || { cat "$d/err.txt"; exit 1; }
echo "compare OK"
