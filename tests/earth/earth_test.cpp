/// @file earth_test.cpp
/// Tests of models/earth/earth.hpp against GeographicLib (Geocentric, NormalGravity,
/// Ellipsoid: the WGS-84 reference implementations) and against textbook closed forms
/// (Groves 2nd ed. §2.4, §5.4) written out here, independently of the library.

#include "earth/earth.hpp"

#include <GeographicLib/Ellipsoid.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "earth/wgs84.hpp"
#include "core/units.hpp"

namespace {

using navmc::Mat3;
using navmc::Vec3;
using navmc::earth::Lla;
namespace earth = navmc::earth;
namespace wgs84 = navmc::wgs84;

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Tolerances.
constexpr double kPositionTol_m = 1e-4;        // required: ECEF/LLA vs GeographicLib (brief)
constexpr double kGravityTol_mps2 = 1e-6;      // required: normal gravity vs GeographicLib (brief)
constexpr double kGravityClaimTol_mps2 = 1e-10;  // header: J2..J8 truncation < 1e-11, + rounding
constexpr double kSomiglianaTol_mps2 = 1e-9;   // wgs84 gamma_e, gamma_p are given to 1e-10
constexpr double kRadiusTol_m = 1e-7;          // closed forms, ~100 ulp of 6.4e6 m
constexpr double kRadiusNumDiffTol_m = 1e-3;   // central difference, delta 1e-5 rad:
                                               // truncation R d^2/6 + rounding ulp(r)/d ~ 2e-4 m
constexpr double kUnitVecTol = 1e-15;          // unit vectors, a few ulp
constexpr double kRateRelTol = 1e-14;          // same closed forms, relative
constexpr double kUnitStepTol_m = 1e-6;        // 1 m NED step: curvature sag d^2/2R <= 5e-7 m
constexpr double kChordTol_m = 1e-8;           // exact chord near the pole, ECEF rounding ~1e-9 m
constexpr double kSmallOffsetTol_m = 1e-8;     // lla_plus_ned <-> ned_from_lla_delta, 100 m offsets:
                                               // ulp(lat) * R ~ 1.4e-9 m after subtraction

// Fixed, arbitrary seeds (not tuned). One stream per test.
constexpr std::uint64_t kSeedPoints = 20240602;
constexpr std::uint64_t kSeedProperties = 99;
constexpr int kNumRandomPoints = 1000;
constexpr double kGnssOrbitHeight_m = 20'200e3;  // GPS orbit height above the ellipsoid

// ---------------------------------------------------------------------------------------
// Test points and textbook forms.

struct Point {
  double lat_deg, lon_deg, h_m;
  Lla lla() const { return {lat_deg * navmc::units::kDeg_rad, lon_deg * navmc::units::kDeg_rad, h_m}; }
};

/// 1000 random points (lat, lon uniform in degrees, h uniform in [-500 m, 30 km]), then
/// the poles and the equator at several longitudes and heights, then (if asked) points at
/// GNSS-orbit height.
std::vector<Point> test_points(bool with_orbit) {
  std::mt19937_64 rng(kSeedPoints);
  std::uniform_real_distribution<double> lat(-90.0, 90.0), lon(-180.0, 180.0), h(-500.0, 30e3);
  std::vector<Point> pts;
  for (int i = 0; i < kNumRandomPoints; ++i) pts.push_back({lat(rng), lon(rng), h(rng)});
  for (double la : {-90.0, 0.0, 90.0}) {
    for (double lo : {-180.0, -90.0, 0.0, 45.0, 180.0}) {
      for (double hh : {-500.0, 0.0, 30e3}) pts.push_back({la, lo, hh});
    }
  }
  if (with_orbit) {
    for (double la : {-90.0, -55.0, 0.0, 1e-6, 30.0, 89.999, 90.0}) {
      pts.push_back({la, lon(rng), kGnssOrbitHeight_m});
    }
    for (int i = 0; i < 20; ++i) pts.push_back({lat(rng), lon(rng), kGnssOrbitHeight_m});
  }
  return pts;
}

/// Textbook radii of curvature (Groves eq. 2.105, 2.106).
double meridian_radius(double lat) {
  const double d2 = 1.0 - wgs84::kE2 * std::sin(lat) * std::sin(lat);
  return wgs84::kA_m * (1.0 - wgs84::kE2) / std::pow(d2, 1.5);
}
double transverse_radius(double lat) {
  return wgs84::kA_m / std::sqrt(1.0 - wgs84::kE2 * std::sin(lat) * std::sin(lat));
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

/// NED metres between two geodetic positions at the same place (small differences).
Vec3 lla_difference_m(const Lla& a, const Lla& b) {
  return Vec3((b.lat - a.lat) * (meridian_radius(a.lat) + a.h),
              wrap_pi(b.lon - a.lon) * (transverse_radius(a.lat) + a.h) * std::cos(a.lat),
              -(b.h - a.h));
}

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

void print_max(const char* what, double value, const char* unit) {
  std::printf("[ max err  ] %-44s %.3e %s\n", what, value, unit);
}

const GeographicLib::Geocentric& geocentric() { return GeographicLib::Geocentric::WGS84(); }

// ---------------------------------------------------------------------------------------
// Geodetic <-> ECEF

TEST(EcefFromLla, MatchesGeographicLib) {
  double worst = 0.0;
  for (const Point& p : test_points(true)) {
    double X, Y, Z;
    geocentric().Forward(p.lat_deg, p.lon_deg, p.h_m, X, Y, Z);
    const double err = (earth::ecef_from_lla(p.lla()) - Vec3(X, Y, Z)).norm();
    EXPECT_LT(err, kPositionTol_m) << p.lat_deg << ", " << p.lon_deg << ", " << p.h_m;
    worst = std::max(worst, err);
  }
  print_max("ecef_from_lla vs Geocentric::Forward", worst, "m");
}

TEST(LlaFromEcef, MatchesGeographicLib) {
  double worst = 0.0;
  for (const Point& p : test_points(true)) {
    double X, Y, Z, lat, lon, h;
    geocentric().Forward(p.lat_deg, p.lon_deg, p.h_m, X, Y, Z);
    geocentric().Reverse(X, Y, Z, lat, lon, h);
    const Lla ref{lat * navmc::units::kDeg_rad, lon * navmc::units::kDeg_rad, h};
    const double err = lla_difference_m(ref, earth::lla_from_ecef(Vec3(X, Y, Z))).norm();
    EXPECT_LT(err, kPositionTol_m) << p.lat_deg << ", " << p.lon_deg << ", " << p.h_m;
    worst = std::max(worst, err);
  }
  print_max("lla_from_ecef vs Geocentric::Reverse", worst, "m");
}

TEST(LlaFromEcef, RoundTripThroughEcef) {
  double worst = 0.0;
  for (const Point& p : test_points(true)) {
    const Lla lla = p.lla();
    const double err = lla_difference_m(lla, earth::lla_from_ecef(earth::ecef_from_lla(lla))).norm();
    EXPECT_LT(err, kPositionTol_m) << p.lat_deg << ", " << p.lon_deg << ", " << p.h_m;
    worst = std::max(worst, err);
  }
  print_max("LLA -> ECEF -> LLA", worst, "m");
}

TEST(LlaFromEcef, Pole) {
  // GIVEN points on the polar axis (x = y = 0)
  for (double z : {6356752.314245179, 6356752.314245179 + 30e3, -6356752.314245179 - 500.0,
                   26'600e3, 1e6}) {
    // WHEN converted  THEN the latitude is exactly +-90 deg and h = |z| - b
    const Lla got = earth::lla_from_ecef(Vec3(0.0, 0.0, z));
    EXPECT_EQ(got.lat, std::copysign(kPi / 2, z)) << z;
    EXPECT_NEAR(got.h, std::abs(z) - wgs84::kB_m, kPositionTol_m) << z;
  }
}

TEST(LlaFromEcef, DeepInteriorStillValidBeyond50Km) {
  // GIVEN points between 60 km and 6000 km from the centre (the header: valid beyond ~50 km)
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> z(-1.0, 1.0), az(-kPi, kPi);
  double worst = 0.0;
  for (double radius : {60e3, 100e3, 1000e3, 3000e3, 6000e3}) {
    for (int i = 0; i < 50; ++i) {
      const double zz = z(rng), a = az(rng), rho = std::sqrt(1.0 - zz * zz);
      const Vec3 r = radius * Vec3(rho * std::cos(a), rho * std::sin(a), zz);
      // WHEN converted to geodetic and back  THEN the same point, and GeographicLib's answer
      const Lla lla = earth::lla_from_ecef(r);
      const double err = (earth::ecef_from_lla(lla) - r).norm();
      double lat, lon, h;
      geocentric().Reverse(r.x(), r.y(), r.z(), lat, lon, h);
      EXPECT_LT(err, kPositionTol_m) << "radius " << radius;
      EXPECT_NEAR(lla.h, h, kPositionTol_m) << "radius " << radius;
      worst = std::max(worst, err);
    }
  }
  print_max("ECEF -> LLA -> ECEF, 60..6000 km from centre", worst, "m");
}

TEST(LlaFromEcef, ThrowsForCentreAndNaN) {
  EXPECT_THROW(earth::lla_from_ecef(Vec3::Zero()), std::domain_error);
  EXPECT_THROW(earth::lla_from_ecef(Vec3(10e3, -20e3, 5e3)), std::domain_error);
  EXPECT_THROW(earth::lla_from_ecef(Vec3(kNaN, 0.0, 0.0)), std::domain_error);
  EXPECT_THROW(earth::lla_from_ecef(Vec3(wgs84::kA_m, kNaN, 0.0)), std::domain_error);
  EXPECT_THROW(earth::lla_from_ecef(Vec3(wgs84::kA_m, 0.0, kNaN)), std::domain_error);
  EXPECT_NO_THROW(earth::lla_from_ecef(Vec3(wgs84::kA_m, 0.0, 0.0)));
}

TEST(LlaFromEcef, ThrowsForInfiniteInput) {
  // Regression: the guard `!(|r|^2 > 50 km^2)` once let +-inf through and returned NaN
  // instead of the std::domain_error its message ("... or not finite") promises.
  const double inf = std::numeric_limits<double>::infinity();
  for (const Vec3& r : {Vec3(inf, 0.0, 0.0), Vec3(0.0, 0.0, -inf), Vec3(wgs84::kA_m, inf, 0.0)}) {
    try {
      const Lla got = earth::lla_from_ecef(r);
      ADD_FAILURE() << "lla_from_ecef(" << r.transpose() << ") returned lat " << got.lat
                    << ", lon " << got.lon << ", h " << got.h << ": expected std::domain_error";
    } catch (const std::domain_error&) {
    }
  }
}

// ---------------------------------------------------------------------------------------
// Normal gravity

TEST(GravityN, MatchesGeographicLibNormalGravity) {
  const GeographicLib::NormalGravity& ng = GeographicLib::NormalGravity::WGS84();
  double worst_n = 0.0, worst_d = 0.0;
  for (const Point& p : test_points(false)) {
    double gammay, gammaz;  // northward, upward
    ng.Gravity(p.lat_deg, p.h_m, gammay, gammaz);
    const Vec3 g = earth::gravity_n(p.lat_deg * navmc::units::kDeg_rad, p.h_m);
    EXPECT_EQ(g.y(), 0.0);
    EXPECT_LT(std::abs(g.x() - gammay), kGravityTol_mps2) << p.lat_deg << ", " << p.h_m;
    EXPECT_LT(std::abs(g.z() + gammaz), kGravityTol_mps2) << p.lat_deg << ", " << p.h_m;
    worst_n = std::max(worst_n, std::abs(g.x() - gammay));
    worst_d = std::max(worst_d, std::abs(g.z() + gammaz));
  }
  print_max("gravity_n north vs NormalGravity (h <= 30 km)", worst_n, "m/s^2");
  print_max("gravity_n down vs NormalGravity (h <= 30 km)", worst_d, "m/s^2");
  // The header claims a J2..J8 truncation error below 1e-11 m/s^2.
  EXPECT_LT(std::max(worst_n, worst_d), kGravityClaimTol_mps2);
}

TEST(GravityN, GnssOrbitHeightMatchesGeographicLib) {
  // The zonal series converges everywhere outside ~E = 522 km from the centre.
  const GeographicLib::NormalGravity& ng = GeographicLib::NormalGravity::WGS84();
  double worst = 0.0;
  for (double lat_deg : {-90.0, -60.0, -10.0, 0.0, 35.0, 80.0, 90.0}) {
    double gammay, gammaz;
    ng.Gravity(lat_deg, kGnssOrbitHeight_m, gammay, gammaz);
    const Vec3 g = earth::gravity_n(lat_deg * navmc::units::kDeg_rad, kGnssOrbitHeight_m);
    worst = std::max({worst, std::abs(g.x() - gammay), std::abs(g.z() + gammaz)});
  }
  print_max("gravity_n vs NormalGravity at 20,200 km", worst, "m/s^2");
  EXPECT_LT(worst, kGravityClaimTol_mps2);
}

TEST(GravityN, SomiglianaValuesAtEquatorAndPole) {
  // On the ellipsoid gravity is normal to it: |g| = gamma_e at the equator, gamma_p at the pole.
  const Vec3 g_eq = earth::gravity_n(0.0, 0.0);
  const Vec3 g_pole = earth::gravity_n(kPi / 2, 0.0);
  EXPECT_NEAR(g_eq.z(), wgs84::kGammaEquator_mps2, kSomiglianaTol_mps2);
  EXPECT_NEAR(g_pole.z(), wgs84::kGammaPole_mps2, kSomiglianaTol_mps2);
  EXPECT_NEAR(g_eq.x(), 0.0, kGravityClaimTol_mps2);
  EXPECT_NEAR(g_pole.x(), 0.0, kGravityClaimTol_mps2);
}

TEST(GravityN, NorthComponentZeroOnEllipsoidAndGrowsWithHeight) {
  // GIVEN 45 deg north, where sin 2L = 1
  const double lat = 45.0 * navmc::units::kDeg_rad;
  // THEN g_N = 0 on the ellipsoid and ~ -8e-9 * h sin 2L [m/s^2] above it (header)
  EXPECT_NEAR(earth::gravity_n(lat, 0.0).x(), 0.0, kGravityClaimTol_mps2);
  const double gN_10km = earth::gravity_n(lat, 10e3).x();
  EXPECT_LT(gN_10km, 0.0);
  EXPECT_NEAR(gN_10km, -8e-9 * 10e3, 0.2 * 8e-9 * 10e3);
  // And the sin/cos overload is the same function.
  const Vec3 a = earth::gravity_n(lat, 1234.5);
  const Vec3 b = earth::gravity_n(std::sin(lat), std::cos(lat), 1234.5);
  EXPECT_EQ(a, b);
}

// ---------------------------------------------------------------------------------------
// Radii of curvature

TEST(Radii, TextbookValuesAtEquatorAndPole) {
  const earth::Radii eq = earth::radii(0.0);
  EXPECT_NEAR(eq.meridian, wgs84::kA_m * (1.0 - wgs84::kE2), kRadiusTol_m);
  EXPECT_NEAR(eq.transverse, wgs84::kA_m, kRadiusTol_m);
  const double polar = wgs84::kA_m / std::sqrt(1.0 - wgs84::kE2);  // = a^2 / b
  for (double lat : {kPi / 2, -kPi / 2}) {
    const earth::Radii pole = earth::radii(lat);
    EXPECT_NEAR(pole.meridian, polar, kRadiusTol_m);
    EXPECT_NEAR(pole.transverse, polar, kRadiusTol_m);
  }
  EXPECT_NEAR(polar, wgs84::kA_m * wgs84::kA_m / wgs84::kB_m, kRadiusTol_m);
}

TEST(Radii, MatchGeographicLibEllipsoid) {
  const GeographicLib::Ellipsoid& ell = GeographicLib::Ellipsoid::WGS84();
  double worst = 0.0;
  for (const Point& p : test_points(false)) {
    const earth::Radii r = earth::radii(p.lat_deg * navmc::units::kDeg_rad);
    const earth::Radii rs = earth::radii_from_sin(std::sin(p.lat_deg * navmc::units::kDeg_rad));
    const double eN = std::abs(r.meridian - ell.MeridionalCurvatureRadius(p.lat_deg));
    const double eE = std::abs(r.transverse - ell.TransverseCurvatureRadius(p.lat_deg));
    EXPECT_LT(eN, kRadiusTol_m) << p.lat_deg;
    EXPECT_LT(eE, kRadiusTol_m) << p.lat_deg;
    EXPECT_EQ(r.meridian, rs.meridian);
    EXPECT_EQ(r.transverse, rs.transverse);
    worst = std::max({worst, eN, eE});
  }
  print_max("radii vs GeographicLib::Ellipsoid", worst, "m");
}

TEST(Radii, MatchNumericalDerivativeOfGeocentricPosition) {
  // |dr/dlat| = R_N + h and |dr/dlon| = (R_E + h) cos(lat), with r from GeographicLib.
  const double d_rad = 1e-5, d_deg = d_rad / navmc::units::kDeg_rad;
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-89.0, 89.0), lon(-180.0, 180.0), h(-500.0, 30e3);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double la = lat(rng), lo = lon(rng), hh = h(rng);
    auto pos = [&](double la_deg, double lo_deg) {
      Vec3 r;
      geocentric().Forward(la_deg, lo_deg, hh, r.x(), r.y(), r.z());
      return r;
    };
    const double dN = (pos(la + d_deg, lo) - pos(la - d_deg, lo)).norm() / (2.0 * d_rad);
    const double dE = (pos(la, lo + d_deg) - pos(la, lo - d_deg)).norm() / (2.0 * d_rad);
    const earth::Radii r = earth::radii(la * navmc::units::kDeg_rad);
    const double eN = std::abs(dN - (r.meridian + hh));
    const double eE = std::abs(dE - (r.transverse + hh) * std::cos(la * navmc::units::kDeg_rad));
    EXPECT_LT(eN, kRadiusNumDiffTol_m) << la;
    EXPECT_LT(eE, kRadiusNumDiffTol_m) << la;
    worst = std::max({worst, eN, eE});
  }
  print_max("radii vs numerical derivative of Forward", worst, "m");
}

// ---------------------------------------------------------------------------------------
// Earth rate and transport rate

TEST(OmegaIeN, IsEarthAxisResolvedInNed) {
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-kPi / 2, kPi / 2), lon(-kPi, kPi);
  const Vec3 omega_ie_e(0.0, 0.0, wgs84::kOmegaIE_rps);
  for (int i = 0; i < 200; ++i) {
    const double L = lat(rng), l = lon(rng);
    const Vec3 w = earth::omega_ie_n(L);
    const Vec3 ref(wgs84::kOmegaIE_rps * std::cos(L), 0.0, -wgs84::kOmegaIE_rps * std::sin(L));
    EXPECT_LT((w - ref).norm(), kRateRelTol * wgs84::kOmegaIE_rps);
    EXPECT_LT((w - earth::ned_from_ecef_vector(omega_ie_e, L, l)).norm(),
              kRateRelTol * wgs84::kOmegaIE_rps);
  }
  // Northern hemisphere: the Earth's rotation points north and up (negative down).
  const Vec3 w45 = earth::omega_ie_n(45.0 * navmc::units::kDeg_rad);
  EXPECT_GT(w45.x(), 0.0);
  EXPECT_LT(w45.z(), 0.0);
}

