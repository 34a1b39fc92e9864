# The command-line program (navmc): its tests.
add_test(NAME cli_smoke COMMAND navmc --version)
set_tests_properties(cli_smoke PROPERTIES PASS_REGULAR_EXPRESSION "navmc [0-9]+\\.[0-9]+\\.[0-9]+")

# The command-line program: version, the demo's figures, and exit code 2 on bad input.
add_test(NAME cli_demo_json COMMAND navmc demo --json)
set_tests_properties(cli_demo_json PROPERTIES PASS_REGULAR_EXPRESSION "\"closure\": \\{\"final_pos_m\": ")
add_test(NAME cli_bad_preset_exits_2
         COMMAND sh -c "\"$0\" demo --preset no_such_preset; test $? -eq 2" $<TARGET_FILE:navmc>)
add_test(NAME cli_bad_rate_exits_2
         COMMAND sh -c "\"$0\" demo --rate-hz 3; test $? -eq 2" $<TARGET_FILE:navmc>)
add_test(NAME cli_unknown_option_exits_2
         COMMAND sh -c "\"$0\" demo --no-such-option; test $? -eq 2" $<TARGET_FILE:navmc>)


# navmc imu: presets, the Allan experiment's JSON, its HDF5 file read by the plotting script.
add_test(NAME cli_imu_presets_json COMMAND navmc imu presets --json)
set_tests_properties(cli_imu_presets_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"name\": \"navigation\".*\"name\": \"consumer\"")
add_test(NAME cli_imu_allan_json COMMAND navmc imu allan --grade tactical_rlg --hours 0.2 --json)
set_tests_properties(cli_imu_allan_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"gyro\": {\"arw_deg_per_rt_h\": {\"configured\": [0-9.e-]+, \"estimated\": \\[.*\"bias_instability_ug\"")
add_test(NAME cli_imu_allan_unknown_grade_exits_2
         COMMAND sh -c "\"$0\" imu allan --grade tactical_memz; test $? -eq 2" $<TARGET_FILE:navmc>)
