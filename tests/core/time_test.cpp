/// @file time_test.cpp
/// Tests of models/core/time.hpp (integer simulation time) and models/core/error.hpp
/// (ConfigError: field, value, rule and the `<field> = <value>: <rule>` message).

#include "core/time.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace {

using navmc::ConfigError;
using navmc::Ticks;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using navmc::test::expect_config_error;

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// ---------------------------------------------------------------------------------------
// ConfigError

TEST(ConfigError, CarriesFieldValueAndRule) {
  const ConfigError e("imu.rate_hz", "3", "must divide one second");
  EXPECT_EQ(e.field(), "imu.rate_hz");
  EXPECT_EQ(e.value(), "3");
  EXPECT_EQ(e.rule(), "must divide one second");
}

TEST(ConfigError, MessageReadsFieldEqualsValueColonRule) {
  const ConfigError e("gps.sigma_m", "-1.5", "must be positive");
  EXPECT_STREQ(e.what(), "gps.sigma_m = -1.5: must be positive");
}

TEST(ConfigError, IsAnInvalidArgument) {
  // Callers that only know the standard library can still catch it.
  EXPECT_THROW(throw ConfigError("f", "v", "r"), std::invalid_argument);
}

TEST(ConfigError, RequireThrowsOnlyWhenRuleIsBroken) {
  EXPECT_NO_THROW(navmc::require(true, "f", 1.0, "rule"));
  const ConfigError e = expect_config_error([] { navmc::require(false, "a.b", 0.25, "rule x"); });
  EXPECT_EQ(e.field(), "a.b");
  EXPECT_EQ(e.value(), "0.25");
  EXPECT_EQ(e.rule(), "rule x");
  EXPECT_STREQ(e.what(), "a.b = 0.25: rule x");
}

TEST(ConfigError, ValueIsPrintedAtFullPrecision) {
  // 0.1 is not representable; 17 significant digits show exactly which double was given.
  EXPECT_EQ(navmc::to_error_string(0.1), "0.10000000000000001");
  EXPECT_EQ(navmc::to_error_string(100.0), "100");
  EXPECT_EQ(navmc::to_error_string(-3), "-3");
}

// ---------------------------------------------------------------------------------------
// period_from_rate_hz

