#pragma once
// Helpers shared by the test suites.

#include <gtest/gtest.h>

#include <exception>
#include <functional>

#include "core/error.hpp"

namespace navmc::test {

/// Runs `f`, which must throw ConfigError, and returns the error for inspection.
/// Fails the test (and returns an empty error) if nothing or something else is thrown.
inline ConfigError expect_config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ConfigError: " << e.what();
    return ConfigError("", "", "");
  }
  ADD_FAILURE() << "did not throw";
  return ConfigError("", "", "");
}

}  // namespace navmc::test
