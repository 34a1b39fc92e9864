// Signal delays in the atmosphere (Klobuchar, Saastamoinen + standard atmosphere, Niell) and
// the two-state receiver clock.
//
// Reference values that do not come from this code:
//  - Klobuchar: Orekit's KlobucharModelTest.compareExpectedValue (coefficients of a broadcast
//    file, 40° N 100° W, azimuth 210°, elevation 20°, 20:45 → 23.784 m, to 1 mm);
//  - standard atmosphere: the ISA / U.S. Standard Atmosphere 1976 pressure computed here from
//    its defining constants (g0, M0, R*, lapse rate), not from the model's rounded
//    coefficients; saturation vapour pressure from Buck (1981);
//  - Niell: Orekit's NiellMappingFunctionModel test (Le Mans 48° N, 68 m, 1994-01-01,
//    elevation 5° → hydrostatic 10.16, wet 10.75, to 0.01).
// The other checks are properties that a wrong formula breaks: exact values at special
// points (zenith, local midnight, 14:00 local time), symmetries, continuity, monotonicity.
//
// Statistical checks (receiver clock). M = 4000 independent streams (run index 0..M−1 of
// a fixed seed chosen once), each giving the initial state and 8 steps. Sample variances are
// tested against the propagated covariance with the two-sided 99.9 % interval of
// χ²_{M−1}/(M−1) (±7.4 %); sample correlations with the 99.9 % interval of Fisher's z
// (standard error 1/√(M−3)); sample means with 3.29 σ/√M. 15 checks at 1e-3 each: a false
// alarm ~1.5 % for a correct model (the seed is fixed, so a run is deterministic). The exact
// Q entries, the Cholesky factor and the draw order are checked without statistics, against
// the formulas and against a stream drawn by hand.

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>

#include "core/error.hpp"
#include "core/random.hpp"
#include "gnss/atmosphere.hpp"
#include "gnss/receiver_clock.hpp"
#include "allocation_counter.hpp"  // this program counts its heap allocations
#include "test_support.hpp"
#include "core/units.hpp"