TEST(OmegaEnN, MatchesDefinitionForNorthEastAndDownVelocity) {
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-85.0 * navmc::units::kDeg_rad, 85.0 * navmc::units::kDeg_rad), h(-500.0, 30e3),
      speed(-300.0, 300.0);
  for (int i = 0; i < 200; ++i) {
    const Lla p{lat(rng), 0.3, h(rng)};
    const double v = speed(rng);
    const double RN = meridian_radius(p.lat) + p.h, RE = transverse_radius(p.lat) + p.h;
    const double scale = kRateRelTol * std::abs(v) / RN;
    // GIVEN northward motion THEN rotation about -east: [0, -v/(R_N+h), 0]
    EXPECT_LT((earth::omega_en_n(p, Vec3(v, 0, 0)) - Vec3(0.0, -v / RN, 0.0)).norm(), scale);
    // GIVEN eastward motion THEN [v/(R_E+h), 0, -v tan L/(R_E+h)]
    EXPECT_LT((earth::omega_en_n(p, Vec3(0, v, 0)) - Vec3(v / RE, 0.0, -v * std::tan(p.lat) / RE))
                  .norm(),
              scale * (1.0 + std::abs(std::tan(p.lat))));
    // GIVEN vertical motion THEN no transport rate
    EXPECT_EQ(earth::omega_en_n(p, Vec3(0, 0, v)), Vec3::Zero());
  }
}

