# Engine: dispersions, the TOML reader, campaigns, the engine, and the paper's case.
navmc_add_test(dispersion_test SOURCES dispersion_test.cpp LIBS navmc_engine)
navmc_add_test(toml_reader_test SOURCES toml_reader_test.cpp LIBS navmc_engine)
navmc_add_test(campaign_test SOURCES campaign_test.cpp LIBS navmc_engine)
# campaigns/README.md's key tables against the parameter table (engine/campaign_params.hpp).
navmc_add_test(campaign_readme_test SOURCES campaign_readme_test.cpp LIBS navmc_engine)
target_compile_definitions(campaign_readme_test PRIVATE NAVMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
navmc_add_test(engine_test SOURCES engine_test.cpp LIBS navmc_engine)
# The paper case's campaign file itself, run by the library (paper_case_test: PaperCaseCampaign.*).
navmc_add_test(paper_case_test SOURCES paper_case_test.cpp LIBS navmc_engine)
target_compile_definitions(paper_case_test PRIVATE NAVMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Record epochs apart from the aiding, a priori metrics, aiding outages and the IMU grades'
# drift through one (on the built-in kinematic paper case).
navmc_add_test(outage_test SOURCES outage_test.cpp LIBS navmc_engine)
# Correlated aiding errors: white, inflated, augmented and Schmidt radar filters, and the loosely
# coupled EGI's fix-error states, on matched Gauss-Markov models (consistency against χ²).
navmc_add_test(aiding_error_test SOURCES aiding_error_test.cpp LIBS navmc_engine)
# [[scenario.gnss_events]]: refused mistakes, dispersed starts, and a loosely coupled EGI on the
# built-in satellites losing its fix through jamming and a raised mask.
navmc_add_test(gnss_event_campaign_test SOURCES gnss_event_campaign_test.cpp LIBS navmc_engine)
# The tightly coupled EGI on the shipped real sky: consistency, two satellites, a faulty one.
navmc_add_test(tightly_coupled_engine_test SOURCES tightly_coupled_test.cpp LIBS navmc_engine navmc_analysis)
# The filters' bias model (filters.<name>.bias_model, bias_match_s) against the truth's law.
navmc_add_test(bias_model_test SOURCES bias_model_test.cpp LIBS navmc_engine)