namespace navmc::gnss {
namespace {
constexpr double kC = 299792458.0;                 // [m/s]
constexpr std::uint64_t kSeed = 20100701;          // brdc1820.10n's date; fixed once

// =====================================================================================
// Klobuchar
// =====================================================================================

/// Coefficients that make AMP and PER independent of the pierce point: the delay's time and
/// elevation structure can then be checked by hand.
KlobucharCoefficients constant_coefficients(double amp_s, double per_s) {
  KlobucharCoefficients k;
  k.alpha = {amp_s, 0.0, 0.0, 0.0};
  k.beta = {per_s, 0.0, 0.0, 0.0};
  return k;
}

/// The obliquity factor at elevation E [semicircles].
double obliquity(double e_sc) { return 1.0 + 16.0 * std::pow(0.53 - e_sc, 3); }

constexpr double kArithmeticTol = 1e-12;  // [relative] the same few operations, reordered

TEST(Klobuchar, MatchesOrekitReferenceValue) {
  // GIVEN Orekit's test case: ION ALPHA .3820D-07 .1490D-07 -.1790D-06 .0000D-00,
  // ION BETA .1430D+06 .0000D+00 -.3280D+06 .1130D+06; 40° N, 100° W; azimuth 210°,
  // elevation 20°; 2000-01-01 20:45:00 (a Saturday: tow = 6 d + 74700 s). Orekit takes the
  // UTC second of day; the 13 s GPS−UTC offset of 2000 moves the delay by < 0.5 mm.
  KlobucharCoefficients k;
  k.alpha = {0.3820e-07, 0.1490e-07, -0.1790e-06, 0.0};
  k.beta = {0.1430e+06, 0.0, -0.3280e+06, 0.1130e+06};
  const double tow = 6 * 86400.0 + 20 * 3600.0 + 45 * 60.0;
  // WHEN the delay is evaluated
  const double d = klobuchar_delay_m(k, 40 * units::kDeg_rad, -100 * units::kDeg_rad, 210 * units::kDeg_rad, 20 * units::kDeg_rad, tow);
  // THEN it is Orekit's 23.784 m
  constexpr double kReferenceTol_m = 1e-3;  // the reference is printed to 1 mm
  EXPECT_NEAR(d, 23.784, kReferenceTol_m);
}

TEST(Klobuchar, NightFloorIsFiveNanosecondsTimesObliquity) {
  // GIVEN the default coefficients, zenith, azimuth 0 (then the pierce point's longitude is
  // the user's) at longitude 0: local time = tow; local midnight
  const KlobucharCoefficients k = default_klobuchar();
  const double d = klobuchar_delay_m(k, 45 * units::kDeg_rad, 0.0, 0.0, 90 * units::kDeg_rad, 0.0);
  // THEN the delay is c · F · 5 ns with F(zenith) = 1 + 16 · 0.03³ = 1.000432
  EXPECT_NEAR(d, kC * 5e-9 * 1.000432, kArithmeticTol * d);
  // and the same at 02:00 and 22:00 (|x| > 1.57 for the default PER ≈ 86 ks)
  EXPECT_NEAR(klobuchar_delay_m(k, 45 * units::kDeg_rad, 0.0, 0.0, 90 * units::kDeg_rad, 2 * 3600.0), d, kArithmeticTol * d);
  EXPECT_NEAR(klobuchar_delay_m(k, 45 * units::kDeg_rad, 0.0, 0.0, 90 * units::kDeg_rad, 22 * 3600.0), d, kArithmeticTol * d);
}

TEST(Klobuchar, PeakAtFourteenHundredLocalTimeIsFloorPlusAmplitude) {
  // GIVEN AMP = 40 ns, PER = 100 ks everywhere; zenith; user at 90° E, so local time is
  // tow + 6 h: 14:00 local is tow = 08:00
  const double amp = 40e-9;
  const KlobucharCoefficients k = constant_coefficients(amp, 100e3);
  const double f0 = obliquity(0.5);
  const double peak = klobuchar_delay_m(k, 30 * units::kDeg_rad, 90 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, 8 * 3600.0);
  // THEN the delay is c · F · (5 ns + AMP)
  EXPECT_NEAR(peak, kC * f0 * (5e-9 + amp), kArithmeticTol * peak);
  // and it is the day's maximum
  for (double h = 0.0; h < 24.0; h += 0.25) {
    EXPECT_LE(klobuchar_delay_m(k, 30 * units::kDeg_rad, 90 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, h * 3600.0), peak * (1 + 1e-15)) << h;
  }
}

TEST(Klobuchar, DaytimeShapeIsTheIcdPolynomialSymmetricAboutThePeak) {
  // GIVEN AMP = 50 ns, PER = 80 ks; user at longitude 0, zenith, azimuth 0 (local time = tow)
  const double amp = 50e-9, per = 80e3;
  const KlobucharCoefficients k = constant_coefficients(amp, per);
  const double f0 = obliquity(0.5);
  const auto delay = [&](double tow) { return klobuchar_delay_m(k, -20 * units::kDeg_rad, 0.0, 0.0, 90 * units::kDeg_rad, tow); };
  // WHEN x = π/4 (t = 50400 + PER/8)
  const double x = std::numbers::pi / 4.0;
  const double poly = 1.0 - x * x / 2.0 + x * x * x * x / 24.0;  // 0.70743, cos x = 0.70711
  // THEN the delay uses the ICD's 4th-order polynomial, not cos x (a 4.8 mm difference here)
  EXPECT_NEAR(delay(50400.0 + per / 8.0), kC * f0 * (5e-9 + amp * poly), 1e-9);
  // and is symmetric about 14:00
  for (double tau : {100.0, 3600.0, 12000.0, 19000.0}) {
    EXPECT_NEAR(delay(50400.0 + tau), delay(50400.0 - tau), 1e-9) << tau;
  }
  // and beyond |x| = 1.57 (t − 50400 = ±0.26 PER, |x| = 1.63) only the floor remains
  EXPECT_NEAR(delay(50400.0 + 0.26 * per), kC * f0 * 5e-9, 1e-12);
  EXPECT_NEAR(delay(50400.0 - 0.26 * per), kC * f0 * 5e-9, 1e-12);
}

TEST(Klobuchar, LowElevationScalesByTheObliquityFactor) {
  // GIVEN constant AMP and PER and azimuth 0 (the pierce point's longitude, hence local time,
  // does not depend on the elevation)
  const KlobucharCoefficients k = constant_coefficients(30e-9, 90e3);
  const double zenith = klobuchar_delay_m(k, 10 * units::kDeg_rad, 20 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, 40000.0);
  for (double el_deg : {5.0, 15.0, 45.0}) {
    // THEN delay(E) / delay(zenith) = F(E) / F(0.5), F(E) = 1 + 16 (0.53 − E)³
    const double d = klobuchar_delay_m(k, 10 * units::kDeg_rad, 20 * units::kDeg_rad, 0.0, el_deg * units::kDeg_rad, 40000.0);
    EXPECT_NEAR(d / zenith, obliquity(el_deg / 180.0) / obliquity(0.5), kArithmeticTol) << el_deg;
  }
  // F(5°) ≈ 3.03: a low satellite sees three times the zenith delay
  EXPECT_NEAR(obliquity(5.0 / 180.0), 3.0267, 1e-4);
}

TEST(Klobuchar, PiercePointLatitudeIsClampedAt0416Semicircles) {
  // GIVEN users at 80° and 89° (0.444 and 0.494 semicircles), zenith, azimuth 0: both pierce
  // points clamp to 0.416 and the longitude is the user's. AMP = 10 ns + 20 ns/semicircle · φ_m
  // stays positive (the default coefficients give AMP = 0 at high latitudes, hiding φ_m)
  KlobucharCoefficients k;
  k.alpha = {10e-9, 20e-9, 0.0, 0.0};
  k.beta = {90e3, 0.0, 0.0, 0.0};
  const double tow = 50400.0;
  for (double sign : {1.0, -1.0}) {
    const double d80 = klobuchar_delay_m(k, sign * 80 * units::kDeg_rad, 0.3, 0.0, 90 * units::kDeg_rad, tow);
    const double d89 = klobuchar_delay_m(k, sign * 89 * units::kDeg_rad, 0.3, 0.0, 90 * units::kDeg_rad, tow);
    EXPECT_EQ(d80, d89) << sign;
    // while 60° (0.333 semicircles, not clamped) differs
    EXPECT_NE(klobuchar_delay_m(k, sign * 60 * units::kDeg_rad, 0.3, 0.0, 90 * units::kDeg_rad, tow), d80) << sign;
  }
}

TEST(Klobuchar, LocalTimeWrapsAtMidnight) {
  // GIVEN the same geometry at tow and one day (or a week) later
  const KlobucharCoefficients k = default_klobuchar();
  for (double tow : {0.0, 30000.0, 50400.0, 86399.0}) {
    const double d = klobuchar_delay_m(k, 35 * units::kDeg_rad, 139 * units::kDeg_rad, 1.0, 30 * units::kDeg_rad, tow);
    EXPECT_NEAR(klobuchar_delay_m(k, 35 * units::kDeg_rad, 139 * units::kDeg_rad, 1.0, 30 * units::kDeg_rad, tow + 86400.0), d, 1e-9) << tow;
    EXPECT_NEAR(klobuchar_delay_m(k, 35 * units::kDeg_rad, 139 * units::kDeg_rad, 1.0, 30 * units::kDeg_rad, tow + 5 * 86400.0), d, 1e-9) << tow;
  }
  // and a negative 4.32e4 λ_i + tow is wrapped forward: at 90° W (λ_i = −0.5 with azimuth 0)
  // and tow = 1000 s, t = −20600 s is 65800 s = 18:17 local, still on the daytime cosine
  // (|x| = 1.08 for PER = 90 ks) — unwrapped, |x| would be 4.96 and only the floor would remain
  const KlobucharCoefficients c = constant_coefficients(30e-9, 90e3);
  const double west = klobuchar_delay_m(c, 35 * units::kDeg_rad, -90 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, 1000.0);
  EXPECT_NEAR(west, klobuchar_delay_m(c, 35 * units::kDeg_rad, -90 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, 1000.0 + 86400.0), 1e-9);
  EXPECT_GT(west, 1.1 * kC * 5e-9 * obliquity(0.5));
}

TEST(Klobuchar, PeriodAndAmplitudeFloors) {
  // GIVEN PER = 50 ks from the coefficients: the ICD floors it at 72 ks, so x = π/4 is reached
  // at t = 50400 + 72000/8, not 50400 + 50000/8
  const double amp = 20e-9;
  const KlobucharCoefficients k = constant_coefficients(amp, 50e3);
  const double x = std::numbers::pi / 4.0;
  const double poly = 1.0 - x * x / 2.0 + x * x * x * x / 24.0;
  EXPECT_NEAR(klobuchar_delay_m(k, 0.0, 0.0, 0.0, 90 * units::kDeg_rad, 50400.0 + 72000.0 / 8.0),
              kC * obliquity(0.5) * (5e-9 + amp * poly), 1e-9);
  // GIVEN a negative AMP from the coefficients: floored at 0, so even 14:00 sees only 5 ns
  const KlobucharCoefficients neg = constant_coefficients(-10e-9, 90e3);
  EXPECT_NEAR(klobuchar_delay_m(neg, 0.0, 0.0, 0.0, 90 * units::kDeg_rad, 50400.0), kC * obliquity(0.5) * 5e-9, 1e-12);
}

TEST(Klobuchar, BelowTheHorizonTakesTheHorizonValue) {
  const KlobucharCoefficients k = default_klobuchar();
  const double horizon = klobuchar_delay_m(k, 35 * units::kDeg_rad, 10 * units::kDeg_rad, 2.0, 0.0, 45000.0);
  EXPECT_TRUE(std::isfinite(horizon));
  EXPECT_EQ(klobuchar_delay_m(k, 35 * units::kDeg_rad, 10 * units::kDeg_rad, 2.0, -5 * units::kDeg_rad, 45000.0), horizon);
}

TEST(Klobuchar, DefaultCoefficientsAreThoseOfBrdc1820_10n) {
  const KlobucharCoefficients k = default_klobuchar();
  const std::array<double, 4> alpha = {0.4657e-8, 0.1490e-7, -0.5960e-7, -0.1192e-6};
  const std::array<double, 4> beta = {0.8192e5, 0.8192e5, -0.6554e5, -0.5243e6};
  EXPECT_EQ(k.alpha, alpha);
  EXPECT_EQ(k.beta, beta);
}

// =====================================================================================
// Saastamoinen zenith delays and the standard atmosphere
// =====================================================================================

/// ISA / U.S. Standard Atmosphere 1976 pressure [hPa] from its defining constants (up to
/// 20 km): troposphere P0 (T/T0)^(g0 M/(R* L)), isothermal layer P11 exp(−g0 M Δh/(R* T11)).
double isa_pressure_hPa(double h_m) {
  constexpr double g0 = 9.80665, m0 = 0.0289644, r_star = 8.31432, lapse = 0.0065, t0 = 288.15;
  constexpr double t11 = t0 - lapse * 11000.0;
  const double n = g0 * m0 / (r_star * lapse);
  if (h_m <= 11000.0) return 1013.25 * std::pow((t0 - lapse * h_m) / t0, n);
  const double p11 = 1013.25 * std::pow(t11 / t0, n);
  return p11 * std::exp(-g0 * m0 * (h_m - 11000.0) / (r_star * t11));
}

/// The pressure [hPa] the model used, recovered from ZHD through the Davis et al. form:
/// P = ZHD f / 0.0022768, f = 1 − 0.00266 cos 2φ − 0.00028 min(h, 11 km)[km].
double pressure_from_zhd(double lat_rad, double h_m) {
  const double f = 1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * std::min(h_m, 11000.0) * 1e-3;
  return saastamoinen_zenith(lat_rad, h_m).hydrostatic_m * f / 0.0022768;
}

TEST(Saastamoinen, SeaLevelHydrostaticDelayIs2307mmAt45Degrees) {
  // GIVEN sea level at 45° (cos 2φ = 0): ZHD = 0.0022768 · 1013.25 = 2.30697 m
  const ZenithDelays z = saastamoinen_zenith(45 * units::kDeg_rad, 0.0);
  constexpr double kFormulaTol_m = 1e-9;  // cos(2 · 45°) is 6e-17, not 0
  EXPECT_NEAR(z.hydrostatic_m, 0.0022768 * 1013.25, kFormulaTol_m);
  // and at the equator 1/(1 − 0.00266) times more (gravity is weaker)
  EXPECT_NEAR(saastamoinen_zenith(0.0, 0.0).hydrostatic_m, 0.0022768 * 1013.25 / (1.0 - 0.00266), kFormulaTol_m);
}

TEST(Saastamoinen, PressureFollowsTheStandardAtmosphereTo20km) {
  // GIVEN heights from sea level to 20 km (troposphere and the isothermal layer)
  constexpr double kIsaTol = 1e-3;  // [relative] Berg's rounded 2.2557e-5 and 5.2568: < 0.05 % to 20 km
  for (double h = 0.0; h <= 20000.0; h += 1000.0) {
    // THEN the pressure behind ZHD is the ISA's
    EXPECT_NEAR(pressure_from_zhd(45 * units::kDeg_rad, h) / isa_pressure_hPa(h), 1.0, kIsaTol) << h;
  }
  // ZHD(10 km) = 0.0022768 · 264.36 hPa / (1 − 0.0028) ≈ 0.604 m (a quarter of sea level's)
  EXPECT_NEAR(saastamoinen_zenith(45 * units::kDeg_rad, 10000.0).hydrostatic_m, 0.0022768 * isa_pressure_hPa(10000.0) / (1.0 - 0.0028),
              kIsaTol * 0.604);
}

TEST(Saastamoinen, SeaLevelWetDelayUsesSeventyPercentHumidityAt15Celsius) {
  // GIVEN sea level, T = 288.15 K: ZWD = 0.002277 (1255/T + 0.05) e
  const ZenithDelays z = saastamoinen_zenith(45 * units::kDeg_rad, 0.0);
  const double e_hPa = z.wet_m / (0.002277 * (1255.0 / 288.15 + 0.05));
  // THEN e is 70 % of the saturation pressure at 15 °C (Buck 1981: 6.1121 exp(17.502 t/(240.97 + t)) = 17.05 hPa)
  const double e_sat_hPa = 6.1121 * std::exp(17.502 * 15.0 / (240.97 + 15.0));
  constexpr double kVapourTol = 0.01;  // [relative] the Berg/RTKLIB vapour formula is 0.7 % above Buck's at 15 °C
  EXPECT_NEAR(e_hPa / (0.7 * e_sat_hPa), 1.0, kVapourTol);
  // ZWD ≈ 0.12 m, in the usual 0.1–0.25 m of a moderate climate
  EXPECT_GT(z.wet_m, 0.10);
  EXPECT_LT(z.wet_m, 0.25);
}

TEST(Saastamoinen, ContinuousAndDecreasingWithHeight) {
  // GIVEN heights from −500 m to 20 km every 10 m
  ZenithDelays prev = saastamoinen_zenith(37 * units::kDeg_rad, -500.0);
  for (double h = -490.0; h <= 20000.0; h += 10.0) {
    const ZenithDelays z = saastamoinen_zenith(37 * units::kDeg_rad, h);
    // THEN both delays strictly decrease
    ASSERT_LT(z.hydrostatic_m, prev.hydrostatic_m) << h;
    ASSERT_LT(z.wet_m, prev.wet_m) << h;
    prev = z;
  }
  // and are continuous at the tropopause (values 0.1 µm either side of it)
  const double jump_eps = 1e-7;
  constexpr double kJumpTol_m = 1e-10;  // ZHD slope ~6e-5 m/m: the change over 0.2 µm is 1.2e-11 m
  EXPECT_NEAR(saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 - jump_eps).hydrostatic_m,
              saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 + jump_eps).hydrostatic_m, kJumpTol_m);
  EXPECT_NEAR(saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 - jump_eps).wet_m,
              saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 + jump_eps).wet_m, kJumpTol_m);
  // with a continuous slope too (one-sided differences over 1 mm)
  const double eps = 1e-3;
  const double below = saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 - eps).hydrostatic_m;
  const double at = saastamoinen_zenith(37 * units::kDeg_rad, 11000.0).hydrostatic_m;
  const double above = saastamoinen_zenith(37 * units::kDeg_rad, 11000.0 + eps).hydrostatic_m;
  constexpr double kKinkTol = 2e-3;  // curvature over 1 mm and rounding: < 1e-5; ISA's kink in T would give ~0
  EXPECT_NEAR(((above - at) / eps) / ((at - below) / eps), 1.0, kKinkTol);
}

