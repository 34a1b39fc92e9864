#!/usr/bin/env bash
# Bad input on the command line (an unknown preset, grade or option, a rate that is not an
# integer divisor) must exit with code 2, the documented code for a usage error, so that
# scripts driving navmc can tell it from a failed run.
#
# usage: exits_2.sh NAVMC ARGS...   passes iff `NAVMC ARGS...` exits 2
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
shift

rc=0
"$navmc" "$@" || rc=$?
test "$rc" -eq 2
