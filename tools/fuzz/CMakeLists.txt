# Fuzz targets of the input readers (README.md here): one source per family, each defining
# LLVMFuzzerTestOneInput. Every build makes the standalone mutation drivers
# fuzz_mutation_<family> (the target + mutate_main.cpp), which the suite runs with a fixed
# seed (tests/fuzz); NAVMC_FUZZ_ENGINE=libfuzzer (clang, the `fuzz` preset) also makes the
# libFuzzer executables fuzz_<family>.
option(NAVMC_BUILD_FUZZ "Build the fuzz targets' mutation drivers (the suite's seeded mutation tests)" ON)
set(NAVMC_FUZZ_ENGINE "none" CACHE STRING "Fuzzing engine of the fuzz_<family> executables: none or libfuzzer (clang)")
set_property(CACHE NAVMC_FUZZ_ENGINE PROPERTY STRINGS none libfuzzer)
if(NOT NAVMC_BUILD_FUZZ)
  return()
endif()
if(NAVMC_FUZZ_ENGINE STREQUAL "libfuzzer" AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "NAVMC_FUZZ_ENGINE=libfuzzer needs clang (cmake --preset fuzz)")
endif()

set(NAVMC_FUZZ_FAMILIES campaign set rinex sp3 results)

add_library(navmc_fuzz_common INTERFACE)
target_include_directories(navmc_fuzz_common INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/tools/navmc")
# Where a campaign input is named (its relative data paths resolve from there); the
# environment's NAVMC_FUZZ_CAMPAIGNS overrides it.
target_compile_definitions(navmc_fuzz_common INTERFACE NAVMC_FUZZ_CAMPAIGNS_DIR="${PROJECT_SOURCE_DIR}/campaigns")

function(navmc_fuzz_executable name family)
  add_executable(${name} ${ARGN} fuzz_${family}.cpp)
  target_link_libraries(${name} PRIVATE navmc_fuzz_common)
  if(family STREQUAL "rinex" OR family STREQUAL "sp3")
    # the orbit readers only (the contract header names the engine's error types, header-only)
    target_link_libraries(${name} PRIVATE navmc_gnss navmc_io tomlplusplus::tomlplusplus)
  else()
    target_link_libraries(${name} PRIVATE navmc_engine)
  endif()
  if(family STREQUAL "results")
    # the CLI's generic results reader and the summary's formatting are not in a library
    target_sources(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tools/navmc/results_input.cpp"
                                   "${PROJECT_SOURCE_DIR}/tools/navmc/summary_format.cpp")
    target_link_libraries(${name} PRIVATE CLI11::CLI11)
  endif()
  navmc_target_options(${name})
endfunction()

foreach(family IN LISTS NAVMC_FUZZ_FAMILIES)
  navmc_fuzz_executable(fuzz_mutation_${family} ${family} mutate_main.cpp)
  if(NAVMC_FUZZ_ENGINE STREQUAL "libfuzzer")
    navmc_fuzz_executable(fuzz_${family} ${family})
    target_link_options(fuzz_${family} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# The corpus (make_corpus.sh): `ninja fuzz_corpus` writes it to corpus/ in this build folder.
# (A sanitizer build's navmc reports HDF5's and TBB's memory held at exit as leaks: not checked here.)
add_custom_target(fuzz_corpus
  COMMAND "${CMAKE_COMMAND}" -E env ASAN_OPTIONS=detect_leaks=0
          bash "${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.sh" "${CMAKE_CURRENT_BINARY_DIR}/corpus"
          "${PROJECT_SOURCE_DIR}" "${NAVMC_SHARED_DATA_DIR}" "$<TARGET_FILE:navmc>"
  DEPENDS navmc
  COMMENT "Fuzz corpus in ${CMAKE_CURRENT_BINARY_DIR}/corpus"
  VERBATIM)
