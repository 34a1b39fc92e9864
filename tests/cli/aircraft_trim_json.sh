#!/usr/bin/env bash
# `navmc aircraft trim --json` on the book's Table 3.6-3 case (502 ft/s at sea level, xcg 0.35)
# carries the issue's keys and the book's throttle, elevator and alpha with a residual below 1e-20.
#
# usage: aircraft_trim_json.sh NAVMC PYTHON
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"

"$navmc" aircraft trim --vt-fps 502 --alt-ft 0 --xcg 0.35 --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
keys = {'throttle', 'elevator_deg', 'aileron_deg', 'rudder_deg', 'alpha_rad', 'beta_rad', 'phi_rad', 'theta_rad',
        'residual'}
assert keys <= set(d), set(d)
assert (abs(d['throttle'] - 0.1385) < 5e-5 and abs(d['elevator_deg'] + 0.7588) < 5e-5
        and abs(d['alpha_rad'] - 0.03691) < 5e-6 and d['residual'] < 1e-20), d
"