TEST(OmegaEnN, RotatesNedFrameLikeAMovingPoint) {
  // GIVEN a point moving at v_n over the ellipsoid: Ldot = v_N/(R_N+h),
  //   lon_dot = v_E/((R_E+h) cos L), hdot = -v_D (textbook radii)
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-80.0 * navmc::units::kDeg_rad, 80.0 * navmc::units::kDeg_rad), lon(-kPi, kPi),
      h(-500.0, 30e3), vel(-300.0, 300.0);
  for (int i = 0; i < 100; ++i) {
    const Lla p0{lat(rng), lon(rng), h(rng)};
    const Vec3 v(vel(rng), vel(rng), vel(rng));
    const double RN = meridian_radius(p0.lat) + p0.h, RE = transverse_radius(p0.lat) + p0.h;
    auto C_at = [&](double t) {
      return earth::C_n_e(p0.lat + v.x() / RN * t, p0.lon + v.y() / (RE * std::cos(p0.lat)) * t);
    };
    const Mat3 C0 = C_at(0.0);
    const Mat3 Cdot = C0 * skew(earth::omega_en_n(p0, v));
    const double w = earth::omega_en_n(p0, v).norm();
    // WHEN stepped by dt  THEN C_n_e(dt) = C_n_e(0) (I + [omega_en_n x] dt) + O(dt^2):
    // the residual falls ~100x when dt falls 10x (a wrong rate would leave O(dt), 10x)
    auto residual = [&](double dt) { return (C_at(dt) - (C0 + Cdot * dt)).norm(); };
    const double r1 = residual(1.0), r01 = residual(0.1);
    EXPECT_GT(r1 / r01, 50.0) << "residuals " << r1 << ", " << r01;
    EXPECT_LT(r1, 10.0 * w * w * 1.0 + 1e-15) << "second order in (omega dt)";
    // AND the central difference matches C_n_e [omega_en_n x] to relative O((omega dt)^2)
    const Mat3 central = (C_at(1.0) - C_at(-1.0)) / 2.0;
    EXPECT_LT((central - Cdot).norm(), 1e-6 * w);
  }
}

