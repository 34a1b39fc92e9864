#!/usr/bin/env bash
# An untrimmable request (80 ft/s at sea level) exits 2 saying it cannot trim and naming the
# saturated control (the elevator).
#
# usage: aircraft_untrimmable_exits_2.sh NAVMC
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
make_workdir

rc=0
"$navmc" aircraft trim --vt-fps 80 --alt-ft 0 2> "$d/err" || rc=$?
cat "$d/err"
test "$rc" -eq 2
grep -q 'cannot trim' "$d/err"
grep -q 'at bound: elevator' "$d/err"
