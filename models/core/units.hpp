#pragma once
/// @file units.hpp
/// The unit conversions of the project, in one place. Inside the code everything is SI;
/// these constants convert the units campaign files, presets, data sheets and reference
/// tables use (degrees, feet, knots, g, ppm, hours) at the boundary, once. Each name says
/// what one of the unit is in SI: `kDeg_rad` is one degree in radians.

#include <numbers>

namespace navmc::units {

inline constexpr double kDeg_rad = std::numbers::pi / 180.0;   ///< [rad] one degree
inline constexpr double kRad_deg = 180.0 / std::numbers::pi;   ///< [deg] one radian (for output in degrees)
inline constexpr double kFoot_m = 0.3048;                      ///< [m] one international foot (exact)
inline constexpr double kKnot_mps = 1852.0 / 3600.0;           ///< [m/s] one knot (exact)
inline constexpr double kHour_s = 3600.0;                      ///< [s] one hour
/// [m/s²] standard gravity g0 (CGPM 1901, exact): the "g" of accelerometer data sheets,
/// g-sensitivities and load factors. Not the local gravity, which earth::gravity_n computes.
inline constexpr double kStandardGravity = 9.80665;
inline constexpr double kMilliG_mps2 = 1e-3 * kStandardGravity;  ///< [m/s²] one mg
inline constexpr double kMicroG_mps2 = 1e-6 * kStandardGravity;  ///< [m/s²] one µg
inline constexpr double kPpm = 1e-6;                              ///< [-] one part per million
inline constexpr double kDegPerHour_radps = kDeg_rad / kHour_s;   ///< [rad/s] one °/h
/// [rad/√s] one °/√h (angle random walk)
inline constexpr double kDegPerRootHour_radprts = kDeg_rad / 60.0;

}  // namespace navmc::units
