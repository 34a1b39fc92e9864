#pragma once
// Locating reference data in tests. The data folder is fixed at configure time by the
// CMake cache variable NAVMC_SHARED_DATA_DIR (default: ../shared/data beside the source
// tree), never by the working directory. A user's clone has no shared/ folder: tests that
// need it skip with a message saying what is missing and how to point at it.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace navmc::test {

inline std::filesystem::path shared_data_dir() { return std::filesystem::path(NAVMC_SHARED_DATA_DIR); }

/// The path of `relative` under the shared data folder, or "" if it is absent.
inline std::filesystem::path shared_data_file(const std::string& relative) {
  const std::filesystem::path p = shared_data_dir() / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

}  // namespace navmc::test

/// Skips the current test unless shared/data/<relative> exists; sets `var` to its path.
#define NAVMC_REQUIRE_SHARED_DATA(var, relative)                                              \
  const std::filesystem::path var = ::navmc::test::shared_data_file(relative);               \
  if (var.empty()) {                                                                          \
    GTEST_SKIP() << "reference data " << (relative) << " not found under "                   \
                 << ::navmc::test::shared_data_dir()                                          \
                 << " (configure with -DNAVMC_SHARED_DATA_DIR=<shared/data> to run this test)"; \
  }
