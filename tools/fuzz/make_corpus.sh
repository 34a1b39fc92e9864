#!/usr/bin/env bash
# The fuzz targets' corpus, from the shipped files (tools/fuzz/README.md):
#   make_corpus.sh OUT SOURCE_DIR SHARED_DATA_DIR NAVMC
# OUT/campaign  every campaigns/*.toml
# OUT/set       a few --set override lists on top of shipped campaigns (fuzz_set.cpp's format)
# OUT/rinex     data/gnss/*.10n|*.rnx whole, and short heads (the header and the first records,
#               of every satellite system), also of SHARED_DATA_DIR/gnss's files
# OUT/sp3       data/gnss/*.sp3 whole, and heads of 12 epochs (the header's count set to 12)
# OUT/results   three small results files written by NAVMC (3 runs of 10 s each): the 6-DOF
#               paper case (dispersions), its kinematic variant, the loosely coupled gnss_day
# SHARED_DATA_DIR may be absent (a clone without the reference data): its files are then left
# out, and the script says so.
set -euo pipefail

if [[ $# -ne 4 ]]; then
  echo "usage: $0 OUT SOURCE_DIR SHARED_DATA_DIR NAVMC" >&2
  exit 2
fi
out=$1 src=$2 shared=$3 navmc=$4

rm -rf "$out"
mkdir -p "$out"/{campaign,set,rinex,sp3,results}

# --- campaign files
cp "$src"/campaigns/*.toml "$out/campaign/"

# --- --set overrides: base campaign (file stem) on the first line, one override a line
write_set() {  # NAME BASE OVERRIDE...
  local name=$1 base=$2
  shift 2
  [[ -f "$src/campaigns/$base.toml" ]] || return 0
  { echo "@$base"; printf '%s\n' "$@"; } > "$out/set/$name"
}
write_set kinematic_duration paper_case_kinematic 'scenario.duration_s=10'
write_set kinematic_epoch_lever paper_case_kinematic 'scenario.epoch=2020-06-25T12:00:00Z' \
  'sensors.radar_imu.lever_arm_m=[6.0,0,0.4]'
write_set paper_runs_grade paper_case 'campaign.runs=200' 'sensors.radar_imu.grade=tactical_rlg'
write_set paper_wind paper_case 'scenario.wind.speed_mps=5' 'scenario.duration_s=20'
write_set gnss_mask gnss_day 'sensors.gnss.mask_deg=15'
write_set heading_record heading_error 'scenario.duration_s=50' 'record.timeseries_rate_hz=2'
write_set sweep_ukf imu_grade_sweep 'filters.radar.type="ukf"'
write_set grid_runs filter_tuning_grid 'campaign.grid_repeats=5' 'campaign.runs=100'
write_set turbulence wind_turbulence 'campaign.runs=10'
write_set dispersions_table paper_case_kinematic \
  'dispersions={ "sensors.egi.tau_s" = { uniform = [10.0, 100.0] } }' 'campaign.runs=8'

# --- RINEX navigation files
rinex_head() {  # FILE N: the header, then the first N records of each system letter
  awk -v n="$2" '
    function starts_record(l) {
      return length(l) > 0 && (substr(l, 1, 1) != " " || (substr(l, 1, 3) != "   " && substr(l, 2, 1) ~ /[0-9]/))
    }
    !body { print; if ($0 ~ /END OF HEADER/) body = 1; next }
    starts_record($0) { sys = substr($0, 1, 1); if (sys ~ /[ 0-9]/) sys = "G"; keep = (++count[sys] <= n) }
    keep' "$1"
}
add_rinex() {  # FILE PREFIX
  local f=$1 base
  base=$(basename "$f")
  [[ -e "$out/rinex/$base" ]] && cmp -s "$f" "$out/rinex/$base" && return 0
  if [[ $(stat -c %s "$f") -le 600000 ]]; then cp "$f" "$out/rinex/$base"; fi
  rinex_head "$f" 3 > "$out/rinex/$base.head3"
}
for f in "$src"/data/gnss/*.[0-9][0-9]n "$src"/data/gnss/*.rnx; do [[ -f $f ]] && add_rinex "$f"; done

# --- SP3 files
sp3_head() {  # FILE N: the header, the first N epochs, EOF; line 1's epoch count set to N
  awk -v n="$2" '
    NR == 1 { printf "%s%7d%s\n", substr($0, 1, 32), n, substr($0, 40); next }
    /^\*/ { if (++epochs > n) { print "EOF"; exit } }
    /^EOF/ { print; exit }
    { print }' "$1"
}
add_sp3() {
  local f=$1 base
  base=$(basename "$f")
  [[ -e "$out/sp3/$base" ]] && cmp -s "$f" "$out/sp3/$base" && return 0
  if [[ $(stat -c %s "$f") -le 300000 ]]; then cp "$f" "$out/sp3/$base"; fi
  sp3_head "$f" 12 > "$out/sp3/$base.head12"
}
for f in "$src"/data/gnss/*.sp3 "$src"/data/gnss/*.SP3; do [[ -f $f ]] && add_sp3 "$f"; done

if [[ -d "$shared/gnss" ]]; then
  for f in "$shared"/gnss/*.[0-9][0-9]n "$shared"/gnss/*.rnx; do [[ -f $f ]] && add_rinex "$f"; done
  for f in "$shared"/gnss/*.sp3 "$shared"/gnss/*.SP3; do [[ -f $f ]] && add_sp3 "$f"; done
else
  echo "make_corpus.sh: no reference data at $shared/gnss: the RINEX and SP3 corpus holds the repository's files only"
fi

# --- results files
run() {  # CAMPAIGN OUT OVERRIDE...
  local c=$1 o=$2
  shift 2
  local sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  "$navmc" run "$src/campaigns/$c.toml" --runs 3 --set scenario.duration_s=10 "${sets[@]}" \
    -o "$out/results/$o" -q -j 1
}
run paper_case paper_case.h5 record.full_timeseries_runs=1
run paper_case_kinematic kinematic.h5 record.timeseries_rate_hz=1
run gnss_day gnss_day.h5 record.full_timeseries_runs=1

echo "make_corpus.sh: corpus in $out:" \
  "$(for d in campaign set rinex sp3 results; do printf '%s %s, ' "$d" "$(ls "$out/$d" | wc -l)"; done)"