TEST(Saastamoinen, HeightLimits) {
  // Below −500 m the height is clamped (no land is lower than −430 m)
  EXPECT_EQ(saastamoinen_zenith(31 * units::kDeg_rad, -2000.0).hydrostatic_m, saastamoinen_zenith(31 * units::kDeg_rad, -500.0).hydrostatic_m);
  // Far above the atmosphere the delays vanish, finite and non-negative
  for (double h : {50e3, 100e3, 1000e3, 20200e3}) {
    const ZenithDelays z = saastamoinen_zenith(31 * units::kDeg_rad, h);
    EXPECT_TRUE(std::isfinite(z.hydrostatic_m) && std::isfinite(z.wet_m)) << h;
    EXPECT_GE(z.hydrostatic_m, 0.0) << h;
    EXPECT_GE(z.wet_m, 0.0) << h;
    EXPECT_LT(z.hydrostatic_m, 2e-3) << h;
  }
}

// =====================================================================================
// Niell mapping functions
// =====================================================================================

TEST(Niell, IsOneAtTheZenith) {
  for (double lat : {-80.0, -45.0, 0.0, 20.0, 52.0}) {
    for (double h : {-100.0, 0.0, 3000.0, 12000.0}) {
      for (double doy : {1.0, 100.5, 300.0}) {
        const MappingFactors m = niell_mapping(90 * units::kDeg_rad, lat * units::kDeg_rad, h, doy);
        constexpr double kZenithTol = 1e-15;  // numerator and denominator are the same expression
        EXPECT_NEAR(m.hydrostatic, 1.0, kZenithTol) << lat << " " << h << " " << doy;
        EXPECT_NEAR(m.wet, 1.0, kZenithTol) << lat << " " << h << " " << doy;
      }
    }
  }
}

