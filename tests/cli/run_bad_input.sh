#!/usr/bin/env bash
# A bad campaign file given to `navmc run` (malformed TOML, a misspelt key, a wrong type, a
# negative sigma, an unknown preset) exits 2 with FILE:LINE:COL and EXPECT in the message, and
# leaves no results file behind: a bad value in the input must never produce a results file.
#
# usage: run_bad_input.sh NAVMC TEXT EXPECT   TEXT is the campaign file, EXPECT a grep pattern
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
text="$2"
expect="$3"
make_workdir

run_on_bad_toml "$text" "$navmc" run "$d/bad.toml" -o "$d/out.h5"
test "$rc" -eq 2
test ! -e "$d/out.h5"
grep -q 'bad.toml:[0-9]*:[0-9]*: ' "$d/err"
grep -q -- "$expect" "$d/err"