add_test(NAME cli_imu_allan_h5_and_plot
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" imu allan --grade consumer --hours 0.2 -o \"$d/a.h5\" >/dev/null; \"$1\" \"$2\" \"$d/a.h5\" -o \"$d/a.png\" >/dev/null; test -s \"$d/a.png\"; \"$0\" imu allan --grade consumer --hours 0.2 -o \"$d/a.h5\" >/dev/null 2>&1 && exit 1; exit 0"
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR}/tools/plot_allan.py)
# The main job's JSON is valid and carries the figures it claims.
add_test(NAME cli_demo_json_figures
         COMMAND sh -c "\"$0\" demo --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); assert d['closure']['final_pos_m'] < 1e-3, d; p = d['paper_case']; assert p['radar_position_rms_m'] < p['egi_position_rms_m'], p; assert p['min_fraction_inside_3sigma'] >= 0.99, p\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON})

# navmc run / rerun / summarize on the paper's campaign, shortened: the results file passes the
# documented-layout check (and a copy missing /runs/status fails it), a rerun reproduces its row bit for bit, the plots are drawn, and bad
# input exits 2 with file:line and leaves no results file behind.
add_test(NAME cli_run_rerun_summarize_layout_plots
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" run \"$2/campaigns/paper_case.toml\" --runs 24 --set scenario.duration_s=20 -o \"$d/p.h5\" -q; \"$1\" \"$2/tests/cli/check_results_layout.py\" \"$d/p.h5\"; cp \"$d/p.h5\" \"$d/broken.h5\"; \"$1\" -c \"import h5py, sys; f = h5py.File(sys.argv[1], 'a'); del f['runs/status']\" \"$d/broken.h5\"; if \"$1\" \"$2/tests/cli/check_results_layout.py\" \"$d/broken.h5\" >/dev/null; then exit 1; fi; \"$0\" rerun \"$d/p.h5\" --run 7 | grep 'bit-identical: all'; \"$0\" summarize \"$d/p.h5\" --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); assert d['ok'] == 24, d; assert 0 < d['filters']['radar']['anees']['time_average'] < 100, d\"; \"$1\" \"$2/tools/plot_campaign.py\" \"$d/p.h5\" -o \"$d/plots\" >/dev/null; ls \"$d/plots\" | grep -q png; \"$0\" run \"$2/campaigns/paper_case.toml\" --runs 24 -o \"$d/p.h5\" -q 2>/dev/null && exit 1; exit 0"
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
add_test(NAME cli_run_loosely_coupled_layout
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" run \"$2/campaigns/paper_case.toml\" --runs 8 --set scenario.duration_s=20 --set sensors.egi.mode=loosely_coupled -o \"$d/l.h5\" -q; \"$1\" \"$2/tests/cli/check_results_layout.py\" \"$d/l.h5\"; \"$0\" summarize \"$d/l.h5\" | grep -q '^egi filter'"
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
function(navmc_bad_campaign_test name text expect)
  add_test(NAME cli_run_bad_input_${name}_exits_2
           COMMAND sh -c "d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; printf '%s\\n' \"$1\" > \"$d/bad.toml\"; \"$0\" run \"$d/bad.toml\" -o \"$d/out.h5\" 2> \"$d/err\"; rc=$?; cat \"$d/err\"; test $rc -eq 2 && test ! -e \"$d/out.h5\" && grep -q 'bad.toml:[0-9]*:[0-9]*: ' \"$d/err\" && grep -q -- \"$2\" \"$d/err\""
                   $<TARGET_FILE:navmc> "${text}" "${expect}")
endfunction()
navmc_bad_campaign_test(malformed "[campaign\nname = 1" "bad.toml:1")
navmc_bad_campaign_test(misspelt_key "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\nlever_arm = [1, 2, 3]" "sensors.radar_imu.lever_arm")
navmc_bad_campaign_test(wrong_type "[campaign]\nname = 'x'\nruns = 'two'\nseed = 1" "campaign.runs")
navmc_bad_campaign_test(negative_sigma "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[dispersions]\n'sensors.egi.tau_s' = { normal = { mean = 1.0, sigma = -1.0 } }" "sensors.egi.tau_s")
navmc_bad_campaign_test(unknown_preset "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\ngrade = 'tactical_memz'" "sensors.radar_imu.grade")
add_test(NAME cli_kill_9_then_resume_equals_uninterrupted
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$1\" \"$2/tests/cli/kill_resume_test.py\" \"$0\" \"$2/campaigns/paper_case.toml\" \"$d\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_kill_9_then_resume_equals_uninterrupted PROPERTIES TIMEOUT 300)

# navmc validate (campaign files): every committed campaign file validates (exit 0, ends with
# "campaign OK"); a bad file, or a bad --set override, exits 2 with FILE:LINE:COL and the key path.
file(GLOB NAVMC_CAMPAIGN_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/campaigns/*.toml")
foreach(campaign_file IN LISTS NAVMC_CAMPAIGN_FILES)
  get_filename_component(campaign_name "${campaign_file}" NAME_WE)
  add_test(NAME navmc_validate_${campaign_name}
           COMMAND sh -c "out=$(\"$0\" validate \"$1\" --samples 3) || exit 1; printf '%s\\n' \"$out\" | tail -n 1 | grep -qx 'campaign OK'"
                   $<TARGET_FILE:navmc> "${campaign_file}")
endforeach()
function(navmc_validate_bad_test name text expect)
  add_test(NAME navmc_validate_bad_${name}_exits_2
           COMMAND sh -c "d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; printf '%s\\n' \"$1\" > \"$d/bad.toml\"; \"$0\" validate \"$d/bad.toml\" > /dev/null 2> \"$d/err\"; rc=$?; cat \"$d/err\"; test $rc -eq 2 && grep -qF -- \"$2\" \"$d/err\""
                   $<TARGET_FILE:navmc> "${text}" "${expect}")
endfunction()
navmc_validate_bad_test(misspelt_key "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\nlever_arm = [1, 2, 3]"
                        "bad.toml:6:1: sensors.radar_imu.lever_arm: unknown key")
navmc_validate_bad_test(choice_on_vec3 "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[dispersions]\n'sensors.radar_imu.lever_arm_m' = { choice = ['a'] }"
                        "bad.toml:6:35: dispersions.\"sensors.radar_imu.lever_arm_m\": choice is for preset targets only")
navmc_validate_bad_test(grid_runs "[campaign]\nname = 'x'\nruns = 5\nseed = 1\nsampling = 'grid'\n[dispersions]\n'filters.radar.r_inflation' = { grid = [1.0, 2.0] }"
                        "bad.toml:3:8: campaign.runs: must equal the grid's 2 combinations x 1 repeats")
add_test(NAME navmc_validate_bad_set_exits_2
         COMMAND sh -c "\"$0\" validate \"$1\" --set sensors.radar_imu.grade=foo > /dev/null 2> /dev/null; test $? -eq 2 && \"$0\" validate \"$1\" --set sensors.radar_imu.grade=foo 2>&1 >/dev/null | grep -qF -- '--set[0]:1:25: sensors.radar_imu.grade: must be one of'"
                 $<TARGET_FILE:navmc> "${PROJECT_SOURCE_DIR}/campaigns/paper_case.toml")


# navmc gnss: the sky on the built-in constellation (JSON keys, DOP ordering), broadcast − precise
# on the two reference days against the README's figures (skipped without shared/data), and bad
# input (missing or garbled files, a bad time) exits 2 naming the file and line.
add_test(NAME cli_gnss_sky_builtin_json
         COMMAND sh -c "\"$0\" gnss sky --builtin --lat-deg 37.5665 --lon-deg 126.978 --alt-m 3048 --time 2021-02-23T00:00:00Z --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); assert d['visible'] >= 5 and d['visible'] == len(d['satellites']), d; p = d['dop']; assert 0 < p['hdop'] <= p['pdop'] <= p['gdop'] < 6 and p['vdop'] <= p['pdop'], p; assert all(s['elevation_deg'] >= 10 for s in d['satellites']), d; assert d['time_gpst'].endswith('00:00:18 GPST'), d\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON})
add_test(NAME cli_gnss_orbit_check_matches_the_readme
         COMMAND sh -c "d=\"$2\"; test -f \"$d/brdc1820.10n\" || { echo \"shared data not found under $d: skipped\"; exit 77; }; set -e; \"$0\" gnss orbit-check --nav \"$d/brdc1820.10n\" --sp3 \"$d/igs15904.sp3\" --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); keys = {'n', 'rms_3d_m', 'max_3d_m', 'rms_radial_m', 'rms_along_m', 'rms_cross_m', 'mean_radial_m', 'excluded', 'per_satellite'}; assert keys <= set(d), set(d); assert d['n'] == 2880 and abs(d['rms_3d_m'] - 1.87) < 0.1 and d['max_3d_m'] < 6 and d['mean_radial_m'] < 0, d; x = {e['sat']: e['reason'] for e in d['excluded']}; assert 'G23 record at line 1089' in x['G01'], x\"; \"$0\" gnss orbit-check --nav \"$d/MOJN00DNK_R_20201770000_01D_MN.rnx\" --sp3 \"$d/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3\" --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); assert d['n'] == 2081 and abs(d['rms_3d_m'] - 1.41) < 0.1, d\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${NAVMC_SHARED_DATA_DIR}/gnss)
set_tests_properties(cli_gnss_orbit_check_matches_the_readme PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli_gnss_bad_input_exits_2
         COMMAND sh -c "d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; printf '     2.10           N: GPS NAV DATA                         RINEX VERSION / TYPE\\n                                                            END OF HEADER\\n 1 10  7  1  0  0  0.0 garbage\\n' > \"$d/bad.nav\"; \"$0\" gnss sky --nav \"$d/bad.nav\" --lat-deg 0 --lon-deg 0 --alt-m 0 --time 2010-07-01T00:00:00Z 2> \"$d/e1\"; r1=$?; \"$0\" gnss orbit-check --nav \"$d/missing.nav\" --sp3 \"$d/missing.sp3\" 2> \"$d/e2\"; r2=$?; \"$0\" gnss sky --builtin --lat-deg 0 --lon-deg 0 --alt-m 0 --time yesterday 2> \"$d/e3\"; r3=$?; cat \"$d/e1\" \"$d/e2\" \"$d/e3\"; test $r1 -eq 2 && test $r2 -eq 2 && test $r3 -eq 2 && grep -q 'bad.nav:3: ' \"$d/e1\" && grep -q 'missing.nav: cannot open' \"$d/e2\" && grep -q -- '--time = yesterday' \"$d/e3\""
                 $<TARGET_FILE:navmc>)

# navmc aircraft trim: the book's Table 3.6-3 case in JSON with the issue's keys, and an
# untrimmable request exits 2 naming the saturated control.
add_test(NAME cli_aircraft_trim_json
         COMMAND sh -c "\"$0\" aircraft trim --vt-fps 502 --alt-ft 0 --xcg 0.35 --json | \"$1\" -c \"import json, sys; d = json.load(sys.stdin); keys = {'throttle', 'elevator_deg', 'aileron_deg', 'rudder_deg', 'alpha_rad', 'beta_rad', 'phi_rad', 'theta_rad', 'residual'}; assert keys <= set(d), set(d); assert abs(d['throttle'] - 0.1385) < 5e-5 and abs(d['elevator_deg'] + 0.7588) < 5e-5 and abs(d['alpha_rad'] - 0.03691) < 5e-6 and d['residual'] < 1e-20, d\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON})
add_test(NAME cli_aircraft_untrimmable_exits_2
         COMMAND sh -c "d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" aircraft trim --vt-fps 80 --alt-ft 0 2> \"$d/err\"; rc=$?; cat \"$d/err\"; test $rc -eq 2 && grep -q 'cannot trim' \"$d/err\" && grep -q 'at bound: elevator' \"$d/err\""
                 $<TARGET_FILE:navmc>)

# navmc aircraft fly (the 6-DOF truth of one run): the paper case's run 2 for 20 s writes an HDF5
# file whose trajectories, flight log, passes and trim an h5py one-liner reads with the JSON's
# figures; the same run again is the same truth bit for bit, another run another one; an existing
# output is refused (exit 2) unless --overwrite; a kinematic campaign is refused (exit 2).
add_test(NAME cli_aircraft_fly_h5_json
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; c=\"$2/campaigns/paper_case.toml\"; \"$0\" aircraft fly \"$c\" --run 2 --set scenario.duration_s=20 -o \"$d/a.h5\" --json > \"$d/a.json\"; \"$0\" aircraft fly \"$c\" --run 2 --set scenario.duration_s=20 -o \"$d/b.h5\" > /dev/null; \"$0\" aircraft fly \"$c\" --run 3 --set scenario.duration_s=20 -o \"$d/c.h5\" > /dev/null; \"$1\" -c \"import h5py, json, sys, numpy as np; j = json.load(open(sys.argv[1])); a, b, c = (h5py.File(p, 'r') for p in sys.argv[2:5]); n = a['body/t_s'].shape[0]; assert n == 2001 and a['radar_imu/lat'].shape == (n,) and a['radar_imu/q_b_n'].shape == (n, 4) and a['body/v_eb_n'].shape == (n, 3) and a['body/euler'].shape == (n, 3) and a['radar_imu/imu/dv_ib_b'].shape == (n - 1, 3), list(a['body']); assert a['flight/log/airspeed'].shape == (round(20 * a.attrs['dynamics_rate_hz']),) and j['dynamics_steps'] == a['flight/log/t_s'].shape[0] and abs(a['flight/log/airspeed'][()].mean() - 200) < 2 and a['flight/log/load_factor'].attrs['units'] == '1', a['flight/log/airspeed'][()].mean(); p = a['flight/passes/lateral_miss'][()]; assert len(p) == j['waypoints_passed'] == 1 and abs(abs(p).max() - j['max_lateral_miss_m']) < 1e-12, (p, j); assert a['flight'].attrs['saturated_steps'] == j['saturated_steps'] and a['flight/trim'].attrs['residual'] == j['trim_residual'] and j['wall_time_s'] > 0, j; assert abs(a['flight/trim'].attrs['throttle'] - 0.2359) < 1e-3; assert a.attrs['run'] == 2 and a.attrs['turbulence'] == 'light'; assert all(np.array_equal(a[k][()], b[k][()]) for k in ('body/lat', 'body/h', 'radar_imu/v_eb_n', 'flight/log/elevator')); assert not np.array_equal(a['body/h'][()], c['body/h'][()])\" \"$d/a.json\" \"$d/a.h5\" \"$d/b.h5\" \"$d/c.h5\"; if \"$0\" aircraft fly \"$c\" --set scenario.duration_s=20 -o \"$d/a.h5\" 2> \"$d/err\"; then exit 1; else test $? -eq 2; fi; grep -q 'exists; pass --overwrite' \"$d/err\"; \"$0\" aircraft fly \"$c\" --set scenario.duration_s=20 -o \"$d/a.h5\" --overwrite > /dev/null; if \"$0\" aircraft fly \"$c\" --set scenario.truth=kinematic --set scenario.route=paper_weave_north 2> \"$d/err2\"; then exit 1; fi; cat \"$d/err2\"; grep -q 'scenario.wind' \"$d/err2\"; if \"$0\" aircraft fly \"$2/campaigns/imu_grade_sweep.toml\" 2> \"$d/err3\"; then exit 1; else test $? -eq 2; fi; grep -q 'must be \"aircraft_6dof\"' \"$d/err3\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# 6-DOF campaign keys: a bad value, or a key of the other truth source, exits 2 naming file:line:col and the key.
navmc_validate_bad_test(six_dof_turbulence "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario]\ntruth = 'aircraft_6dof'\n[scenario.wind]\nturbulence = 'strong'"
                        "bad.toml:8:14: scenario.wind.turbulence: must be one of: off, light, moderate, severe")
navmc_validate_bad_test(kinematic_wind "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario.wind]\nspeed_mps = 5.0"
                        "bad.toml:5:1: scenario.wind: is used with truth = \"aircraft_6dof\" only")
navmc_validate_bad_test(six_dof_dynamics_rate "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario]\ntruth = 'aircraft_6dof'\ndynamics_rate_hz = 40"
                        "bad.toml:7:20: scenario.dynamics_rate_hz: must divide truth_rate_hz = 100 Hz")
# The 6-DOF campaign with dispersed wind, turbulence severity and centre of gravity, shortened:
# every run ends ok and the results file passes the layout check.
add_test(NAME cli_run_wind_turbulence_layout
         COMMAND sh -c "set -e; d=$(mktemp -d); trap 'rm -rf \"$d\"' EXIT; \"$0\" run \"$2/campaigns/wind_turbulence.toml\" --runs 6 --set scenario.duration_s=30 -o \"$d/w.h5\" -q; \"$1\" \"$2/tests/cli/check_results_layout.py\" \"$d/w.h5\"; \"$0\" summarize \"$d/w.h5\" --json | \"$1\" -c \"import json, sys, h5py, numpy as np; d = json.load(sys.stdin); assert d['ok'] == 6, d; f = d['flight']; assert f['routes_complete'] == 0 and f['max_lateral_miss_m'] is None, f; r = h5py.File(sys.argv[1], 'r')['runs/flight']; assert f['routes_complete'] == int(r['route_complete'][()].sum()) and f['runs_saturated'] == int((r['saturated_steps'][()] > 0).sum()), (f, r['saturated_steps'][()]); lat = r['max_lateral_miss_m'][()]; assert (f['max_lateral_miss_m'] is None) == bool(np.isnan(lat).all()), (f, lat)\" \"$d/w.h5\""
                 $<TARGET_FILE:navmc> ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
