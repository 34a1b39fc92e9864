# The fuzz targets' seeded mutation tests (tools/fuzz/README.md): each family's standalone
# driver runs its corpus, then a fixed number of mutants of a fixed seed, and fails on any
# finding (fuzz_contract.hpp). The corpus is written at test time from the shipped files and
# results files made by the built navmc (fixture fuzz_corpus); without the reference data
# (NAVMC_SHARED_DATA_DIR) it holds the repository's files only, and says so.
# Iterations are sized for about 5-15 s per family in Release; a fixed count, never a time,
# so that every machine runs the same inputs. The TIMEOUT catches a hang (no per-input time
# limit: machines are noisy; an input still running after 30 s fails the test as a hang).
if(NOT TARGET fuzz_mutation)
  return()
endif()

set(NAVMC_FUZZ_CORPUS "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_test(NAME fuzz_corpus
         COMMAND bash "${PROJECT_SOURCE_DIR}/tools/fuzz/make_corpus.sh" "${NAVMC_FUZZ_CORPUS}"
                 "${PROJECT_SOURCE_DIR}" "${NAVMC_SHARED_DATA_DIR}" "$<TARGET_FILE:navmc>")
set_tests_properties(fuzz_corpus PROPERTIES FIXTURES_SETUP navmc_fuzz_corpus TIMEOUT 120 LABELS fuzz)

function(navmc_fuzz_mutation_test family iterations)
  add_test(NAME fuzz_mutation_${family}
           COMMAND fuzz_mutation --family ${family} --seed 17 --iterations ${iterations} --hang-s 30
                   --artifacts "${CMAKE_CURRENT_BINARY_DIR}/artifacts" "${NAVMC_FUZZ_CORPUS}/${family}")
  set_tests_properties(fuzz_mutation_${family} PROPERTIES
    FIXTURES_REQUIRED navmc_fuzz_corpus TIMEOUT 240 LABELS fuzz
    ENVIRONMENT "NAVMC_FUZZ_CAMPAIGNS=${PROJECT_SOURCE_DIR}/campaigns")
endfunction()
navmc_fuzz_mutation_test(campaign 10000)
navmc_fuzz_mutation_test(set 8000)
navmc_fuzz_mutation_test(rinex 30000)
navmc_fuzz_mutation_test(sp3 20000)
navmc_fuzz_mutation_test(results 80)