// ---------------------------------------------------------------------------------------
// NED frame

TEST(CNE, OrthonormalWithNorthEastDownColumns) {
  for (const Point& p : test_points(false)) {
    const double L = p.lat_deg * navmc::units::kDeg_rad, l = p.lon_deg * navmc::units::kDeg_rad;
    const Mat3 C = earth::C_n_e(L, l);
    EXPECT_LT((C.transpose() * C - Mat3::Identity()).norm(), kUnitVecTol);
    EXPECT_NEAR(C.determinant(), 1.0, kUnitVecTol);
    // Down is minus the geodetic normal, east is along z_ecef x r (eastward rotation).
    const Vec3 normal(std::cos(L) * std::cos(l), std::cos(L) * std::sin(l), std::sin(L));
    EXPECT_LT((C.col(2) + normal).norm(), kUnitVecTol);
    EXPECT_LT((C.col(1) - Vec3(-std::sin(l), std::cos(l), 0.0)).norm(), kUnitVecTol);
    EXPECT_LT((C.col(0) - C.col(1).cross(C.col(2))).norm(), kUnitVecTol);
    // Agreement with GeographicLib's ENU -> ECEF rotation M (row-major).
    std::vector<double> M(9);
    double X, Y, Z;
    geocentric().Forward(p.lat_deg, p.lon_deg, p.h_m, X, Y, Z, M);
    const Vec3 east(M[0], M[3], M[6]), north(M[1], M[4], M[7]), up(M[2], M[5], M[8]);
    EXPECT_LT((C.col(0) - north).norm(), kUnitVecTol);
    EXPECT_LT((C.col(1) - east).norm(), kUnitVecTol);
    EXPECT_LT((C.col(2) + up).norm(), kUnitVecTol);
  }
  // At lat 0, lon 0: north = +z_ecef, east = +y_ecef, down = -x_ecef.
  const Mat3 C00 = earth::C_n_e(0.0, 0.0);
  EXPECT_GT(C00.col(0).z(), 0.0);
  EXPECT_EQ(C00.col(0), Vec3::UnitZ());
  EXPECT_EQ(C00.col(1), Vec3::UnitY());
  EXPECT_EQ(C00.col(2), -Vec3::UnitX());
  EXPECT_EQ(earth::C_e_n(0.3, 1.1), earth::C_n_e(0.3, 1.1).transpose());
}

