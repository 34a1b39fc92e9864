/// @file fuzz_families.cpp
/// The table of fuzz_families.hpp: each family's renamed entry points (weak where a family
/// may leave one out).

#include "fuzz_families.hpp"

#define NAVMC_FUZZ_DECLARE(f)                                                                              \
  extern "C" int navmc_fuzz_##f##_test_one_input(const std::uint8_t*, std::size_t);                       \
  extern "C" int navmc_fuzz_##f##_initialize(int*, char***) __attribute__((weak));                        \
  extern "C" std::size_t navmc_fuzz_##f##_custom_mutator(std::uint8_t*, std::size_t, std::size_t, unsigned) \
      __attribute__((weak));                                                                               \
  extern "C" int navmc_fuzz_##f##_custom_mutator_only() __attribute__((weak));
#define NAVMC_FUZZ_ENTRY(f)                                                                                 \
  Target {                                                                                                 \
    #f, navmc_fuzz_##f##_test_one_input, navmc_fuzz_##f##_initialize, navmc_fuzz_##f##_custom_mutator,     \
        navmc_fuzz_##f##_custom_mutator_only                                                               \
  }

NAVMC_FUZZ_DECLARE(campaign)
NAVMC_FUZZ_DECLARE(set)
NAVMC_FUZZ_DECLARE(rinex)
NAVMC_FUZZ_DECLARE(sp3)
NAVMC_FUZZ_DECLARE(results)

namespace navmc::fuzz {
namespace {

const Target kTargets[] = {NAVMC_FUZZ_ENTRY(campaign), NAVMC_FUZZ_ENTRY(set), NAVMC_FUZZ_ENTRY(rinex),
                           NAVMC_FUZZ_ENTRY(sp3), NAVMC_FUZZ_ENTRY(results)};

}  // namespace

const Target* find_target(std::string_view family) {
  for (const Target& t : kTargets) {
    if (family == t.family) return &t;
  }
  return nullptr;
}

std::string family_names() {
  std::string out;
  for (const Target& t : kTargets) out += (out.empty() ? "" : ", ") + std::string(t.family);
  return out;
}

}  // namespace navmc::fuzz
