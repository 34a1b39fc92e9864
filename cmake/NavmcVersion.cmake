# The build id: the git commit the tree is built from (with "-dirty" when it has
# uncommitted changes), or "unknown" outside a checkout, plus the build type. It is
# regenerated at every build (the header is rewritten only when it changes), so
# `navmc --version` and the results files always name the code that produced them.
add_custom_target(navmc_version
  COMMAND "${CMAKE_COMMAND}"
          "-DSOURCE_DIR=${CMAKE_SOURCE_DIR}"
          "-DOUTPUT=${CMAKE_BINARY_DIR}/generated/navmc/version.hpp"
          "-DVERSION=${PROJECT_VERSION}"
          "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}"
          -P "${CMAKE_SOURCE_DIR}/cmake/GenerateVersion.cmake"
  BYPRODUCTS "${CMAKE_BINARY_DIR}/generated/navmc/version.hpp"
  COMMENT "navmc build id"
  VERBATIM)
