#pragma once
/// @file wgs84.hpp
/// WGS-84 defining and derived constants (NIMA TR8350.2, 3rd ed., Tables 3.1 and 3.3;
/// Groves 2nd ed. §2.4). The normal gravity field is that of the WGS-84 level ellipsoid.

namespace navmc::wgs84 {

inline constexpr double kA_m = 6378137.0;                  ///< [m] semi-major axis (defining)
inline constexpr double kF = 1.0 / 298.257223563;          ///< [-] flattening (defining)
inline constexpr double kGM_m3ps2 = 3.986004418e14;        ///< [m^3/s^2] GM incl. atmosphere (defining)
inline constexpr double kOmegaIE_rps = 7.292115e-5;        ///< [rad/s] Earth rotation rate (defining)
inline constexpr double kB_m = kA_m * (1.0 - kF);          ///< [m] semi-minor axis
inline constexpr double kE2 = kF * (2.0 - kF);             ///< [-] first eccentricity squared
inline constexpr double kEp2 = kE2 / (1.0 - kE2);          ///< [-] second eccentricity squared
/// [m^2/s^2] linear eccentricity squared, E^2 = a^2 - b^2
inline constexpr double kLinEcc2_m2 = kA_m * kA_m - kB_m * kB_m;
inline constexpr double kGammaEquator_mps2 = 9.7803253359; ///< [m/s^2] normal gravity at the equator
inline constexpr double kGammaPole_mps2 = 9.8321849378;    ///< [m/s^2] normal gravity at the poles
inline constexpr double kSpeedOfLight_mps = 299792458.0;   ///< [m/s]

}  // namespace navmc::wgs84
