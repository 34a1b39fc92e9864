# The build id: the git commit the tree was configured from (with "-dirty" when it
# had uncommitted changes), or "unknown" outside a checkout. Recorded in results.
find_package(Git QUIET)
set(NAVMC_BUILD_ID "unknown")
if(GIT_FOUND AND EXISTS "${CMAKE_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
                  OUTPUT_VARIABLE NAVMC_BUILD_ID OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _navmc_git_rc ERROR_QUIET)
  if(NOT _navmc_git_rc EQUAL 0 OR NAVMC_BUILD_ID STREQUAL "")
    set(NAVMC_BUILD_ID "unknown")
  endif()
endif()
set(NAVMC_BUILD_ID "${NAVMC_BUILD_ID}-${CMAKE_BUILD_TYPE}")
configure_file("${CMAKE_SOURCE_DIR}/cmake/version.hpp.in"
               "${CMAKE_BINARY_DIR}/generated/navmc/version.hpp" @ONLY)
