# Script mode (cmake -P): writes the version header from git's view of SOURCE_DIR.
set(NAVMC_BUILD_ID "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY "${SOURCE_DIR}"
                  OUTPUT_VARIABLE _id OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _rc ERROR_QUIET)
  if(_rc EQUAL 0 AND NOT _id STREQUAL "")
    set(NAVMC_BUILD_ID "${_id}")
  endif()
endif()
set(NAVMC_BUILD_ID "${NAVMC_BUILD_ID}-${BUILD_TYPE}")
set(PROJECT_VERSION "${VERSION}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/version.hpp.in" "${OUTPUT}" @ONLY)
