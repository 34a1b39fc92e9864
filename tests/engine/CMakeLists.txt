# Engine: dispersions, the TOML reader, campaigns, the engine, and the paper's case. One
# executable for the folder: each engine-linked executable costs a whole-program (LTO) link of
# the engine, 1-2 minutes of a two-core build, so the folder's sources share one (ctest still
# runs every TEST on its own).
navmc_add_test(engine_tests SOURCES
  dispersion_test.cpp
  toml_reader_test.cpp
  campaign_test.cpp
  # campaigns/README.md's key tables against the parameter table (engine/campaign_params.hpp)
  campaign_readme_test.cpp
  engine_test.cpp
  # the paper case's campaign file itself, run by the library (PaperCaseCampaign.*)
  paper_case_test.cpp
  # record epochs apart from the aiding, a priori metrics, aiding outages and the IMU grades'
  # drift through one (on the built-in kinematic paper case)
  outage_test.cpp
  # correlated aiding errors: white, inflated, augmented and Schmidt radar filters, and the
  # loosely coupled EGI's fix-error states, on matched Gauss-Markov models (consistency against χ²)
  aiding_error_test.cpp
  # [[scenario.gnss_events]]: refused mistakes, dispersed starts, and a loosely coupled EGI on the
  # built-in satellites losing its fix through jamming and a raised mask
  gnss_event_campaign_test.cpp
  # the tightly coupled EGI on the shipped real sky: consistency, two satellites, a faulty one
  tightly_coupled_test.cpp
  # the filters' bias model (filters.<name>.bias_model, bias_match_s) against the truth's law
  bias_model_test.cpp
  # alignment metrics (attitude convergence, attitude at fixed times) and the ±σ initial-error draw
  alignment_test.cpp
  LIBS navmc_engine navmc_analysis)
