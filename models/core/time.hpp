#pragma once
/// @file time.hpp
/// Integer simulation time. The simulation clock is a count of nanoseconds since the
/// start of the run; sensor rates are integer divisors of the truth rate. Floating
/// `dt` appears only inside integrators (see models/NOTATION.md).

#include <cstdint>
#include <string>

namespace navmc {

using Ticks = std::int64_t;                        ///< [ns] simulation time
inline constexpr Ticks kTicksPerSecond = 1'000'000'000;

/// [s] from [ns]
constexpr double to_seconds(Ticks t) { return static_cast<double>(t) * 1e-9; }

/// The sample period of a rate given in Hz. Throws ConfigError (naming `field`) unless
/// the rate is positive and divides one second into a whole number of nanoseconds.
Ticks period_from_rate_hz(double rate_hz, const std::string& field);

/// Nearest whole number of ticks to `seconds`; throws ConfigError naming `field` if the
/// value is not finite, is negative, or is not within 1 ns of a whole tick count.
Ticks ticks_from_seconds(double seconds, const std::string& field);

}  // namespace navmc
