# Per-target compile options: every navmc target calls navmc_target_options().
# No fast-math anywhere: results must be reproducible and IEEE-conforming.
function(navmc_target_options target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -fno-fast-math)
  if(NAVMC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
