#!/usr/bin/env bash
# `navmc gnss sky --builtin --json` over Seoul at 3 km: at least 5 satellites visible and all
# listed, DOPs ordered (0 < HDOP <= PDOP <= GDOP < 6, VDOP <= PDOP), every satellite above the
# 10 deg mask, and the UTC time given converted to GPS time (18 leap seconds).
#
# usage: gnss_sky_builtin_json.sh NAVMC PYTHON
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"

"$navmc" gnss sky --builtin --lat-deg 37.5665 --lon-deg 126.978 --alt-m 3048 \
  --time 2021-02-23T00:00:00Z --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['visible'] >= 5 and d['visible'] == len(d['satellites']), d
p = d['dop']
assert 0 < p['hdop'] <= p['pdop'] <= p['gdop'] < 6 and p['vdop'] <= p['pdop'], p
assert all(s['elevation_deg'] >= 10 for s in d['satellites']), d
assert d['time_gpst'].endswith('00:00:18 GPST'), d
"
