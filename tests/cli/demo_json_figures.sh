#!/usr/bin/env bash
# `navmc demo --json` (the main job) prints valid JSON carrying the figures it claims: the
# closure's final position error below 1 mm, the radar filter better than the EGI on the paper's case,
# and at least 99 % of the errors inside the 3-sigma bounds.
#
# usage: demo_json_figures.sh NAVMC PYTHON
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"

"$navmc" demo --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['closure']['final_pos_m'] < 1e-3, d
p = d['paper_case']
assert p['radar_position_rms_m'] < p['egi_position_rms_m'], p
assert p['min_fraction_inside_3sigma'] >= 0.99, p
"