TEST(CNE, DownIsNormalToTheEllipsoid) {
  // The outward normal of x^2/a^2 + y^2/a^2 + z^2/b^2 = 1 is (x/a^2, y/a^2, z/b^2).
  for (const Point& p : test_points(false)) {
    const Lla on{p.lat_deg * navmc::units::kDeg_rad, p.lon_deg * navmc::units::kDeg_rad, 0.0};
    const Vec3 r = earth::ecef_from_lla(on);
    const Vec3 grad = Vec3(r.x() / (wgs84::kA_m * wgs84::kA_m), r.y() / (wgs84::kA_m * wgs84::kA_m),
                           r.z() / (wgs84::kB_m * wgs84::kB_m))
                          .normalized();
    EXPECT_LT((earth::C_n_e(on.lat, on.lon).col(2) + grad).norm(), 1e-14) << p.lat_deg;
  }
}

TEST(NedVector, RoundTripThroughEcef) {
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-kPi / 2, kPi / 2), lon(-kPi, kPi), u(-1e3, 1e3);
  for (int i = 0; i < 1000; ++i) {
    const double L = lat(rng), l = lon(rng);
    const Vec3 x(u(rng), u(rng), u(rng));
    const Vec3 n = earth::ned_from_ecef_vector(x, L, l);
    EXPECT_LT((earth::ecef_from_ned_vector(n, L, l) - x).norm(), 4.0 * kUnitVecTol * x.norm());
    EXPECT_NEAR(n.norm(), x.norm(), 4.0 * kUnitVecTol * x.norm());
  }
}

