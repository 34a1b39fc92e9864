/// @file atmosphere.cpp
/// Klobuchar ionosphere, Saastamoinen zenith delays with a standard atmosphere, Niell mapping
/// functions. See atmosphere.hpp for the references; every formula below names its source.

#include "gnss/atmosphere.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "gnss/ephemeris.hpp"
#include "core/units.hpp"

namespace navmc::gnss {
namespace {

// =====================================================================================
// Klobuchar (IS-GPS-200N §20.3.3.5.2.5, Figure 20-4)
// =====================================================================================

// Angles: the ICD works in semicircles. Radians are converted with the ICD's π (kPiGps,
// 3.1415926535898, the value §20.3.3.4.3 gives for the user algorithms); the trigonometric
// functions take semicircles × kPiGps. The difference from std::numbers::pi (2e-14 relative)
// changes the delay by < 1e-12 m.
constexpr double kNightDelay_s = 5.0e-9;        ///< [s] the night-time constant DC term
constexpr double kMinPeriod_s = 72000.0;        ///< [s] PER floor
constexpr double kPeakLocalTime_s = 50400.0;    ///< [s] 14:00 local time, the cosine's peak
constexpr double kSecondsPerDay = 86400.0;      ///< [s]
constexpr double kIppLatLimit_sc = 0.416;       ///< [semicircles] |φ_i| clamp
constexpr double kHalfCosineLimit = 1.57;       ///< [rad] |x| beyond which only the floor applies

/// Wraps a time of day into [0, 86400).
double wrap_day(double t_s) {
  double t = std::fmod(t_s, kSecondsPerDay);
  if (t < 0.0) t += kSecondsPerDay;
  if (t >= kSecondsPerDay) t = 0.0;  // −tiny + 86400 rounding to 86400
  return t;
}

// =====================================================================================
// Standard atmosphere and Saastamoinen
// =====================================================================================

// Troposphere (h <= 11 km): Berg (1948) as RTKLIB's tropmodel and many receivers use it —
//   P = 1013.25 (1 − 2.2557e-5 h)^5.2568 [hPa],  T = 288.15 − 6.5e-3 h [K],
//   e = 6.108 RH exp((17.15 T − 4684)/(T − 38.45)) [hPa], RH = 0.7.
// 2.2557e-5 = L/T0 (L = 6.5 K/km, T0 = 288.15 K) and 5.2568 = g0 M/(R L) are those of the
// ISA / U.S. Standard Atmosphere 1976 troposphere, rounded. T0 = 288.15 K (not RTKLIB's
// 288.16) so that T reaches the ISA tropopause 216.65 K exactly at 11 km.
constexpr double kP0_hPa = 1013.25;             ///< [hPa] sea-level pressure
constexpr double kT0_K = 288.15;                ///< [K] sea-level temperature (15 °C)
constexpr double kLapseRate_Kpm = 6.5e-3;       ///< [K/m] tropospheric lapse rate
constexpr double kPressureScale_pm = 2.2557e-5; ///< [1/m] L/T0
constexpr double kPressureExponent = 5.2568;    ///< [-] g0 M/(R L)
constexpr double kRelativeHumidity = 0.7;       ///< [-] RTKLIB's standard value
constexpr double kTropopause_m = 11000.0;       ///< [m] ISA tropopause
constexpr double kMinHeight_m = -500.0;         ///< [m] below this the height is clamped

// Stratosphere (h > 11 km): isothermal at T11 = 216.65 K, P = P11 exp(−k (h − 11 km)) with
// k = 5.2568 · 2.2557e-5 / (1 − 2.2557e-5 · 11000) = 1.57709e-4 /m, the value that makes
// dP/dh continuous at the tropopause; it equals the ISA's g0 M/(R T11) = 1.57689e-4 /m to
// 0.013 % (the rounding of the two Berg coefficients). Water vapour keeps the tropopause's
// volume mixing ratio, e = e11 P/P11 (≈ 80 ppmv, itself negligible: ZWD(11 km) = 0.25 mm),
// so the wet delay keeps decreasing instead of staying at the saturation value of a constant
// temperature. The isothermal layer is continued above 20 km (where the ISA warms again):
// ZHD there is < 0.13 m and the isothermal pressure stays within 45 Pa of the ISA's up to
// 32 km (≈ 1 mm of ZHD), less above.
constexpr double kStratosphereScale_pm =
    kPressureExponent * kPressureScale_pm / (1.0 - kPressureScale_pm * kTropopause_m);

// Saastamoinen (1972) in the form of Davis et al. (1985) for the hydrostatic delay, and
// Saastamoinen's wet term: ZHD = 0.0022768 P / f(φ, h), f = 1 − 0.00266 cos 2φ − 0.00028 h_km;
// ZWD = 0.002277 (1255/T + 0.05) e  (P, e in hPa, T in K, delays in m).
// f is the ratio of gravity at the column's centroid to 9.784 m/s²; its height term was
// fitted for ground stations and is held at its tropopause value above 11 km (it would
// otherwise reach its pole at h ≈ 3570 km; below 11 km nothing changes).
constexpr double kZhdCoeff_mphPa = 0.0022768;   ///< [m/hPa]
constexpr double kZwdCoeff_mphPa = 0.002277;    ///< [m/hPa]

struct Atmosphere {
  double p_hPa;   ///< total pressure
  double t_K;     ///< temperature
  double e_hPa;   ///< partial pressure of water vapour
};

double vapour_pressure_hPa(double t_K) {
  return 6.108 * kRelativeHumidity * std::exp((17.15 * t_K - 4684.0) / (t_K - 38.45));
}

Atmosphere standard_atmosphere(double h_m) {
  if (h_m <= kTropopause_m) {
    const double t = kT0_K - kLapseRate_Kpm * h_m;
    const double p = kP0_hPa * std::pow(1.0 - kPressureScale_pm * h_m, kPressureExponent);
    return {p, t, vapour_pressure_hPa(t)};
  }
  const double t11 = kT0_K - kLapseRate_Kpm * kTropopause_m;
  const double p11 = kP0_hPa * std::pow(1.0 - kPressureScale_pm * kTropopause_m, kPressureExponent);
  const double e11 = vapour_pressure_hPa(t11);
  const double ratio = std::exp(-kStratosphereScale_pm * (h_m - kTropopause_m));  // P/P11
  return {p11 * ratio, t11, e11 * ratio};
}

// =====================================================================================
// Niell (1996) mapping functions
// =====================================================================================

// Coefficients: Niell, A. E. (1996), J. Geophys. Res. 101(B2), 3227–3246, the coefficient
// tables at |φ| = 15°, 30°, 45°, 60°, 75° (hydrostatic average and amplitude, wet, height
// correction; RTKLIB's nmf() cites them as Niell's Table 3). The digits were cross-checked
// against three independent reproductions: Leick, Rapoport & Tatarnikov, *GPS Satellite
// Surveying*, Tables 6.1 (hydrostatic) and 6.2 (wet); Bentham Open Astron. J. 11 (2017)
// Table 1 (wet); and the tables of Orekit's NiellMappingFunctionModel and RTKLIB's nmf().
constexpr std::array<double, 5> kHydroAvgA = {1.2769934e-3, 1.2683230e-3, 1.2465397e-3, 1.2196049e-3, 1.2045996e-3};
constexpr std::array<double, 5> kHydroAvgB = {2.9153695e-3, 2.9152299e-3, 2.9288445e-3, 2.9022565e-3, 2.9024912e-3};
constexpr std::array<double, 5> kHydroAvgC = {62.610505e-3, 62.837393e-3, 63.721774e-3, 63.824265e-3, 64.258455e-3};
constexpr std::array<double, 5> kHydroAmpA = {0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5};
constexpr std::array<double, 5> kHydroAmpB = {0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5};
constexpr std::array<double, 5> kHydroAmpC = {0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5};
constexpr std::array<double, 5> kWetA = {5.8021897e-4, 5.6794847e-4, 5.8118019e-4, 5.9727542e-4, 6.1641693e-4};
constexpr std::array<double, 5> kWetB = {1.4275268e-3, 1.5138625e-3, 1.4572752e-3, 1.5007428e-3, 1.7599082e-3};
constexpr std::array<double, 5> kWetC = {4.3472961e-2, 4.6729510e-2, 4.3908931e-2, 4.4626982e-2, 5.4736038e-2};
constexpr double kHeightA = 2.53e-5;   ///< [-] a_ht
constexpr double kHeightB = 5.49e-3;   ///< [-] b_ht
constexpr double kHeightC = 1.14e-3;   ///< [-] c_ht
constexpr double kTableFirstLat_rad = 15.0 * units::kDeg_rad;
constexpr double kTableStep_rad = 15.0 * units::kDeg_rad;
constexpr double kSeasonPhaseDay = 28.0;          ///< [day of year] Niell's T0 (January 28)
constexpr double kDaysPerYear = 365.25;           ///< [day]
/// [rad] Elevations below this (including negative ones) are evaluated at this value: the
/// height correction's 1/sin E diverges at 0 and the continued fraction has a pole at
/// sin E ≈ −c. The functions are fitted down to 3° (Niell 1996); below that they are only an
/// extrapolation.
constexpr double kMinElevation_rad = 1e-3;

/// Marini's (1972) continued fraction normalized to 1 at the zenith, as Niell (1996) uses it:
///   m(E) = (1 + a/(1 + b/(1 + c))) / (sin E + a/(sin E + b/(sin E + c))).
/// At sin E = 1 numerator and denominator are the same floating-point expression, so m = 1
/// exactly.
double marini(double sin_el, double a, double b, double c) {
  const double num = 1.0 + a / (1.0 + b / (1.0 + c));
  const double den = sin_el + a / (sin_el + b / (sin_el + c));
  return num / den;
}

/// Linear interpolation of a 15°..75° table in |φ|, held constant outside it.
double lat_interp(const std::array<double, 5>& table, double abs_lat_rad) {
  const double u = (abs_lat_rad - kTableFirstLat_rad) / kTableStep_rad;  // 0 at 15°, 4 at 75°
  if (!(u > 0.0)) return table[0];
  if (u >= 4.0) return table[4];
  const int i = std::min(static_cast<int>(u), 3);
  const double f = u - static_cast<double>(i);
  return table[i] + (table[i + 1] - table[i]) * f;
}

}  // namespace

// =====================================================================================

KlobucharCoefficients default_klobuchar() {
  KlobucharCoefficients k;
  k.alpha = {0.4657e-8, 0.1490e-7, -0.5960e-7, -0.1192e-6};
  k.beta = {0.8192e5, 0.8192e5, -0.6554e5, -0.5243e6};
  return k;
}

double klobuchar_delay_m(const KlobucharCoefficients& k, double lat_rad, double lon_rad,
                         double azimuth_rad, double elevation_rad, double tow_s) {
  // Elevation in semicircles, clamped to [0, 0.5] (below the horizon: the horizon value).
  const double el_sc = std::clamp(elevation_rad / kPiGps, 0.0, 0.5);
  const double lat_sc = lat_rad / kPiGps;
  const double lon_sc = lon_rad / kPiGps;

  // Earth-centred angle between the user and the ionospheric pierce point [semicircles].
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;
  // Pierce-point geodetic latitude and longitude [semicircles].
  const double phi_i = std::clamp(lat_sc + psi * std::cos(azimuth_rad), -kIppLatLimit_sc, kIppLatLimit_sc);
  const double lambda_i = lon_sc + psi * std::sin(azimuth_rad) / std::cos(phi_i * kPiGps);
  // Geomagnetic latitude of the pierce point [semicircles].
  const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPiGps);
  // Local time at the pierce point [s].
  const double t = wrap_day(4.32e4 * lambda_i + tow_s);
  // Obliquity factor.
  const double q = 0.53 - el_sc;
  const double f = 1.0 + 16.0 * q * q * q;
  // Amplitude and period of the cosine (cubics in φ_m, Horner form).
  const auto& a = k.alpha;
  const auto& b = k.beta;
  double amp = a[0] + phi_m * (a[1] + phi_m * (a[2] + phi_m * a[3]));
  if (amp < 0.0) amp = 0.0;
  double per = b[0] + phi_m * (b[1] + phi_m * (b[2] + phi_m * b[3]));
  if (per < kMinPeriod_s) per = kMinPeriod_s;
  // Phase [rad].
  const double x = 2.0 * kPiGps * (t - kPeakLocalTime_s) / per;

