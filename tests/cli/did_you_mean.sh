#!/usr/bin/env bash
# A mistyped subcommand, option, campaign key, --set key or dispersion target exits 2 and names
# the closest known spelling ("did you mean ...?"), keeping FILE:LINE:COL: key.path for the
# campaign's.
#
# usage: did_you_mean.sh NAVMC SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
src="$2"
make_workdir

# expect MESSAGE CMD...: CMD exits 2 and its stderr holds MESSAGE (fixed string).
expect() {
  local message="$1"
  shift
  rc=0
  "$@" > /dev/null 2> "$d/err" || rc=$?
  cat "$d/err" >&2
  test "$rc" -eq 2
  grep -qF -- "$message" "$d/err"
}
expect "navmc: error: unknown command summarise (did you mean summarize?)" "$navmc" summarise x.h5
expect "navmc: error: gnss: unknown command skyy (did you mean sky?)" "$navmc" gnss skyy
expect "navmc: error: run: unknown option --overwrit (did you mean --overwrite?)" \
  "$navmc" run "$src/campaigns/paper_case.toml" --overwrit
expect "navmc: error: gnss sky: unknown option --buitlin (did you mean --builtin?)" "$navmc" gnss sky --buitlin
expect "--set[0]:1:23: sensors.egi.sigma_pos: unknown key (did you mean sigma_pos_m?)" \
  "$navmc" validate "$src/campaigns/paper_case.toml" --set sensors.egi.sigma_pos=1

printf '[campaign]\nname = "x"\nruns = 2\nseed = 1\n[scenario]\nduraton_s = 10.0\n' > "$d/key.toml"
expect "key.toml:6:1: scenario.duraton_s: unknown key (did you mean duration_s?)" "$navmc" validate "$d/key.toml"
printf '[campaign]\nname = "x"\nruns = 2\nseed = 1\n[dispersions]\n"filters.radar.r_inflaton" = { uniform = [1.0, 2.0] }\n' \
  > "$d/target.toml"
expect 'target.toml:6:30: dispersions."filters.radar.r_inflaton": unknown dispersion target (did you mean filters.radar.r_inflation?)' \
  "$navmc" validate "$d/target.toml"
# Nothing close: CLI11's message, still exit 2.
expect "not expected" "$navmc" zzzzzzzz
