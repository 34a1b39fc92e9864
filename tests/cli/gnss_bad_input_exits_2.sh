#!/usr/bin/env bash
# Bad input to `navmc gnss` exits 2 and names what is wrong: a garbled navigation file its
# file and line, a missing file its path, a bad --time the option and its value.
#
# usage: gnss_bad_input_exits_2.sh NAVMC
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
make_workdir

# A RINEX 2 navigation file whose first record is garbage (line 3).
printf '%s\n' \
  '     2.10           N: GPS NAV DATA                         RINEX VERSION / TYPE' \
  '                                                            END OF HEADER' \
  ' 1 10  7  1  0  0  0.0 garbage' > "$d/bad.nav"

r1=0
"$navmc" gnss sky --nav "$d/bad.nav" --lat-deg 0 --lon-deg 0 --alt-m 0 --time 2010-07-01T00:00:00Z 2> "$d/e1" || r1=$?
r2=0
"$navmc" gnss orbit-check --nav "$d/missing.nav" --sp3 "$d/missing.sp3" 2> "$d/e2" || r2=$?
r3=0
"$navmc" gnss sky --builtin --lat-deg 0 --lon-deg 0 --alt-m 0 --time yesterday 2> "$d/e3" || r3=$?
cat "$d/e1" "$d/e2" "$d/e3"

test "$r1" -eq 2
test "$r2" -eq 2
test "$r3" -eq 2
grep -q 'bad.nav:3: ' "$d/e1"
grep -q 'missing.nav: cannot open' "$d/e2"
grep -q -- '--time = yesterday' "$d/e3"