  double delay_s = f * kNightDelay_s;
  if (std::abs(x) < kHalfCosineLimit) {
    const double x2 = x * x;
    delay_s = f * (kNightDelay_s + amp * (1.0 - x2 / 2.0 + x2 * x2 / 24.0));
  }
  return delay_s * kSpeedOfLight_mps;
}

ZenithDelays saastamoinen_zenith(double lat_rad, double height_m) {
  const double h = std::max(height_m, kMinHeight_m);
  const Atmosphere atm = standard_atmosphere(h);
  const double h_grav_km = std::min(h, kTropopause_m) * 1e-3;
  const double f = 1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * h_grav_km;
  ZenithDelays z;
  z.hydrostatic_m = kZhdCoeff_mphPa * atm.p_hPa / f;
  z.wet_m = kZwdCoeff_mphPa * (1255.0 / atm.t_K + 0.05) * atm.e_hPa;
  return z;
}

TropoAtPoint tropo_at(double lat_rad, double height_m, double day_of_year) {
  const double abs_lat = std::abs(lat_rad);
  // Seasonal term (Niell 1996): coefficient = average − amplitude · cos(2π (t − T0)/365.25),
  // t the day of year, T0 = 28; in the southern hemisphere the seasons are half a year later.
  const double season_day = day_of_year - kSeasonPhaseDay - (lat_rad < 0.0 ? kDaysPerYear / 2.0 : 0.0);
  const double cos_season = std::cos(2.0 * std::numbers::pi * season_day / kDaysPerYear);
  TropoAtPoint p;
  p.zenith = saastamoinen_zenith(lat_rad, height_m);
  p.ah = lat_interp(kHydroAvgA, abs_lat) - lat_interp(kHydroAmpA, abs_lat) * cos_season;
  p.bh = lat_interp(kHydroAvgB, abs_lat) - lat_interp(kHydroAmpB, abs_lat) * cos_season;
  p.ch = lat_interp(kHydroAvgC, abs_lat) - lat_interp(kHydroAmpC, abs_lat) * cos_season;
  p.aw = lat_interp(kWetA, abs_lat);
  p.bw = lat_interp(kWetB, abs_lat);
  p.cw = lat_interp(kWetC, abs_lat);
  p.height_km = height_m * 1e-3;
  return p;
}