TEST(NedOffset, UnitStepsAwayFromPole) {
  // GIVEN points with |lat| <= 80 deg and 1 m steps north, east and down via lla_plus_ned
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-80.0 * navmc::units::kDeg_rad, 80.0 * navmc::units::kDeg_rad), lon(-kPi, kPi),
      h(-500.0, 30e3);
  double worst = 0.0;
  for (int i = 0; i < 500; ++i) {
    const Lla p{lat(rng), lon(rng), h(rng)};
    for (int k = 0; k < 3; ++k) {
      const Vec3 step = Vec3::Unit(k);
      // WHEN the exact NED offset to the stepped point is taken
      const Vec3 got = earth::ned_offset(p, earth::lla_plus_ned(p, step));
      // THEN it is the step, up to the curvature sag d^2/(2 R) <= 5e-7 m
      const double err = (got - step).norm();
      EXPECT_LT(err, kUnitStepTol_m) << "lat " << p.lat / navmc::units::kDeg_rad << " axis " << k;
      worst = std::max(worst, err);
    }
  }
  print_max("ned_offset(lla_plus_ned(p, unit)) - unit", worst, "m");
  EXPECT_EQ(earth::ned_offset({0.4, -1.0, 100.0}, {0.4, -1.0, 100.0}), Vec3::Zero());
}