TEST(Niell, MatchesOrekitReferenceAtFiveDegrees) {
  // GIVEN Orekit's test case: Le Mans (48° N, 68 m), 1994-01-01 (day 1), elevation 5°
  const MappingFactors m = niell_mapping(5 * units::kDeg_rad, 48 * units::kDeg_rad, 68.0, 1.0);
  // THEN hydrostatic 10.16, wet 10.75
  constexpr double kReferenceTol = 0.01;  // the reference values are printed to two decimals
  EXPECT_NEAR(m.hydrostatic, 10.16, kReferenceTol);
  EXPECT_NEAR(m.wet, 10.75, kReferenceTol);
}

TEST(Niell, ApproachesCosecantAtHighElevation) {
  // Above 60° the atmosphere's curvature hardly matters: m ≈ 1/sin E to better than 0.1 %
  constexpr double kFlatEarthTol = 1e-3;  // [relative] Niell − csc is −0.04 % at 60°, less above
  for (double el = 60.0; el <= 90.0; el += 2.0) {
    const MappingFactors m = niell_mapping(el * units::kDeg_rad, 45 * units::kDeg_rad, 200.0, 150.0);
    const double csc = 1.0 / std::sin(el * units::kDeg_rad);
    EXPECT_NEAR(m.hydrostatic / csc, 1.0, kFlatEarthTol) << el;
    EXPECT_NEAR(m.wet / csc, 1.0, kFlatEarthTol) << el;
    // and it is slightly below csc (the ray through a curved atmosphere is shorter)
    if (el < 90.0) {
      EXPECT_LT(m.hydrostatic, csc) << el;
      EXPECT_LT(m.wet, csc) << el;
    }
  }
}

