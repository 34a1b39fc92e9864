#!/usr/bin/env bash
# A bad campaign file given to `navmc validate` exits 2 and its message carries EXPECT, the
# exact FILE:LINE:COL, key path and rule, so the user is pointed at the offending value.
#
# usage: validate_bad_input.sh NAVMC TEXT EXPECT   TEXT is the campaign file, EXPECT a fixed string
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
text="$2"
expect="$3"
make_workdir

run_on_bad_toml "$text" "$navmc" validate "$d/bad.toml" > /dev/null
test "$rc" -eq 2
grep -qF -- "$expect" "$d/err"