TEST(NedOffset, NearPoleEastStepFollowsTheParallel) {
  // GIVEN a point 1.1 km .. 1.1 m from the pole, and a 1 m east step (lla_plus_ned moves
  // along the parallel circle of radius rho = (R_E + h) cos L by dlon = 1 m / rho)
  for (double lat_deg : {89.99, 89.9999, -89.999}) {
    const Lla p{lat_deg * navmc::units::kDeg_rad, 0.7, 250.0};
    const double L = p.lat;
    const double rho = (transverse_radius(L) + p.h) * std::cos(L);
    const double dlon = 1.0 / rho;
    // WHEN the exact NED offset is taken
    const Vec3 got = earth::ned_offset(p, earth::lla_plus_ned(p, Vec3::UnitY()));
    // THEN it is the chord of that circle: east rho sin(dlon), and the sag
    // rho (1 - cos dlon) toward the axis, split into north (sin L) and down (cos L)
    const double sag = rho * (1.0 - std::cos(dlon));
    const Vec3 chord(sag * std::sin(L), rho * std::sin(dlon), sag * std::cos(L));
    EXPECT_LT((got - chord).norm(), kChordTol_m) << lat_deg;
  }
}

TEST(NedFromLlaDelta, MatchesCurvilinearDefinition) {
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-85.0 * navmc::units::kDeg_rad, 85.0 * navmc::units::kDeg_rad), h(-500.0, 30e3),
      d(-1e-5, 1e-5);
  for (int i = 0; i < 200; ++i) {
    const Lla p{lat(rng), 2.0, h(rng)};
    const double dlat = d(rng), dlon = d(rng), dh = 1e6 * d(rng);
    const Vec3 ref(dlat * (meridian_radius(p.lat) + p.h),
                   dlon * (transverse_radius(p.lat) + p.h) * std::cos(p.lat), -dh);
    EXPECT_LT((earth::ned_from_lla_delta(p, dlat, dlon, dh) - ref).norm(), 1e-12 * (1.0 + ref.norm()));
  }
}

