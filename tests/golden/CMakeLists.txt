# Golden traces: `navmc summarize --json` of small seeded campaigns, committed as text
# (check_golden.py). Any numeric change fails them; a deliberate one is rewritten with
#   /usr/bin/python3 tests/golden/check_golden.py build/tools/navmc . CASE --update
# and shows as a diff of the .json in review.
foreach(golden_case IN ITEMS paper_case_small paper_case_lc_ukf_small)
  add_test(NAME golden_${golden_case}
           COMMAND ${NAVMC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_golden.py $<TARGET_FILE:navmc>
                   ${PROJECT_SOURCE_DIR} ${golden_case})
  set_tests_properties(golden_${golden_case} PROPERTIES LABELS golden TIMEOUT 300)
endforeach()
