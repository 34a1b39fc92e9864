# The command-line program. Each test beyond a bare `navmc ARGS` is a script in this folder
# (bash SCRIPT.sh NAVMC ...), the scripts sharing lib.sh: test cli_X runs X.sh, and each family
# registered by a function or loop below runs one parameterized script (exits_2.sh,
# run_bad_input.sh, validate_campaign.sh, validate_bad_input.sh).
set(NAVMC_CLI "$<TARGET_FILE:navmc>")
set(NAVMC_CLI_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# Version, the demo's figures, and exit code 2 on bad input.
add_test(NAME cli_smoke COMMAND navmc --version)
set_tests_properties(cli_smoke PROPERTIES PASS_REGULAR_EXPRESSION "navmc [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli_demo_json COMMAND navmc demo --json)
set_tests_properties(cli_demo_json PROPERTIES PASS_REGULAR_EXPRESSION "\"closure\": \\{\"final_pos_m\": ")
add_test(NAME cli_bad_preset_exits_2 COMMAND bash ${NAVMC_CLI_DIR}/exits_2.sh ${NAVMC_CLI} demo --preset no_such_preset)
add_test(NAME cli_bad_rate_exits_2 COMMAND bash ${NAVMC_CLI_DIR}/exits_2.sh ${NAVMC_CLI} demo --rate-hz 3)
add_test(NAME cli_unknown_option_exits_2 COMMAND bash ${NAVMC_CLI_DIR}/exits_2.sh ${NAVMC_CLI} demo --no-such-option)
# The main job's JSON is valid and carries the figures it claims.
add_test(NAME cli_demo_json_figures COMMAND bash ${NAVMC_CLI_DIR}/demo_json_figures.sh ${NAVMC_CLI} ${NAVMC_PYTHON})

# navmc imu: presets, the Allan experiment's JSON, its HDF5 file read by the plotting script.
add_test(NAME cli_imu_presets_json COMMAND navmc imu presets --json)
set_tests_properties(cli_imu_presets_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"name\": \"navigation\".*\"name\": \"consumer\"")
add_test(NAME cli_imu_allan_json COMMAND navmc imu allan --grade tactical_rlg --hours 0.2 --json)
set_tests_properties(cli_imu_allan_json PROPERTIES
  PASS_REGULAR_EXPRESSION "\"gyro\": {\"arw_deg_per_rt_h\": {\"configured\": [0-9.e-]+, \"estimated\": \\[.*\"bias_instability_ug\"")
add_test(NAME cli_imu_allan_unknown_grade_exits_2
         COMMAND bash ${NAVMC_CLI_DIR}/exits_2.sh ${NAVMC_CLI} imu allan --grade tactical_memz)
add_test(NAME cli_imu_allan_h5_and_plot
         COMMAND bash ${NAVMC_CLI_DIR}/imu_allan_h5_and_plot.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})

# navmc run / rerun / summarize on the paper's campaign, shortened, and its loosely coupled variant.
add_test(NAME cli_run_rerun_summarize_layout_plots
         COMMAND bash ${NAVMC_CLI_DIR}/run_rerun_summarize_layout_plots.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
add_test(NAME cli_run_loosely_coupled_layout
         COMMAND bash ${NAVMC_CLI_DIR}/run_loosely_coupled_layout.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# navmc compare: side by side, and incomparable files refused (exit 2).
add_test(NAME cli_compare_files COMMAND bash ${NAVMC_CLI_DIR}/compare_files.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# Grouped statistics, verdicts and display units in navmc summarize (the tuning grid, shortened).
add_test(NAME cli_summarize_groups
         COMMAND bash ${NAVMC_CLI_DIR}/summarize_groups.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# A bad campaign file exits 2 with file:line:col and `expect`, and leaves no results file behind.
function(navmc_bad_campaign_test name text expect)
  add_test(NAME cli_run_bad_input_${name}_exits_2
           COMMAND bash ${NAVMC_CLI_DIR}/run_bad_input.sh ${NAVMC_CLI} "${text}" "${expect}")
endfunction()
navmc_bad_campaign_test(malformed "[campaign\nname = 1" "bad.toml:1")
navmc_bad_campaign_test(misspelt_key "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\nlever_arm = [1, 2, 3]" "sensors.radar_imu.lever_arm")
navmc_bad_campaign_test(wrong_type "[campaign]\nname = 'x'\nruns = 'two'\nseed = 1" "campaign.runs")
navmc_bad_campaign_test(negative_sigma "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[dispersions]\n'sensors.egi.tau_s' = { normal = { mean = 1.0, sigma = -1.0 } }" "sensors.egi.tau_s")
navmc_bad_campaign_test(unknown_preset "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\ngrade = 'tactical_memz'" "sensors.radar_imu.grade")
# Crash consistency (no retries): kill -9 at seeded random instants; kill just before every
# 23rd call that changes a file (an LD_PRELOAD shim counts them: every checkpoint and the final
# assembly), whole and torn; SIGINT. Each resume equals the uninterrupted run bit for bit.
add_library(navmc_kill_at_write SHARED "${PROJECT_SOURCE_DIR}/tests/support/kill_at_write.cpp")
target_link_libraries(navmc_kill_at_write PRIVATE dl)
set_target_properties(navmc_kill_at_write PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
add_test(NAME cli_kill_9_then_resume_equals_uninterrupted
         COMMAND bash ${NAVMC_CLI_DIR}/kill_9_then_resume_equals_uninterrupted.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR} random --trials 8 --seed 16)
add_test(NAME cli_kill_at_every_write_then_resume
         COMMAND bash ${NAVMC_CLI_DIR}/kill_9_then_resume_equals_uninterrupted.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR} sweep --shim $<TARGET_FILE:navmc_kill_at_write> --every 31)
add_test(NAME cli_kill_torn_write_then_resume
         COMMAND bash ${NAVMC_CLI_DIR}/kill_9_then_resume_equals_uninterrupted.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR} sweep --shim $<TARGET_FILE:navmc_kill_at_write> --every 97 --torn)
add_test(NAME cli_sigint_stops_cleanly_then_resume
         COMMAND bash ${NAVMC_CLI_DIR}/kill_9_then_resume_equals_uninterrupted.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR} sigint)
set_tests_properties(cli_kill_9_then_resume_equals_uninterrupted cli_kill_at_every_write_then_resume
                     cli_kill_torn_write_then_resume cli_sigint_stops_cleanly_then_resume PROPERTIES TIMEOUT 400)

# navmc validate (campaign files): every committed campaign file validates (exit 0, ends with
# "campaign OK"); a bad file, or a bad --set override, exits 2 with FILE:LINE:COL and the key path.
file(GLOB NAVMC_CAMPAIGN_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/campaigns/*.toml")
foreach(campaign_file IN LISTS NAVMC_CAMPAIGN_FILES)
  get_filename_component(campaign_name "${campaign_file}" NAME_WE)
  add_test(NAME navmc_validate_${campaign_name}
           COMMAND bash ${NAVMC_CLI_DIR}/validate_campaign.sh ${NAVMC_CLI} "${campaign_file}")
endforeach()
function(navmc_validate_bad_test name text expect)
  add_test(NAME navmc_validate_bad_${name}_exits_2
           COMMAND bash ${NAVMC_CLI_DIR}/validate_bad_input.sh ${NAVMC_CLI} "${text}" "${expect}")
endfunction()
navmc_validate_bad_test(misspelt_key "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[sensors.radar_imu]\nlever_arm = [1, 2, 3]"
                        "bad.toml:6:1: sensors.radar_imu.lever_arm: unknown key")
navmc_validate_bad_test(choice_on_vec3 "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[dispersions]\n'sensors.radar_imu.lever_arm_m' = { choice = ['a'] }"
                        "bad.toml:6:35: dispersions.\"sensors.radar_imu.lever_arm_m\": choice is for preset targets only")
navmc_validate_bad_test(grid_runs "[campaign]\nname = 'x'\nruns = 5\nseed = 1\nsampling = 'grid'\n[dispersions]\n'filters.radar.r_inflation' = { grid = [1.0, 2.0] }"
                        "bad.toml:3:8: campaign.runs: must equal the grid's 2 combinations x 1 repeats")
# 6-DOF campaign keys: a bad value, or a key of the other truth source, exits 2 naming file:line:col and the key.
navmc_validate_bad_test(six_dof_turbulence "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario]\ntruth = 'aircraft_6dof'\n[scenario.wind]\nturbulence = 'strong'"
                        "bad.toml:8:14: scenario.wind.turbulence: must be one of: off, light, moderate, severe")
navmc_validate_bad_test(kinematic_wind "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario.wind]\nspeed_mps = 5.0"
                        "bad.toml:5:1: scenario.wind: is used with truth = \"aircraft_6dof\" only")
navmc_validate_bad_test(six_dof_dynamics_rate "[campaign]\nname = 'x'\nruns = 2\nseed = 1\n[scenario]\ntruth = 'aircraft_6dof'\ndynamics_rate_hz = 40"
                        "bad.toml:7:20: scenario.dynamics_rate_hz: must divide truth_rate_hz = 100 Hz")
add_test(NAME navmc_validate_bad_set_exits_2
         COMMAND bash ${NAVMC_CLI_DIR}/validate_bad_set.sh
                 ${NAVMC_CLI} "${PROJECT_SOURCE_DIR}/campaigns/paper_case.toml")

# navmc gnss: the sky on the built-in constellation (JSON keys, DOP ordering), broadcast − precise
# on the two reference days against the README's figures (skipped without shared/data), and bad
# input (missing or garbled files, a bad time) exits 2 naming the file and line.
add_test(NAME cli_gnss_sky_builtin_json
         COMMAND bash ${NAVMC_CLI_DIR}/gnss_sky_builtin_json.sh ${NAVMC_CLI} ${NAVMC_PYTHON})
add_test(NAME cli_gnss_orbit_check_matches_the_readme
         COMMAND bash ${NAVMC_CLI_DIR}/gnss_orbit_check_matches_the_readme.sh
                 ${NAVMC_CLI} ${NAVMC_PYTHON} ${NAVMC_SHARED_DATA_DIR}/gnss)
set_tests_properties(cli_gnss_orbit_check_matches_the_readme PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli_gnss_bad_input_exits_2 COMMAND bash ${NAVMC_CLI_DIR}/gnss_bad_input_exits_2.sh ${NAVMC_CLI})
# The real day shipped in data/gnss/ (never skipped: it is in the source tree): its checksums, its
# broadcast − precise orbit error, and gnss_day.toml flying it (shortened).
add_test(NAME cli_shipped_sky
         COMMAND bash ${NAVMC_CLI_DIR}/shipped_sky.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})

# navmc aircraft trim: the book's Table 3.6-3 case in JSON with the issue's keys, and an
# untrimmable request exits 2 naming the saturated control.
add_test(NAME cli_aircraft_trim_json COMMAND bash ${NAVMC_CLI_DIR}/aircraft_trim_json.sh ${NAVMC_CLI} ${NAVMC_PYTHON})
add_test(NAME cli_aircraft_untrimmable_exits_2
         COMMAND bash ${NAVMC_CLI_DIR}/aircraft_untrimmable_exits_2.sh ${NAVMC_CLI})
# navmc aircraft fly (the 6-DOF truth of one run), and the 6-DOF campaign with dispersed wind.
add_test(NAME cli_aircraft_fly_h5_json
         COMMAND bash ${NAVMC_CLI_DIR}/aircraft_fly_h5_json.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
add_test(NAME cli_run_wind_turbulence_layout
         COMMAND bash ${NAVMC_CLI_DIR}/run_wind_turbulence_layout.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})

# Did you mean: a mistyped subcommand, option, campaign key, --set key or dispersion target.
add_test(NAME cli_did_you_mean COMMAND bash ${NAVMC_CLI_DIR}/did_you_mean.sh ${NAVMC_CLI} ${PROJECT_SOURCE_DIR})
# A file that is not HDF5 (or not a results file) given to any reading command exits 2 naming it.
add_test(NAME cli_not_hdf5_exits_2 COMMAND bash ${NAVMC_CLI_DIR}/not_hdf5_exits_2.sh ${NAVMC_CLI} ${NAVMC_PYTHON})
# A file-size limit (a full disk): exit 1 naming the file, no signal death, no crash at exit.
add_test(NAME cli_file_too_large_exits_cleanly
         COMMAND bash ${NAVMC_CLI_DIR}/file_too_large_exits_cleanly.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# Shards merged equal one machine; a second writer is refused while readers read.
add_test(NAME cli_shards_merge_equal_one_machine
         COMMAND bash ${NAVMC_CLI_DIR}/shards_merge_equal_one_machine.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME cli_mpi_equals_one_process
           COMMAND bash ${NAVMC_CLI_DIR}/mpi_equals_one_process.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR}
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(cli_mpi_equals_one_process PROPERTIES TIMEOUT 300)
else()
  message(STATUS "navmc: no MPI: the test cli_mpi_equals_one_process is not registered")
endif()
add_test(NAME cli_cluster_scripts_merge
         COMMAND bash ${NAVMC_CLI_DIR}/cluster_scripts_merge.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
add_test(NAME cli_second_writer_refused
         COMMAND bash ${NAVMC_CLI_DIR}/second_writer_refused.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# Ctrl-C: the resume hint repeats the overrides and resumes to the uninterrupted file.
add_test(NAME cli_sigint_hint_resumes
         COMMAND bash ${NAVMC_CLI_DIR}/sigint_hint_resumes.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
# navmc export --csv equals the file bit for bit; navmc sensitivity ranks a clear driver first.
add_test(NAME cli_export_csv_equals_the_file
         COMMAND bash ${NAVMC_CLI_DIR}/export_csv_equals_the_file.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
add_test(NAME cli_sensitivity_ranks_the_driver
         COMMAND bash ${NAVMC_CLI_DIR}/sensitivity_ranks_the_driver.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})

# The plotting scripts: plot_campaign.py --by a grouping (a 3 × 3 grid by cell and by one target),
# plot_compare.py (EKF against UKF; files that are not comparable exit 2), plot_flight.py on
# navmc aircraft fly; exactly the expected PNG files, each of a sensible pixel size.
foreach(plot_test plot_campaign_by_groups plot_compare_files plot_flight_figures)
  add_test(NAME cli_${plot_test}
           COMMAND bash ${NAVMC_CLI_DIR}/${plot_test}.sh ${NAVMC_CLI} ${NAVMC_PYTHON} ${PROJECT_SOURCE_DIR})
endforeach()

# Every test of this folder carries the label cli (ctest -L cli).
get_property(navmc_cli_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${navmc_cli_tests} PROPERTIES LABELS cli)

# Hardening (issue 17): bad input refused before any work with exit 2 and FILE:LINE:key, and no
# output that lies. One test per case of tests/cli/hardening_test.py.
foreach(hardening_case IN ITEMS constellation_not_a_file campaign_file_not_a_file duration_too_long duration_memory
        runs_one_range name_leaves_results sp3_epoch_count options_nan_negative orbit_check_nothing_to_compare
        output_over_input dataset_lengths_disagree failed_rerun_leaves_nothing hdf5_errors_translated link_cycle
        recorded_folder_unreadable library_crash_and_loop)
  add_test(NAME cli_hardening_${hardening_case}
           COMMAND ${NAVMC_PYTHON} ${NAVMC_CLI_DIR}/hardening_test.py ${NAVMC_CLI} ${PROJECT_SOURCE_DIR} ${hardening_case})
  set_tests_properties(cli_hardening_${hardening_case} PROPERTIES TIMEOUT 300)
endforeach()
