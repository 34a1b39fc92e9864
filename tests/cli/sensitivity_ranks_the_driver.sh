#!/usr/bin/env bash
# navmc sensitivity on a small Latin-hypercube campaign where one dispersion clearly drives a
# metric: the radar filter's R inflation (R = inflation × the EGI's reported covariance) sets
# its mean NIS of the EGI position updates (NIS ∝ 1/inflation), so it must rank first there with
# ρ < 0 and intervals (ρ and S_i) excluding 0, ahead of a lever-arm error, a mounting error [deg],
# a preset choice and an epoch. Also: the results file passes the layout check (which requires
# each /runs/params/<target>'s `nominal`), the nominals are the campaign's in the file's units,
# and the text report lists the same first row.
#
# usage: sensitivity_ranks_the_driver.sh NAVMC PYTHON SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc_python_src "$@"
make_workdir

dispersions='dispersions={"filters.radar.r_inflation" = {uniform = [0.3, 10.0]},
 "truth.sensors.radar_imu.lever_arm_m" = {normal = {mean = [6.2, 0.0, 0.4], sigma = 0.01}},
 "filter.sensors.radar_imu.mount_deg" = {normal = {mean = [0.0, 3.0, 1.0], sigma = 0.01}},
 "sensors.radar_imu.grade" = {choice = ["tactical_mems", "tactical_rlg"]},
 "scenario.epoch" = {uniform_time = ["2021-02-23T00:00:00Z", "2021-02-24T00:00:00Z"]}}'
run_and_check_layout "$src/campaigns/paper_case.toml" "$d/s.h5" --runs 40 --set scenario.duration_s=20 \
  --set campaign.sampling=latin_hypercube --set "$(tr -d '\n' <<<"$dispersions")"
"$navmc" sensitivity "$d/s.h5" --metric radar/nis_mean/egi_position --metric radar/rms/pos --json > "$d/s.json"
"$python" - "$d/s.json" "$d/s.h5" <<'PY'
import json, math, sys
import h5py
r = json.load(open(sys.argv[1]))
nis = r["metrics"][0]
assert nis["metric"] == "radar/nis_mean/egi_position" and r["sampling"] == "latin_hypercube", nis["metric"]
top = nis["dispersions"][0]
print(f"n = {nis['n']}: first {top['dispersion']} rho {top['rho']}, S_i {top['s_i']}")
assert nis["n"] >= 30, nis["n"]
assert top["dispersion"] == "filters.radar.r_inflation", top
assert top["rho"]["value"] < -0.8 and top["rho"]["excludes_zero"] and top["rho"]["hi"] < 0, top
assert top["s_i"]["value"] > 0.5 and top["s_i"]["excludes_zero"], top
labels = [d["dispersion"] for d in nis["dispersions"]]
assert sorted(labels) == sorted(["filters.radar.r_inflation", "scenario.epoch", "sensors.radar_imu.grade"]
                                + [f"truth.sensors.radar_imu.lever_arm_m[{k}]" for k in range(3)]
                                + [f"filter.sensors.radar_imu.mount_deg[{k}]" for k in range(3)]), labels
grade = next(d for d in nis["dispersions"] if d["kind"] == "preset")
assert grade["kruskal_wallis"]["groups"] == 2, grade
# Nominals in the samples' units, of the side each target sets.
with h5py.File(sys.argv[2], "r") as f:
    p = f["runs/params"]
    assert p["filters.radar.r_inflation"].attrs["nominal"] == 1.0
    assert list(p["truth.sensors.radar_imu.lever_arm_m"].attrs["nominal"]) == [6.2, 0.0, 0.4]
    mount = p["filter.sensors.radar_imu.mount_deg"]
    assert mount.attrs["units"] == "degree"
    assert all(math.isclose(a, b, rel_tol=1e-14, abs_tol=1e-14) for a, b in zip(mount.attrs["nominal"], [0.0, 3.0, 1.0]))
    assert p["sensors.radar_imu.grade"].attrs["nominal"] == "tactical_mems"
    assert p["scenario.epoch"].attrs["nominal"] == 1614038400 * 10**9  # 2021-02-23T00:00:00Z
print("sensitivity OK")
PY
"$navmc" sensitivity "$d/s.h5" --metric radar/nis_mean/egi_position > "$d/s.txt"
grep -E '^ +1  filters\.radar\.r_inflation +-0\.[89][0-9]* +\[' "$d/s.txt"
