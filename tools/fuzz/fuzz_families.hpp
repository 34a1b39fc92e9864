#pragma once
/// @file fuzz_families.hpp
/// The fuzz targets the standalone driver (mutate_main.cpp) links together: one executable,
/// `fuzz_mutation --family F`, for all five families, so that a build links the engine once
/// for them (each fuzz_<family>.cpp is compiled with its entry points renamed
/// navmc_fuzz_<family>_*: CMakeLists.txt here). The libFuzzer executables keep one target
/// each under libFuzzer's own names.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace navmc::fuzz {

/// One family's entry points (libFuzzer's interface); the optional ones may be null.
struct Target {
  const char* family;
  int (*test_one_input)(const std::uint8_t* data, std::size_t size);
  int (*initialize)(int* argc, char*** argv);
  std::size_t (*custom_mutator)(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned int seed);
  /// Nonzero for a target whose inputs only its own mutator may change (results files in the
  /// structure-aware mode): the driver neither splices nor byte-mutates them.
  int (*custom_mutator_only)();
};

/// The family's target, or nullptr.
const Target* find_target(std::string_view family);
/// "campaign, set, rinex, sp3, results".
std::string family_names();

}  // namespace navmc::fuzz
