#!/usr/bin/env bash
# A bad --set override given to `navmc validate` exits 2 and names the override as
# --set[INDEX]:LINE:COL with the key path and the rule, as a bad value in a file would.
#
# usage: validate_bad_set.sh NAVMC CAMPAIGN.toml
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
campaign="$2"

rc=0
"$navmc" validate "$campaign" --set sensors.radar_imu.grade=foo > /dev/null 2> /dev/null || rc=$?
test "$rc" -eq 2
err="$("$navmc" validate "$campaign" --set sensors.radar_imu.grade=foo 2>&1 >/dev/null || true)"
grep -qF -- '--set[0]:1:25: sensors.radar_imu.grade: must be one of' <<<"$err"
