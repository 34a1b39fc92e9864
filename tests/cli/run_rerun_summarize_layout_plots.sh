#!/usr/bin/env bash
# navmc run / rerun / summarize on the paper's campaign, shortened: the results file passes the
# documented-layout check (and a copy missing /runs/status fails it), a rerun reproduces its row
# bit for bit, the summary carries the run count and a finite ANEES, the plots are drawn, and
# an existing results file is refused.
#
# usage: run_rerun_summarize_layout_plots.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

run_and_check_layout "$src/campaigns/paper_case.toml" "$d/p.h5" --runs 24 --set scenario.duration_s=20

# The layout check is not vacuous: without /runs/status the file fails it.
cp "$d/p.h5" "$d/broken.h5"
"$python" -c "
import h5py, sys
f = h5py.File(sys.argv[1], 'a')
del f['runs/status']
" "$d/broken.h5"
if check_layout "$d/broken.h5" >/dev/null; then
  exit 1
fi

"$navmc" rerun "$d/p.h5" --run 7 | grep 'bit-identical: all'
"$navmc" summarize "$d/p.h5" --json | "$python" -c "
import json, sys
d = json.load(sys.stdin)
assert d['ok'] == 24, d
assert 0 < d['filters']['radar']['anees']['time_average'] < 100, d
"
"$python" "$src/tools/plot_campaign.py" "$d/p.h5" -o "$d/plots" >/dev/null
plots="$(ls "$d/plots")"
grep -q png <<<"$plots"

# The same output again (no --overwrite): refused.
if "$navmc" run "$src/campaigns/paper_case.toml" --runs 24 -o "$d/p.h5" -q 2>/dev/null; then
  exit 1
fi
