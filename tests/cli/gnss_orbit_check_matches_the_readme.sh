#!/usr/bin/env bash
# `navmc gnss orbit-check` (broadcast − precise orbits) on the two reference days gives the
# README's figures: 2010-07-01 (GPS, 2880 epochs, 3-D RMS 1.87 m, G01's exclusion naming its G23
# record) and 2020-06-25 (multi-GNSS, 2081 epochs, 3-D RMS 1.41 m). It needs the shared
# reference data and exits 77 (ctest's SKIP_RETURN_CODE) without it.
#
# usage: gnss_orbit_check_matches_the_readme.sh NAVMC PYTHON DATA_DIR   DATA_DIR is shared/data/gnss
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"
data="$3"

if ! test -f "$data/brdc1820.10n"; then
  echo "shared data not found under $data: skipped"
  exit 77
fi

"$navmc" gnss orbit-check --nav "$data/brdc1820.10n" --sp3 "$data/igs15904.sp3" --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
keys = {'n', 'rms_3d_m', 'max_3d_m', 'rms_radial_m', 'rms_along_m', 'rms_cross_m', 'mean_radial_m', 'excluded',
        'per_satellite'}
assert keys <= set(d), set(d)
assert d['n'] == 2880 and abs(d['rms_3d_m'] - 1.87) < 0.1 and d['max_3d_m'] < 6 and d['mean_radial_m'] < 0, d
x = {e['sat']: e['reason'] for e in d['excluded']}
assert 'G23 record at line 1089' in x['G01'], x
"
"$navmc" gnss orbit-check --nav "$data/MOJN00DNK_R_20201770000_01D_MN.rnx" \
  --sp3 "$data/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3" --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['n'] == 2081 and abs(d['rms_3d_m'] - 1.41) < 0.1, d
"
