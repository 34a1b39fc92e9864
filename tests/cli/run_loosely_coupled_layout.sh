#!/usr/bin/env bash
# The paper's campaign with the EGI loosely coupled, shortened: the results file passes the
# documented-layout check and the summary reports the EGI filter.
#
# usage: run_loosely_coupled_layout.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

run_and_check_layout "$src/campaigns/paper_case.toml" "$d/l.h5" --runs 8 --set scenario.duration_s=20 \
  --set sensors.egi.mode=loosely_coupled
summary="$("$navmc" summarize "$d/l.h5")"
grep -q '^egi filter' <<<"$summary"