MappingFactors niell_mapping(const TropoAtPoint& p, double elevation_rad) {
  const double el = std::clamp(elevation_rad, kMinElevation_rad, std::numbers::pi / 2.0);
  const double s = std::sin(el);
  // Height correction (Niell 1996): Δm = (1/sin E − m(E; a_ht, b_ht, c_ht)) · h [km],
  // applied linearly at any height (it is zero at the zenith).
  const double dm = (1.0 / s - marini(s, kHeightA, kHeightB, kHeightC)) * p.height_km;
  MappingFactors m;
  m.hydrostatic = marini(s, p.ah, p.bh, p.ch) + dm;
  m.wet = marini(s, p.aw, p.bw, p.cw);
  return m;
}

MappingFactors niell_mapping(double elevation_rad, double lat_rad, double height_m, double day_of_year) {
  return niell_mapping(tropo_at(lat_rad, height_m, day_of_year), elevation_rad);
}

double tropo_delay_m(const TropoAtPoint& p, double elevation_rad) {
  const MappingFactors m = niell_mapping(p, elevation_rad);
  return p.zenith.hydrostatic_m * m.hydrostatic + p.zenith.wet_m * m.wet;
}

double tropo_delay_m(double lat_rad, double height_m, double elevation_rad, double day_of_year) {
  return tropo_delay_m(tropo_at(lat_rad, height_m, day_of_year), elevation_rad);
}

}  // namespace navmc::gnss
