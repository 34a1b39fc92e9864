#!/usr/bin/env bash
# The paper's campaign with the EGI loosely coupled, shortened: the results file passes the
# documented-layout check and the summary reports the EGI filter.
#
# usage: run_loosely_coupled_layout.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
python="${2:-/usr/bin/python3}"
src="$3"
make_workdir

"$navmc" run "$src/campaigns/paper_case.toml" --runs 8 --set scenario.duration_s=20 \
  --set sensors.egi.mode=loosely_coupled -o "$d/l.h5" -q
check_layout "$d/l.h5"
summary="$("$navmc" summarize "$d/l.h5")"
grep -q '^egi filter' <<<"$summary"
