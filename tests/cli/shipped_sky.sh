#!/usr/bin/env bash
# The real day shipped in data/gnss/ (2010-07-01) is intact and is what gnss_day.toml flies:
# (a) the files match data/gnss/SHA256SUMS; (b) `navmc gnss orbit-check` on the pair gives a
# broadcast − precise orbit error of GPS broadcast ephemerides of 2010 (every healthy satellite
# at all 96 SP3 epochs, 3-D RMS in [1, 3] m: 1.87 m, as RTKLIB gives; a broken parser or time
# is off by ≥ 100 m, a mismatched file has no common epochs; the mislabelled G01 record is
# excluded); (c) gnss_day.toml validates, and a shortened run of it names the shipped files,
# starts inside its epoch window and ends every run ok with GNSS fixes and no outage.
# Works from a clean clone: no shared data needed.
#
# usage: shipped_sky.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir
data="$src/data/gnss"

# (a) byte-for-byte the files of PROVENANCE.md.
(cd "$data" && sha256sum --strict -c SHA256SUMS)

# (b) broadcast − precise orbits over the day.
"$navmc" gnss orbit-check --nav "$data/brdc1820.10n" --sp3 "$data/igs15904.sp3" --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['n'] == 2880, d['n']  # 30 healthy satellites x 96 epochs
assert 1.0 <= d['rms_3d_m'] <= 3.0, d['rms_3d_m']
assert 0.5 <= d['rms_radial_m'] <= 2.0 and d['mean_radial_m'] < 0, d  # antenna phase centre vs centre of mass
assert d['max_3d_m'] < 10, d['max_3d_m']
x = {e['sat']: e['reason'] for e in d['excluded']}
assert sorted(x) == ['G01', 'G25'] and 'G23 record at line 1089' in x['G01'], x
"

# (c) the campaign on them, shortened.
campaign="$src/campaigns/gnss_day.toml"
"$navmc" validate "$campaign" | tail -n 1 | grep -qx 'campaign OK'
"$navmc" run "$campaign" --runs 4 --set scenario.duration_s=10 -o "$d/g.h5" -q
"$python" -c "
import h5py, numpy as np, sys
f = h5py.File(sys.argv[1], 'r')
toml = f.attrs['campaign_toml']
toml = toml.decode() if isinstance(toml, bytes) else toml
assert 'constellation = \"../data/gnss/brdc1820.10n\"' in toml, 'constellation'
assert 'truth_orbits = \"../data/gnss/igs15904.sp3\"' in toml, 'truth_orbits'
assert f['runs/status'][()].tolist() == [0] * 4, f['runs/status'][()]
fixes = f['runs/gnss/fixes'][()]
assert np.all(fixes > 0) and np.all(f['runs/gnss/outages'][()] == 0), (fixes, f['runs/gnss/outages'][()])
epoch = f['runs/params/scenario.epoch'][()]  # ns since 1970 (UTC)
lo, hi = 1277946900 * 10**9, 1278023100 * 10**9  # 2010-07-01T01:15:00Z, 22:25:00Z
assert np.all((epoch >= lo) & (epoch < hi)), epoch
" "$d/g.h5"

# (d) a rerun from another working directory finds the data: the campaign run by a relative
# path from the source folder, rerun from the work folder, reproduces its row bit for bit.
navmc_abs="$(cd "$(dirname "$navmc")" && pwd)/$(basename "$navmc")"
(cd "$src" && "$navmc_abs" run campaigns/gnss_day.toml --runs 3 --set scenario.duration_s=5 -o "$d/rel.h5" -q)
(cd "$d" && "$navmc_abs" rerun rel.h5 --run 2 -q) | grep -q 'bit-identical'