TEST(Niell, IncreasesMonotonicallyAsElevationDecreases) {
  for (double lat : {-60.0, 0.0, 37.5, 70.0}) {
    for (double h : {0.0, 3048.0, 12000.0}) {
      MappingFactors prev = niell_mapping(90 * units::kDeg_rad, lat * units::kDeg_rad, h, 200.0);
      for (double el = 89.9; el > 0.0; el -= 0.1) {
        const MappingFactors m = niell_mapping(el * units::kDeg_rad, lat * units::kDeg_rad, h, 200.0);
        ASSERT_GT(m.hydrostatic, prev.hydrostatic) << lat << " " << h << " " << el;
        ASSERT_GT(m.wet, prev.wet) << lat << " " << h << " " << el;
        prev = m;
      }
    }
  }
}

TEST(Niell, SouthernSeasonsAreHalfAYearLater) {
  // m_h(φ, t) = m_h(−φ, t + 365.25/2); the wet function has no seasonal term
  constexpr double kShiftTol = 1e-12;  // the half-year shift is added and removed in floating point
  for (double lat : {20.0, 45.0, 68.0}) {
    for (double doy : {1.0, 28.0, 120.3, 250.0}) {
      const MappingFactors n = niell_mapping(7 * units::kDeg_rad, lat * units::kDeg_rad, 500.0, doy);
      const MappingFactors s = niell_mapping(7 * units::kDeg_rad, -lat * units::kDeg_rad, 500.0, doy + 365.25 / 2.0);
      EXPECT_NEAR(n.hydrostatic, s.hydrostatic, kShiftTol) << lat << " " << doy;
      EXPECT_EQ(n.wet, niell_mapping(7 * units::kDeg_rad, lat * units::kDeg_rad, 500.0, doy + 100.0).wet);
    }
  }
  // the seasonal term is active: winter and summer differ by ~0.05 at 45°, 5°
  const double winter = niell_mapping(5 * units::kDeg_rad, 45 * units::kDeg_rad, 0.0, 28.0).hydrostatic;
  const double summer = niell_mapping(5 * units::kDeg_rad, 45 * units::kDeg_rad, 0.0, 28.0 + 365.25 / 2.0).hydrostatic;
  EXPECT_GT(winter - summer, 0.03);
}

TEST(Niell, LatitudeTableIsHeldOutside15To75DegreesAndContinuous) {
  const auto mh = [](double lat_deg) { return niell_mapping(5 * units::kDeg_rad, lat_deg * units::kDeg_rad, 0.0, 80.0).hydrostatic; };
  const auto mw = [](double lat_deg) { return niell_mapping(5 * units::kDeg_rad, lat_deg * units::kDeg_rad, 0.0, 80.0).wet; };
  // held at the 15° row down to the equator (its seasonal amplitude is 0: no jump across it)
  EXPECT_EQ(mh(0.0), mh(15.0));
  EXPECT_EQ(mh(-3.0), mh(15.0));
  EXPECT_EQ(mw(7.0), mw(15.0));
  // held at the 75° row to the pole
  EXPECT_EQ(mh(75.0), mh(89.0));
  EXPECT_EQ(mw(75.0), mw(90.0));
  // continuous at the table rows
  for (double node : {30.0, 45.0, 60.0}) {
    EXPECT_NEAR(mh(node - 1e-9), mh(node + 1e-9), 1e-9) << node;
    EXPECT_NEAR(mw(node - 1e-9), mw(node + 1e-9), 1e-9) << node;
  }
  // and the rows matter: 15° and 75° differ
  EXPECT_GT(std::abs(mh(75.0) - mh(15.0)), 0.01);
}

TEST(Niell, HeightCorrectionRaisesTheHydrostaticFunctionOnly) {
  const MappingFactors low = niell_mapping(5 * units::kDeg_rad, 45 * units::kDeg_rad, 0.0, 28.0);
  const MappingFactors high = niell_mapping(5 * units::kDeg_rad, 45 * units::kDeg_rad, 15000.0, 28.0);
  // Δm = (1/sin E − m(E; a_ht, b_ht, c_ht)) · h_km ≈ 0.022 per km at 5°
  EXPECT_NEAR(high.hydrostatic - low.hydrostatic, 0.0220 * 15.0, 0.0005 * 15.0);
  EXPECT_EQ(high.wet, low.wet);
}

TEST(Niell, FiniteAtAndBelowTheHorizon) {
  const MappingFactors at0 = niell_mapping(0.0, 45 * units::kDeg_rad, 10000.0, 28.0);
  const MappingFactors below = niell_mapping(-0.2, 45 * units::kDeg_rad, 10000.0, 28.0);
  EXPECT_TRUE(std::isfinite(at0.hydrostatic) && std::isfinite(at0.wet));
  EXPECT_EQ(below.hydrostatic, at0.hydrostatic);
  EXPECT_EQ(below.wet, at0.wet);
  // about 36 (hydrostatic) and 54 (wet) at the horizon from sea level
  const MappingFactors sea = niell_mapping(0.0, 45 * units::kDeg_rad, 0.0, 28.0);
  EXPECT_GT(sea.hydrostatic, 30.0);
  EXPECT_LT(sea.hydrostatic, 40.0);
  EXPECT_GT(sea.wet, 45.0);
  EXPECT_LT(sea.wet, 60.0);
}