TEST(PeriodFromRate, WholeNanosecondRates) {
  EXPECT_EQ(navmc::period_from_rate_hz(100.0, "imu.rate_hz"), Ticks{10'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(1.0, "f"), Ticks{1'000'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(200.0, "f"), Ticks{5'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(400.0, "f"), Ticks{2'500'000});
  EXPECT_EQ(navmc::period_from_rate_hz(1000.0, "f"), Ticks{1'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(0.5, "f"), Ticks{2'000'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(0.1, "f"), Ticks{10'000'000'000});
  EXPECT_EQ(navmc::period_from_rate_hz(1e9, "f"), Ticks{1});  // the finest rate there is
}

TEST(PeriodFromRate, RateNotDividingOneSecondNamesTheField) {
  // GIVEN 3 Hz, whose period 333'333'333.3 ns is not a whole number of ticks
  // WHEN converted  THEN a ConfigError names the field, the value and the rule
  const ConfigError e = expect_config_error([] { navmc::period_from_rate_hz(3.0, "imu.rate_hz"); });
  EXPECT_EQ(e.field(), "imu.rate_hz");
  EXPECT_EQ(e.value(), "3");
  EXPECT_TRUE(contains(e.rule(), "whole number of nanoseconds")) << e.rule();
  EXPECT_TRUE(contains(e.what(), "imu.rate_hz = 3: ")) << e.what();
}

TEST(PeriodFromRate, FinerThanOneNanosecondIsRejected) {
  const ConfigError e = expect_config_error([] { navmc::period_from_rate_hz(2e9, "truth.rate_hz"); });
  EXPECT_EQ(e.field(), "truth.rate_hz");
}

TEST(PeriodFromRate, ZeroNegativeAndNaNRejectedWithTheValue) {
  struct Bad {
    double rate_hz;
    const char* printed;
  };
  for (const Bad& b : {Bad{0.0, "0"}, Bad{-100.0, "-100"}, Bad{-0.5, "-0.5"}, Bad{kNaN, "nan"},
                       Bad{kInf, "inf"}, Bad{-kInf, "-inf"}}) {
    const ConfigError e =
        expect_config_error([&] { navmc::period_from_rate_hz(b.rate_hz, "gps.rate_hz"); });
    EXPECT_EQ(e.field(), "gps.rate_hz") << b.printed;
    EXPECT_EQ(e.value(), b.printed);
    EXPECT_TRUE(contains(e.what(), std::string("gps.rate_hz = ") + b.printed + ": ")) << e.what();
    EXPECT_FALSE(e.rule().empty());
  }
}

TEST(PeriodFromRate, PeriodBeyondTickRangeIsRejected) {
  // Regression: period_from_rate_hz once cast 1e9/rate to int64 unchecked; below ~1.1e-10 Hz
  // the cast overflowed (undefined behaviour; INT64_MIN on x86-64).
  // GIVEN a rate so low that its period (1e21 ns) does not fit in a Ticks (int64, max
  // ~9.2e18 ns = 292 years)
  // WHEN converted  THEN a ConfigError naming the field, not an overflowed integer
  try {
    const Ticks t = navmc::period_from_rate_hz(1e-12, "gps.rate_hz");
    ADD_FAILURE() << "period_from_rate_hz(1e-12 Hz) returned " << t
                  << " ns; the period 1e21 ns exceeds int64: expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "gps.rate_hz");
  }
}

// ---------------------------------------------------------------------------------------
// ticks_from_seconds

TEST(TicksFromSeconds, ExactValues) {
  EXPECT_EQ(navmc::ticks_from_seconds(0.0, "f"), Ticks{0});
  EXPECT_EQ(navmc::ticks_from_seconds(1.0, "f"), Ticks{1'000'000'000});
  EXPECT_EQ(navmc::ticks_from_seconds(1e-9, "f"), Ticks{1});
  EXPECT_EQ(navmc::ticks_from_seconds(0.01, "f"), Ticks{10'000'000});
  EXPECT_EQ(navmc::ticks_from_seconds(0.1, "f"), Ticks{100'000'000});
  EXPECT_EQ(navmc::ticks_from_seconds(3600.0, "f"), Ticks{3'600'000'000'000});
  EXPECT_EQ(navmc::ticks_from_seconds(86400.0 * 365.0, "f"), Ticks{31'536'000'000'000'000});
}

TEST(TicksFromSeconds, RoundTripsThroughToSeconds) {
  for (Ticks t : {Ticks{0}, Ticks{1}, Ticks{999}, Ticks{10'000'000}, Ticks{123'456'789'012}}) {
    EXPECT_EQ(navmc::ticks_from_seconds(navmc::to_seconds(t), "f"), t);
  }
}

TEST(TicksFromSeconds, NegativeAndNonFiniteRejectedWithTheValue) {
  struct Bad {
    double seconds;
    const char* printed;
  };
  for (const Bad& b : {Bad{-1.0, "-1"}, Bad{-1e-9, "-1.0000000000000001e-09"}, Bad{kNaN, "nan"},
                       Bad{kInf, "inf"}}) {
    const ConfigError e =
        expect_config_error([&] { navmc::ticks_from_seconds(b.seconds, "run.duration_s"); });
    EXPECT_EQ(e.field(), "run.duration_s");
    EXPECT_EQ(e.value(), b.printed);
    EXPECT_TRUE(contains(e.what(), std::string("run.duration_s = ") + b.printed + ": "))
        << e.what();
  }
}

TEST(TicksFromSeconds, BeyondTickRangeIsRejected) {
  // Regression: ticks_from_seconds once cast seconds*1e9 to int64 unchecked; from ~9.22e9 s
  // the cast overflowed (undefined behaviour; INT64_MIN on x86-64).
  // GIVEN 1e10 s = 1e19 ns, more than a Ticks (int64, max ~9.2e18 ns) can hold
  // WHEN converted  THEN a ConfigError naming the field, not an overflowed integer
  try {
    const Ticks t = navmc::ticks_from_seconds(1e10, "run.duration_s");
    ADD_FAILURE() << "ticks_from_seconds(1e10 s) returned " << t
                  << " ns; 1e19 ns exceeds int64: expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "run.duration_s");
  }
}

TEST(TicksFromSeconds, FloatingNoiseRoundsToTheNearestTick) {
  // Sums of decimal seconds are not exact in binary; the nearest tick is returned.
  EXPECT_EQ(navmc::ticks_from_seconds(0.1 + 0.2, "f"), Ticks{300'000'000});  // 0.30000000000000004
  EXPECT_EQ(navmc::ticks_from_seconds(3 * 1e-9, "f"), Ticks{3});
  EXPECT_EQ(navmc::ticks_from_seconds(1.0 - 1e-17, "f"), Ticks{1'000'000'000});
}

TEST(ToSeconds, ConvertsNanoseconds) {
  EXPECT_EQ(navmc::to_seconds(0), 0.0);
  EXPECT_EQ(navmc::to_seconds(navmc::kTicksPerSecond), 1.0);
  EXPECT_DOUBLE_EQ(navmc::to_seconds(10'000'000), 0.01);
}

}  // namespace

namespace {

TEST(TicksFromSeconds, FractionalNanosecondsAreRejected) {
  // 1.5 ns and 0.3 ns are not on the clock: silently rounding them would shift events.
  for (double s : {1.5e-9, 0.3e-9, 0.1 + 0.5e-9}) {
    try {
      (void)navmc::ticks_from_seconds(s, "scenario.duration_s");
      ADD_FAILURE() << s << " s was accepted";
    } catch (const navmc::ConfigError& e) {
      EXPECT_EQ(e.field(), "scenario.duration_s");
    }
  }
}

}  // namespace