TEST(NedFromLlaDelta, InverseOfLlaPlusNed) {
  // GIVEN offsets up to 100 m at |lat| <= 85 deg
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> lat(-85.0 * navmc::units::kDeg_rad, 85.0 * navmc::units::kDeg_rad), lon(-kPi, kPi),
      h(-500.0, 30e3), u(-100.0, 100.0);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Lla p{lat(rng), lon(rng), h(rng)};
    const Vec3 dp(u(rng), u(rng), u(rng));
    // WHEN applied with lla_plus_ned and read back with ned_from_lla_delta
    const Lla q = earth::lla_plus_ned(p, dp);
    const Vec3 back = earth::ned_from_lla_delta(p, q.lat - p.lat, q.lon - p.lon, q.h - p.h);
    // THEN the same offset (to the rounding of the subtracted angles)
    const double err = (back - dp).norm();
    EXPECT_LT(err, kSmallOffsetTol_m);
    worst = std::max(worst, err);
    // AND for these short offsets the curvilinear map agrees with the exact ned_offset up
    // to the sag |dp|^2 / rho, rho = (R_E + h) cos L the smallest radius of the frame's path
    const double rho = (transverse_radius(p.lat) + p.h) * std::cos(p.lat);
    EXPECT_LT((earth::ned_offset(p, q) - dp).norm(), dp.squaredNorm() / rho);
  }
  print_max("ned_from_lla_delta(lla_plus_ned(p, dp)) - dp", worst, "m");
}

}  // namespace