TEST(TropoDelay, IsZenithDelaysTimesMappingFunctions) {
  for (double el : {3.0, 10.0, 45.0, 90.0}) {
    const ZenithDelays z = saastamoinen_zenith(50 * units::kDeg_rad, 800.0);
    const MappingFactors m = niell_mapping(el * units::kDeg_rad, 50 * units::kDeg_rad, 800.0, 190.0);
    EXPECT_NEAR(tropo_delay_m(50 * units::kDeg_rad, 800.0, el * units::kDeg_rad, 190.0), z.hydrostatic_m * m.hydrostatic + z.wet_m * m.wet,
                1e-12)
        << el;
  }
  // ~2.43 m at the zenith and ~25 m at 5° from sea level
  EXPECT_NEAR(tropo_delay_m(45 * units::kDeg_rad, 0.0, 90 * units::kDeg_rad, 28.0), 2.427, 0.001);
  EXPECT_NEAR(tropo_delay_m(45 * units::kDeg_rad, 0.0, 5 * units::kDeg_rad, 28.0), 24.7, 0.2);
}

TEST(Atmosphere, DoesNotAllocate) {
  const KlobucharCoefficients k = default_klobuchar();
  const long long before = navmc::test::allocations();
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    sink += klobuchar_delay_m(k, 0.6, 2.2, 0.1 * i, 0.01 * i, 1000.0 * i);
    sink += tropo_delay_m(0.6, 100.0 * i, 0.015 * i, 3.0 * i);
  }
  EXPECT_EQ(navmc::test::allocations(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

// =====================================================================================
// Receiver clock
// =====================================================================================

constexpr double kTwoPiSq = 2.0 * std::numbers::pi * std::numbers::pi;

RandomStream clock_stream(std::uint64_t run) { return RandomStream({kSeed, run, StreamSource::receiver_clock, 0}); }

TEST(ReceiverClock, ProcessNoiseEntriesAreTheExactDiscretization) {
  // GIVEN a TCXO and dt = 0.5 s
  const ReceiverClockConfig cfg = ReceiverClockConfig::preset("tcxo");
  const double dt = 0.5;
  const ReceiverClock clk(cfg, dt);
  // THEN S_b = h0/2, S_d = 2π² h−2 and Q = [[S_b dt + S_d dt³/3, S_d dt²/2], [., S_d dt]]
  const double sb = 2e-19 / 2.0, sd = kTwoPiSq * 2e-20;
  constexpr double kFormulaTol = 1e-15;  // [relative] same products, different order
  EXPECT_NEAR(clk.q_bb(), sb * dt + sd * dt * dt * dt / 3.0, kFormulaTol * clk.q_bb());
  EXPECT_NEAR(clk.q_bd(), sd * dt * dt / 2.0, kFormulaTol * clk.q_bd());
  EXPECT_NEAR(clk.q_dd(), sd * dt, kFormulaTol * clk.q_dd());
}

/// Covariance [[bb, bd], [bd, dd]] after `steps` transitions from the initial state.
struct Cov2 {
  double bb, bd, dd;
};
Cov2 propagate(const ReceiverClockConfig& cfg, double dt, int steps) {
  const double sb = cfg.h0 / 2.0, sd = kTwoPiSq * cfg.h_minus2;
  const double qbb = sb * dt + sd * dt * dt * dt / 3.0, qbd = sd * dt * dt / 2.0, qdd = sd * dt;
  Cov2 p{cfg.initial_bias_sigma_s * cfg.initial_bias_sigma_s, 0.0,
         cfg.initial_drift_sigma_sps * cfg.initial_drift_sigma_sps};
  for (int k = 0; k < steps; ++k) {
    // Φ P Φᵀ + Q with Φ = [[1, dt], [0, 1]]
    const Cov2 n{p.bb + 2.0 * dt * p.bd + dt * dt * p.dd + qbb, p.bd + dt * p.dd + qbd, p.dd + qdd};
    p = n;
  }
  return p;
}

struct Sample2 {
  double var_b, var_d, corr, mean_b, mean_d;
};
Sample2 sample_stats(const std::vector<ClockState>& x) {
  const double n = static_cast<double>(x.size());
  double mb = 0, md = 0;
  for (const ClockState& s : x) {
    mb += s.bias_s;
    md += s.drift_sps;
  }
  mb /= n;
  md /= n;
  double sbb = 0, sdd = 0, sbd = 0;
  for (const ClockState& s : x) {
    sbb += (s.bias_s - mb) * (s.bias_s - mb);
    sdd += (s.drift_sps - md) * (s.drift_sps - md);
    sbd += (s.bias_s - mb) * (s.drift_sps - md);
  }
  return {sbb / (n - 1), sdd / (n - 1), sbd / std::sqrt(sbb * sdd), mb, md};
}

/// Checks a sample of M states against covariance p (zero mean) at 99.9 % per check.
void expect_distribution(const std::vector<ClockState>& x, const Cov2& p, const std::string& what) {
  SCOPED_TRACE(what);
  const double m = static_cast<double>(x.size());
  const boost::math::chi_squared chi2(m - 1.0);
  const double lo = boost::math::quantile(chi2, 0.0005) / (m - 1.0);
  const double hi = boost::math::quantile(chi2, 0.9995) / (m - 1.0);
  constexpr double kZ999 = 3.2905;  // two-sided 99.9 % normal quantile
  const Sample2 s = sample_stats(x);
  EXPECT_GT(s.var_b / p.bb, lo);
  EXPECT_LT(s.var_b / p.bb, hi);
  EXPECT_GT(s.var_d / p.dd, lo);
  EXPECT_LT(s.var_d / p.dd, hi);
  const double rho = p.bd / std::sqrt(p.bb * p.dd);
  EXPECT_NEAR(std::atanh(s.corr), std::atanh(rho), kZ999 / std::sqrt(m - 3.0)) << "corr " << s.corr << " want " << rho;
  EXPECT_NEAR(s.mean_b / std::sqrt(p.bb), 0.0, kZ999 / std::sqrt(m));
  EXPECT_NEAR(s.mean_d / std::sqrt(p.dd), 0.0, kZ999 / std::sqrt(m));
}

TEST(ReceiverClock, MonteCarloCovarianceMatchesThePropagatedOne) {
  // GIVEN the TCXO (S_b = 1e-19 s²/s, S_d = 3.9e-19 s²/s³) at dt = 1 s, where the two terms
  // of q_bb (S_b dt = 1e-19, S_d dt³/3 = 1.3e-19 s²) are comparable, and initial σ of the
  // same size (σ_b0² = σ_d0² = 9e-20): after one step every term of P_1 = Φ P_0 Φᵀ + Q is a
  // sizeable share of its entry (a wrong dt³/3, dt²/2, h0/2 or 2π² moves a variance by
  // 15–50 % or the correlation by > 0.1); after 8 steps the drift's random walk dominates
  ReceiverClockConfig cfg = ReceiverClockConfig::preset("tcxo");
  cfg.initial_bias_sigma_s = 3e-10;
  cfg.initial_drift_sigma_sps = 3e-10;
  const double dt = 1.0;
  constexpr int kRuns = 4000, kSteps = 8;
  std::vector<ClockState> x0(kRuns), x1(kRuns), x8(kRuns);
  // WHEN each of M streams gives the initial state and K steps
  for (int r = 0; r < kRuns; ++r) {
    ReceiverClock clk(cfg, dt);
    RandomStream s = clock_stream(static_cast<std::uint64_t>(r));
    x0[r] = clk.next(s);
    x1[r] = clk.next(s);
    for (int k = 1; k < kSteps; ++k) x8[r] = clk.next(s);
  }
  // THEN the initial states are N(0, diag(σ_b0², σ_d0²)) and the later ones N(0, P_k)
  expect_distribution(x0, propagate(cfg, dt, 0), "initial state");
  expect_distribution(x1, propagate(cfg, dt, 1), "after 1 step");
  expect_distribution(x8, propagate(cfg, dt, kSteps), "after 8 steps");
}

TEST(ReceiverClock, RerunWithTheSameKeyIsBitIdentical) {
  const ReceiverClockConfig cfg = ReceiverClockConfig::preset("ocxo");
  ReceiverClock a(cfg, 0.1), b(cfg, 0.1);
  RandomStream sa = clock_stream(7), sb = clock_stream(7);
  for (int k = 0; k < 1000; ++k) {
    const ClockState xa = a.next(sa), xb = b.next(sb);
    ASSERT_EQ(xa.bias_s, xb.bias_s) << k;
    ASSERT_EQ(xa.drift_sps, xb.drift_sps) << k;
  }
  // and another run index gives another sequence
  ReceiverClock c7(cfg, 0.1), c8(cfg, 0.1);
  RandomStream s7 = clock_stream(7), s8 = clock_stream(8);
  EXPECT_NE(c7.next(s7).bias_s, c8.next(s8).bias_s);
}

TEST(ReceiverClock, DrawsTwoNormalsPerCallBiasThenDrift) {
  // GIVEN a clock and a stream with the same key drawn by hand
  const ReceiverClockConfig cfg = ReceiverClockConfig::preset("tcxo");
  const double dt = 1.0;
  ReceiverClock clk(cfg, dt);
  RandomStream s = clock_stream(3), manual = clock_stream(3);
  // the Cholesky factor of the 2×2 Q, written out
  const double l11 = std::sqrt(clk.q_bb()), l21 = clk.q_bd() / l11;
  const double l22 = std::sqrt(clk.q_dd() - l21 * l21);
  // THEN the first call is (σ_b0 w0, σ_d0 w1) and each later one Φ x + L (w_b, w_d)
  double b = cfg.initial_bias_sigma_s * manual.normal();
  double d = cfg.initial_drift_sigma_sps * manual.normal();
  ClockState x = clk.next(s);
  EXPECT_EQ(x.bias_s, b);
  EXPECT_EQ(x.drift_sps, d);
  constexpr double kCholeskyTol = 1e-9;  // [relative to the step's noise] l22 formed two ways
  for (int k = 0; k < 50; ++k) {
    const double wb = manual.normal(), wd = manual.normal();
    b = b + dt * d + l11 * wb;
    d = d + l21 * wb + l22 * wd;
    x = clk.next(s);
    ASSERT_NEAR(x.bias_s, b, kCholeskyTol * l11 * 50) << k;
    ASSERT_NEAR(x.drift_sps, d, kCholeskyTol * std::sqrt(clk.q_dd()) * 50) << k;
    ASSERT_EQ(s.words_drawn(), manual.words_drawn()) << k;
  }
  EXPECT_EQ(clk.current().bias_s, x.bias_s);
}

TEST(ReceiverClock, DegenerateNoiseStillDrawsTwoNormalsPerCall) {
  // GIVEN h−2 = 0 (no random-walk frequency): q_bd = q_dd = 0, the drift stays at its start
  ReceiverClockConfig white;
  white.h_minus2 = 0.0;
  ReceiverClock clk(white, 1.0);
  EXPECT_EQ(clk.q_bd(), 0.0);
  EXPECT_EQ(clk.q_dd(), 0.0);
  RandomStream s = clock_stream(11), manual = clock_stream(11);
  const double d0 = clk.next(s).drift_sps;
  for (int k = 0; k < 20; ++k) {
    const ClockState x = clk.next(s);
    EXPECT_EQ(x.drift_sps, d0);
    EXPECT_TRUE(std::isfinite(x.bias_s));
  }
  for (int k = 0; k < 2 * 21; ++k) manual.normal();
  EXPECT_EQ(s.words_drawn(), manual.words_drawn());

  // GIVEN h0 = h−2 = 0 and no initial uncertainty: the clock is exactly zero forever, and the
  // stream still advances two normals per call
  ReceiverClockConfig none;
  none.h0 = 0.0;
  none.h_minus2 = 0.0;
  none.initial_bias_sigma_s = 0.0;
  none.initial_drift_sigma_sps = 0.0;
  ReceiverClock zero(none, 1.0);
  RandomStream z = clock_stream(12), zm = clock_stream(12);
  for (int k = 0; k < 10; ++k) {
    const ClockState x = zero.next(z);
    EXPECT_EQ(x.bias_s, 0.0);
    EXPECT_EQ(x.drift_sps, 0.0);
    zm.normal();
    zm.normal();
    EXPECT_EQ(z.words_drawn(), zm.words_drawn());
  }

  // GIVEN h0 = h−2 = 0 with an initial drift: the bias ramps deterministically, b_k = b_0 + k dt d_0
  ReceiverClockConfig ramp = none;
  ramp.initial_bias_sigma_s = 1e-6;
  ramp.initial_drift_sigma_sps = 1e-8;
  ReceiverClock r(ramp, 0.5);
  RandomStream rs = clock_stream(13);
  const ClockState x0 = r.next(rs);
  ClockState xk = x0;
  for (int k = 1; k <= 10; ++k) xk = r.next(rs);
  EXPECT_NEAR(xk.bias_s, x0.bias_s + 10 * 0.5 * x0.drift_sps, 1e-20);
  EXPECT_EQ(xk.drift_sps, x0.drift_sps);
}

TEST(ReceiverClock, PresetsKeepTheInitialSigmaAndRankByStability) {
  const ReceiverClockConfig def;
  const ReceiverClockConfig tcxo = ReceiverClockConfig::preset("tcxo");
  const ReceiverClockConfig ocxo = ReceiverClockConfig::preset("ocxo");
  const ReceiverClockConfig rb = ReceiverClockConfig::preset("rubidium");
  // the default is the TCXO
  EXPECT_EQ(tcxo.h0, def.h0);
  EXPECT_EQ(tcxo.h_minus2, def.h_minus2);
  for (const ReceiverClockConfig* c : {&tcxo, &ocxo, &rb}) {
    EXPECT_NO_THROW(c->validate());
    EXPECT_EQ(c->initial_bias_sigma_s, def.initial_bias_sigma_s);
    EXPECT_EQ(c->initial_drift_sigma_sps, def.initial_drift_sigma_sps);
  }
  // Allan variance of white + random-walk FM, σ_y²(τ) = h0/(2τ) + (2π²/3) h−2 τ: the oven and
  // the atomic standard beat the TCXO at 1 s and at 1 h, and rubidium wins at 1 day
  const auto avar = [](const ReceiverClockConfig& c, double tau) {
    return c.h0 / (2.0 * tau) + kTwoPiSq / 3.0 * c.h_minus2 * tau;
  };
  for (double tau : {1.0, 3600.0}) {
    EXPECT_LT(avar(ocxo, tau), avar(tcxo, tau)) << tau;
    EXPECT_LT(avar(rb, tau), avar(tcxo, tau)) << tau;
  }
  EXPECT_LT(avar(rb, 86400.0), avar(ocxo, 86400.0));
}

TEST(ReceiverClock, ValidateNamesTheField) {
  using test::expect_config_error;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* field;
    double ReceiverClockConfig::*member;
  };
  for (const Case& c : {Case{"h0", &ReceiverClockConfig::h0}, Case{"h_minus2", &ReceiverClockConfig::h_minus2},
                        Case{"initial_bias_sigma_s", &ReceiverClockConfig::initial_bias_sigma_s},
                        Case{"initial_drift_sigma_sps", &ReceiverClockConfig::initial_drift_sigma_sps}}) {
    for (double bad : {nan, -1e-20, inf}) {
      ReceiverClockConfig cfg;
      cfg.*c.member = bad;
      const ConfigError e = expect_config_error([&] { cfg.validate(); });
      EXPECT_EQ(e.field(), c.field) << bad;
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
      // the constructor validates too
      EXPECT_EQ(expect_config_error([&] { ReceiverClock clk(cfg, 1.0); }).field(), c.field);
    }
    ReceiverClockConfig zero;
    zero.*c.member = 0.0;  // zero is allowed
    EXPECT_NO_THROW(zero.validate()) << c.field;
  }
  for (double bad_dt : {0.0, -1.0, nan, inf}) {
    EXPECT_EQ(expect_config_error([&] { ReceiverClock clk(ReceiverClockConfig{}, bad_dt); }).field(), "dt_s") << bad_dt;
  }
}

TEST(ReceiverClock, UnknownPresetListsTheNames) {
  const ConfigError e = test::expect_config_error([] { (void)ReceiverClockConfig::preset("cesium"); });
  EXPECT_EQ(e.field(), "oscillator");
  EXPECT_EQ(e.value(), "cesium");
  for (const char* name : {"tcxo", "ocxo", "rubidium"}) {
    EXPECT_NE(e.rule().find(name), std::string::npos) << e.rule();
  }
}

TEST(ReceiverClock, NextDoesNotAllocate) {
  ReceiverClock clk(ReceiverClockConfig::preset("rubidium"), 1.0);
  RandomStream s = clock_stream(99);
  const long long before = navmc::test::allocations();
  double sink = 0.0;
  for (int k = 0; k < 1000; ++k) sink += clk.next(s).bias_s;
  EXPECT_EQ(navmc::test::allocations(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace navmc::gnss
