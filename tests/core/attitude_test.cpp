/// @file attitude_test.cpp
/// Tests of models/core/attitude.hpp: the maps between DCMs, Hamilton quaternions, 3-2-1
/// Euler angles and rotation vectors, over random attitudes and the regimes where such
/// maps usually break (identity, tiny angles, rotations of pi, gimbal lock, +-pi wraps).
///
/// Every error is measured with metrics written here from Eigen alone (quat_angle,
/// dcm_angle), never with the library's own log, so a broken log cannot hide itself.

#include "core/attitude.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace {

using navmc::Mat3;
using navmc::Quat;
using navmc::Vec3;
namespace att = navmc::att;

constexpr double kPi = std::numbers::pi;
constexpr double kHalfPi = 0.5 * std::numbers::pi;

// Tolerances.
constexpr double kRoundTripTol_rad = 1e-12;  // required accuracy of every round trip (brief)
constexpr double kEigenAgreeTol_rad = 1e-14;  // same formula as Eigen, ~20 ulp of pi
constexpr double kSeriesTol = 4e-16;          // series vs sin/cos, entries <= 1: a few ulp
constexpr double kOrthoTol = 1e-14;           // ||C^T C - I||, ~50 ulp of 1 for |phi| <= 10 pi
constexpr double kSkewRelTol = 4e-16;         // a few ulp of |v||w|: same products, same sums
constexpr double kSignCaseTol = 1e-15;        // cos(pi/2) = 6e-17 enters the known cases
constexpr double kTinyRelTol = 1e-14;         // relative precision kept for angles << 1
constexpr double kEulerAngleTol_rad = 1e-12;  // Euler angles recovered with |pitch| <= 89 deg

// Fixed, arbitrary seeds (not tuned: any seed must pass). One stream per test.
constexpr std::uint64_t kSeedRandomAttitudes = 20240601;
constexpr std::uint64_t kSeedEdgeAxes = 7;
constexpr std::uint64_t kSeedProperties = 42;
constexpr int kNumRandomAttitudes = 10'000;

// ---------------------------------------------------------------------------------------
// Independent metrics and constructions (Eigen only).

/// Rotation angle [rad] between two unit quaternions, in [0, pi], sign-insensitive.
double quat_angle(const Quat& a, const Quat& b) {
  const Quat d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

/// Rotation angle [rad] between two DCMs: the angle of A^T B from its skew part and trace
/// (atan2 form: accurate for small and large angles alike).
double dcm_angle(const Mat3& A, const Mat3& B) {
  const Mat3 M = A.transpose() * B;
  const Vec3 s(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
  return std::atan2(0.5 * s.norm(), 0.5 * (M.trace() - 1.0));
}

/// C_b_n = Rz(yaw) Ry(pitch) Rx(roll) from Eigen's elementary rotations.
Quat eigen_quat_from_euler(double roll, double pitch, double yaw) {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

/// Rotation vector from Eigen's own log (angle in [0, pi]).
Vec3 eigen_rotvec(const Quat& q) {
  const Eigen::AngleAxisd aa(q);
  return aa.angle() * aa.axis();
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

/// Uniform random unit vector (z uniform in [-1, 1], azimuth uniform).
Vec3 random_axis(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> z_dist(-1.0, 1.0);
  std::uniform_real_distribution<double> az_dist(-kPi, kPi);
  const double z = z_dist(rng), az = az_dist(rng);
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(rho * std::cos(az), rho * std::sin(az), z);
}

/// Uniform random rotation (Shoemake 1992, "Uniform random rotations").
Quat random_quat(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(2.0 * kPi * u2), a * std::cos(2.0 * kPi * u2),
              b * std::sin(2.0 * kPi * u3), b * std::cos(2.0 * kPi * u3));
}

// ---------------------------------------------------------------------------------------
// The round-trip harness: every map applied to every case, the worst error kept per map.

struct Case {
  std::string label;
  Quat q;                                ///< the attitude, built with Eigen
  std::optional<Vec3> rotvec;            ///< [rad] the rotation vector it was built from
  std::optional<att::Euler321> euler;    ///< [rad] the Euler angles it was built from
};

Case from_rotvec(std::string label, double angle, const Vec3& axis) {
  const Vec3 u = axis.normalized();
  return {std::move(label), Quat(Eigen::AngleAxisd(angle, u)), angle * u, std::nullopt};
}

Case from_euler(std::string label, double roll, double pitch, double yaw) {
  return {std::move(label), eigen_quat_from_euler(roll, pitch, yaw), std::nullopt,
          att::Euler321{roll, pitch, yaw}};
}

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

enum Map {
  kQuatDcmQuat,
  kDcmEulerDcm,            // DCM from the quaternion (Eigen)
  kQuatEulerQuat,
  kEulerDcmEulerDcm,       // DCM from dcm_from_euler, for cases built from Euler angles
  kQuatRotvecQuat,
  kDcmRotvecDcm,
  kRotvecQuatRotvec,       // vector difference, |phi| < pi only
  kEulerQuatVsEulerDcm,
  kNumMaps
};

constexpr std::array<const char*, kNumMaps> kMapNames = {
    "quat->dcm->quat",          "dcm->euler->dcm",        "quat->euler->quat",
    "euler-dcm->euler->dcm",
    "quat->rotvec->quat",       "dcm->rotvec->dcm",       "rotvec->quat->rotvec",
    "euler->quat vs euler->dcm"};

class RoundTripReport {
 public:
  void add(Map m, double err, const Case& c) {
    Worst& w = worst_[m];
    ++w.count;
    if (!(err <= w.err)) {  // also catches NaN
      w.err = err;
      w.label = c.label;
    }
  }

  void run(const Case& c) {
    const Quat q = c.q.normalized();
    const Mat3 C = q.toRotationMatrix();
    add(kQuatDcmQuat, quat_angle(q, att::quat_from_dcm(att::dcm_from_quat(q))), c);
    add(kDcmEulerDcm, dcm_angle(C, att::dcm_from_euler(att::euler_from_dcm(C))), c);
    add(kQuatEulerQuat, quat_angle(q, att::quat_from_euler(att::euler_from_quat(q))), c);
    add(kQuatRotvecQuat, quat_angle(q, att::quat_from_rotvec(att::rotvec_from_quat(q))), c);
    add(kDcmRotvecDcm, dcm_angle(C, att::dcm_from_rotvec(att::rotvec_from_dcm(C))), c);
    const Vec3 phi = c.rotvec ? *c.rotvec : eigen_rotvec(q);
    if (phi.norm() < kPi) {  // away from the +-pi ambiguity of the log
      add(kRotvecQuatRotvec, (att::rotvec_from_quat(att::quat_from_rotvec(phi)) - phi).norm(), c);
    }
    const att::Euler321 e = c.euler ? *c.euler : att::euler_from_dcm(C);
    const Mat3 C_e = att::dcm_from_euler(e);
    add(kEulerQuatVsEulerDcm, dcm_angle(att::dcm_from_quat(att::quat_from_euler(e)), C_e), c);
    if (c.euler) {
      add(kEulerDcmEulerDcm, dcm_angle(C_e, att::dcm_from_euler(att::euler_from_dcm(C_e))), c);
    }
  }

  /// One EXPECT per map (with the worst case named), and one line per map on stdout.
  void expect_all_below(double tol, const char* regime) const {
    for (int m = 0; m < kNumMaps; ++m) {
      const Worst& w = worst_[m];
      if (w.count == 0) continue;
      std::printf("[ max err  ] %-14s %-26s %.3e rad over %d cases (worst: %s)\n", regime,
                  kMapNames[m], w.err, w.count, w.label.c_str());
      EXPECT_LT(w.err, tol) << regime << ": " << kMapNames[m] << " worst case " << w.label;
    }
  }

  int count(Map m) const { return worst_[m].count; }

 private:
  struct Worst {
    double err = 0.0;
    int count = 0;
    std::string label;
  };
  std::array<Worst, kNumMaps> worst_{};
};

const std::array<Vec3, 8> kAxisAligned = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(),
                                          -Vec3::UnitX(), -Vec3::UnitY(), -Vec3::UnitZ(),
                                          Vec3(1, 1, 0), Vec3(1, -1, 1)};

// ---------------------------------------------------------------------------------------
// Round trips per regime.

TEST(AttitudeRoundTrip, Random) {
  // GIVEN 10^4 attitudes drawn uniformly on SO(3) (fixed seed)
  std::mt19937_64 rng(kSeedRandomAttitudes);
  RoundTripReport report;
  // WHEN every map and its inverse is applied to each
  for (int i = 0; i < kNumRandomAttitudes; ++i) {
    report.run({"random #" + std::to_string(i), random_quat(rng), std::nullopt, std::nullopt});
  }
  // THEN every round trip returns the same attitude to 1e-12 rad
  report.expect_all_below(kRoundTripTol_rad, "Random");
  EXPECT_EQ(report.count(kQuatDcmQuat), kNumRandomAttitudes);
}

TEST(AttitudeRoundTrip, Identity) {
  RoundTripReport report;
  report.run(from_rotvec("identity", 0.0, Vec3::UnitX()));
  report.run(from_euler("identity (euler)", 0.0, 0.0, 0.0));
  report.expect_all_below(kRoundTripTol_rad, "Identity");
  // The identity must come back exactly, not just within tolerance.
  EXPECT_EQ(att::rotvec_from_quat(Quat::Identity()), Vec3::Zero());
  EXPECT_EQ(att::rotvec_from_dcm(Mat3::Identity()), Vec3::Zero());
  EXPECT_EQ(att::dcm_from_rotvec(Vec3::Zero()), Mat3::Identity());
  EXPECT_EQ(att::quat_from_rotvec(Vec3::Zero()).coeffs(), Quat::Identity().coeffs());
}

TEST(AttitudeRoundTrip, NearZero) {
  // GIVEN angles from 1e-15 rad up to 1e-5 rad, around kSmallAngle_rad (the log switches
  // to its series at |q.vec| = kSmall/2) and around 0.1 rad (the exp series switch)
  const double k = att::kSmallAngle_rad;
  const std::vector<double> angles = {1e-15, 1e-14, 1e-13, 1e-12, 1e-11, 1e-10, 1e-9, 1e-8,
                                      1e-7,  1e-6,  1e-5,  3e-5,  0.5 * k, k * (1 - 1e-9), k,
                                      k * (1 + 1e-9), 2 * k, 1e-3, 0.1 * (1 - 1e-9), 0.1,
                                      0.1 * (1 + 1e-9)};
  std::mt19937_64 rng(kSeedEdgeAxes);
  RoundTripReport report;
  for (double a : angles) {
    for (const Vec3& axis : kAxisAligned) report.run(from_rotvec(fmt("angle %.3g", a), a, axis));
    for (int i = 0; i < 8; ++i) {
      report.run(from_rotvec(fmt("angle %.3g random axis", a), a, random_axis(rng)));
    }
  }
  // THEN all round trips hold to 1e-12 rad
  report.expect_all_below(kRoundTripTol_rad, "NearZero");
}

TEST(AttitudeRoundTrip, NearPi) {
  // GIVEN rotations of exactly pi and of pi - 1e-9 ... pi - 1e-3, about axis-aligned and
  // random axes (where the log must not lose the axis and Shepperd must pick a pivot)
  const std::vector<double> angles = {kPi,        kPi - 1e-9, kPi - 1e-8, kPi - 1e-7,
                                      kPi - 1e-6, kPi - 1e-5, kPi - 1e-4, kPi - 1e-3};
  std::mt19937_64 rng(kSeedEdgeAxes);
  RoundTripReport report;
  for (double a : angles) {
    for (const Vec3& axis : kAxisAligned) {
      report.run(from_rotvec(fmt("pi - %.1e about (%g,..)", kPi - a, axis.x()), a, axis));
    }
    for (int i = 0; i < 16; ++i) {
      report.run(from_rotvec(fmt("pi - %.1e random axis", kPi - a), a, random_axis(rng)));
    }
  }
  // THEN all round trips hold to 1e-12 rad
  report.expect_all_below(kRoundTripTol_rad, "NearPi");
}

TEST(AttitudeRoundTrip, GimbalLock) {
  // GIVEN pitch exactly +-pi/2 with roll and yaw anywhere (including +-pi and 0)
  std::mt19937_64 rng(kSeedEdgeAxes);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  RoundTripReport report;
  for (double pitch : {kHalfPi, -kHalfPi}) {
    for (double roll : {0.0, 0.3, -2.0, kPi, -kPi}) {
      for (double yaw : {0.0, 1.1, -0.7, kPi, -kPi}) {
        report.run(from_euler(fmt("r %.3g p %.17g y %.3g", roll, pitch, yaw), roll, pitch, yaw));
      }
    }
    for (int i = 0; i < 50; ++i) {
      const double roll = ang(rng), yaw = ang(rng);
      report.run(from_euler(fmt("r %.3g p %.17g y %.3g", roll, pitch, yaw), roll, pitch, yaw));
    }
  }
  // THEN all round trips hold to 1e-12 rad (roll and yaw are not separable there, but
  // the attitude is)
  report.expect_all_below(kRoundTripTol_rad, "GimbalLock");
}

// Regression: euler_from_dcm once took yaw and roll from entries of size cos(pitch) and lost
// ~6e-16/cos(pitch) rad for DCMs with absolute rounding (any DCM from a quaternion or an
// integrator): 6e-12 rad at pi/2 - 1e-4, 8e-6 at pi/2 - 1e-10, 6e-4 at pi/2 - 1e-12; and its
// gimbal branch (roll := 0 below cos(pitch) = 1e-12) cost ~2 cos(pitch), 1.8e-12 rad at
// pi/2 - 9e-13. Both regimes are sampled here.
TEST(AttitudeRoundTrip, NearGimbalLock) {
  // GIVEN pitch = +-(pi/2 - d), d = 1e-16 ... 1e-3, on both sides of euler_from_dcm's switch
  // to its gimbal-lock branch (cos(pitch) below ~1e-15; formerly 1e-12), roll and yaw random
  std::mt19937_64 rng(kSeedEdgeAxes);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  RoundTripReport report;
  for (double d : {1e-16, 6e-16, 1e-15, 2e-15, 1e-14, 5e-13, 9e-13, 1e-12, 2e-12, 1e-11, 1e-10,
                   1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3}) {
    for (double sign : {1.0, -1.0}) {
      const double pitch = sign * (kHalfPi - d);
      for (int i = 0; i < 20; ++i) {
        const double roll = ang(rng), yaw = ang(rng);
        report.run(from_euler(fmt("pitch = %+g*(pi/2 - %.1g), roll %.3f", sign, d, roll),
                              roll, pitch, yaw));
      }
    }
  }
  // THEN all round trips hold to 1e-12 rad, whichever way the DCM was made (from
  // dcm_from_euler, whose small entries carry relative precision, or from a quaternion,
  // whose entries carry absolute precision ~1e-16 as any integrated attitude does)
  report.expect_all_below(kRoundTripTol_rad, "NearGimbalLock");
}

TEST(AttitudeRoundTrip, YawRollAtPi) {
  // GIVEN yaw and/or roll exactly +-pi (the atan2 branch cut) at assorted pitches
  RoundTripReport report;
  for (double pitch : {0.0, 0.4, -1.2, 1e-9}) {
    for (double roll : {kPi, -kPi, 0.0, 1.0}) {
      for (double yaw : {kPi, -kPi, 0.0, -2.5}) {
        report.run(from_euler(fmt("r %.17g p %.3g y %.17g", roll, pitch, yaw), roll, pitch, yaw));
      }
    }
  }
  report.expect_all_below(kRoundTripTol_rad, "YawRollAtPi");
}

// ---------------------------------------------------------------------------------------
// exp / log against Eigen's AngleAxis.

std::vector<Vec3> generic_rotvecs(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> angle(0.01, kPi - 0.01);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.push_back(angle(rng) * random_axis(rng));
  return out;
}

TEST(RotvecExpLog, QuatMatchesEigenAngleAxis) {
  std::mt19937_64 rng(kSeedProperties);
  double worst = 0.0;
  for (const Vec3& phi : generic_rotvecs(rng, 1000)) {
    const Quat ref(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
    const Quat q = att::quat_from_rotvec(phi);
    // Same sign convention as Eigen (w = cos(|phi|/2) > 0 here), so compare coefficients.
    worst = std::max(worst, (q.coeffs() - ref.coeffs()).norm());
  }
  EXPECT_LT(worst, kEigenAgreeTol_rad);
}

TEST(RotvecExpLog, DcmMatchesEigenAngleAxis) {
  std::mt19937_64 rng(kSeedProperties);
  double worst = 0.0;
  for (const Vec3& phi : generic_rotvecs(rng, 1000)) {
    const Mat3 ref = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    worst = std::max(worst, (att::dcm_from_rotvec(phi) - ref).norm());
  }
  EXPECT_LT(worst, kEigenAgreeTol_rad);
}

TEST(RotvecExpLog, LogMatchesEigenAngleAxis) {
  std::mt19937_64 rng(kSeedProperties);
  double worst_q = 0.0, worst_c = 0.0;
  for (const Vec3& phi : generic_rotvecs(rng, 1000)) {
    const Quat q(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
    const Vec3 ref = eigen_rotvec(q);
    worst_q = std::max(worst_q, (att::rotvec_from_quat(q) - ref).norm());
    worst_c = std::max(worst_c, (att::rotvec_from_dcm(q.toRotationMatrix()) - ref).norm());
  }
  EXPECT_LT(worst_q, kEigenAgreeTol_rad);
  EXPECT_LT(worst_c, kEigenAgreeTol_rad);
}

TEST(RotvecExpLog, AroundSeriesSwitchMatchesEigenAngleAxis) {
  // GIVEN angles on both sides of the exp series / closed-form switches (kSmallAngle_rad,
  // and the longer exp series used below ~0.1 rad)
  std::mt19937_64 rng(kSeedProperties);
  const double k = att::kSmallAngle_rad;
  double worst_q = 0.0, worst_c = 0.0;
  for (double a : {1e-8, 0.5 * k, k * (1 - 1e-12), k, k * (1 + 1e-12), 1e-3, 0.01, 0.05,
                   0.1 * (1 - 1e-12), 0.1, 0.1 * (1 + 1e-12), 0.15, 0.3}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 u = random_axis(rng);
      const Eigen::AngleAxisd ref(a, u);
      // WHEN exponentiated  THEN Eigen's sin/cos result, coefficient by coefficient
      worst_q = std::max(worst_q, (att::quat_from_rotvec(a * u).coeffs() - Quat(ref).coeffs())
                                      .cwiseAbs().maxCoeff());
      worst_c = std::max(worst_c, (att::dcm_from_rotvec(a * u) - ref.toRotationMatrix())
                                      .cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_q, kSeriesTol);
  EXPECT_LT(worst_c, kSeriesTol);
}

TEST(RotvecExpLog, LogIgnoresQuaternionSignAndStaysInZeroToPi) {
  std::mt19937_64 rng(kSeedProperties);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng);
    const Quat minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    const Vec3 phi = att::rotvec_from_quat(q);
    EXPECT_LT((phi - att::rotvec_from_quat(minus_q)).norm(), kEigenAgreeTol_rad);
    EXPECT_LE(phi.norm(), kPi);
    EXPECT_GE(att::quat_from_dcm(q.toRotationMatrix()).w(), 0.0);
  }
}

TEST(RotvecExpLog, NearZeroKeepsRelativePrecision) {
  // GIVEN tiny rotation vectors (below the series switch)
  std::mt19937_64 rng(kSeedProperties);
  for (double a : {1e-100, 1e-15, 1e-10, 1e-6, 4e-5}) {
    const Vec3 phi = a * random_axis(rng);
    // WHEN exponentiated and logged back
    const Vec3 via_q = att::rotvec_from_quat(att::quat_from_rotvec(phi));
    const Vec3 via_c = att::rotvec_from_dcm(att::dcm_from_rotvec(phi));
    // THEN the vector is recovered to relative, not just absolute, precision
    EXPECT_LT((via_q - phi).norm(), kTinyRelTol * a) << "angle " << a;
    EXPECT_LT((via_c - phi).norm(), kTinyRelTol * a) << "angle " << a;
    const Quat ref(Eigen::AngleAxisd(a, phi / a));  // vec = sin(a/2) * axis
    EXPECT_LT((att::quat_from_rotvec(phi).vec() - ref.vec()).norm(), kTinyRelTol * a) << "angle " << a;
  }
}

TEST(RotvecExpLog, DcmIsOrthonormalWithUnitDeterminant) {
  // Any rotation vector, including |phi| > pi and tiny ones, maps to a proper rotation.
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> log_angle(-16.0, std::log10(10.0 * kPi));
  double worst_ortho = 0.0, worst_det = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 phi = std::pow(10.0, log_angle(rng)) * random_axis(rng);
    const Mat3 C = att::dcm_from_rotvec(phi);
    worst_ortho = std::max(worst_ortho, (C.transpose() * C - Mat3::Identity()).norm());
    worst_det = std::max(worst_det, std::abs(C.determinant() - 1.0));
  }
  EXPECT_LT(worst_ortho, kOrthoTol);
  EXPECT_LT(worst_det, kOrthoTol);
}

TEST(Skew, MatchesCrossProduct) {
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 v(u(rng), u(rng), u(rng)), w(u(rng), u(rng), u(rng));
    const Mat3 S = att::skew(v);
    EXPECT_LE((S * w - v.cross(w)).norm(), kSkewRelTol * v.norm() * w.norm());
    EXPECT_EQ(S + S.transpose(), Mat3::Zero());
  }
  // Sign on one known case: [x] * y = z.
  EXPECT_EQ(att::skew(Vec3::UnitX()) * Vec3::UnitY(), Vec3::UnitZ());
}

TEST(Orthonormalize, ReducesOrthogonalityErrorByOrdersOfMagnitude) {
  // GIVEN rotations perturbed by a random matrix of size eps (integration drift)
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double eps : {1e-4, 1e-6, 1e-8}) {
    for (int i = 0; i < 100; ++i) {
      const Mat3 C0 = random_quat(rng).toRotationMatrix();
      Mat3 P;
      for (int k = 0; k < 9; ++k) P(k / 3, k % 3) = u(rng);
      const Mat3 C = C0 + eps * P;
      const double before = (C.transpose() * C - Mat3::Identity()).norm();
      // WHEN orthonormalized once, and then once more
      const Mat3 C1 = att::orthonormalize(C);
      const Mat3 C2 = att::orthonormalize(C1);
      const double after1 = (C1.transpose() * C1 - Mat3::Identity()).norm();
      const double after2 = (C2.transpose() * C2 - Mat3::Identity()).norm();
      // THEN one step is quadratic (error ~ before^2, i.e. a factor ~eps smaller), a second
      // reaches rounding, and the attitude stays within O(eps) of the original
      EXPECT_LT(after1, 10.0 * before * before + 1e-15) << "eps " << eps;
      EXPECT_LT(after1, 1e-3 * before) << "eps " << eps;
      EXPECT_LT(after2, 1e-14) << "eps " << eps;
      EXPECT_GT(C1.determinant(), 0.0);
      EXPECT_LT(dcm_angle(C0, C2), 10.0 * eps);
    }
  }
}

TEST(AngleBetween, MatchesIndependentMetric) {
  std::mt19937_64 rng(kSeedProperties);
  for (int i = 0; i < 1000; ++i) {
    const Quat a = random_quat(rng), b = random_quat(rng);
    EXPECT_NEAR(att::angle_between(a, b), quat_angle(a, b), kEigenAgreeTol_rad);
    // Sign-insensitive, and zero for the same attitude.
    const Quat minus_b(-b.w(), -b.x(), -b.y(), -b.z());
    EXPECT_NEAR(att::angle_between(a, minus_b), quat_angle(a, b), kEigenAgreeTol_rad);
    EXPECT_LT(att::angle_between(a, a), kEigenAgreeTol_rad);
  }
  // A known value: 90 degrees about z.
  EXPECT_NEAR(att::angle_between(Quat::Identity(), Quat(Eigen::AngleAxisd(kHalfPi, Vec3::UnitZ()))),
              kHalfPi, kEigenAgreeTol_rad);
}

// ---------------------------------------------------------------------------------------
// Euler angle conventions.

TEST(EulerSign, YawPlus90MapsBodyXToEast) {
  const att::Euler321 e{0.0, 0.0, kHalfPi};
  const Vec3 east(0.0, 1.0, 0.0);
  EXPECT_LT((att::dcm_from_euler(e) * Vec3::UnitX() - east).norm(), kSignCaseTol);
  EXPECT_LT((att::quat_from_euler(e) * Vec3::UnitX() - east).norm(), kSignCaseTol);
  EXPECT_NEAR(att::euler_from_dcm(att::dcm_from_euler(e)).yaw, kHalfPi, kSignCaseTol);
}

TEST(EulerSign, PitchPlus90MapsBodyXToUp) {
  const att::Euler321 e{0.0, kHalfPi, 0.0};
  const Vec3 up(0.0, 0.0, -1.0);  // NED: up is -down
  EXPECT_LT((att::dcm_from_euler(e) * Vec3::UnitX() - up).norm(), kSignCaseTol);
  EXPECT_LT((att::quat_from_euler(e) * Vec3::UnitX() - up).norm(), kSignCaseTol);
  EXPECT_NEAR(att::euler_from_dcm(att::dcm_from_euler(e)).pitch, kHalfPi, kSignCaseTol);
}

TEST(EulerSign, RollPlus90MapsBodyYToDown) {
  const att::Euler321 e{kHalfPi, 0.0, 0.0};
  const Vec3 down(0.0, 0.0, 1.0);
  EXPECT_LT((att::dcm_from_euler(e) * Vec3::UnitY() - down).norm(), kSignCaseTol);
  EXPECT_LT((att::quat_from_euler(e) * Vec3::UnitY() - down).norm(), kSignCaseTol);
  EXPECT_NEAR(att::euler_from_dcm(att::dcm_from_euler(e)).roll, kHalfPi, kSignCaseTol);
}

TEST(EulerSign, MatchesEigenElementaryRotations) {
  // C_b_n = Rz(yaw) Ry(pitch) Rx(roll) with Eigen's (active) elementary rotations.
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> ang(-kPi, kPi), pit(-kHalfPi, kHalfPi);
  for (int i = 0; i < 1000; ++i) {
    const att::Euler321 e{ang(rng), pit(rng), ang(rng)};
    const Quat ref = eigen_quat_from_euler(e.roll, e.pitch, e.yaw);
    EXPECT_LT(dcm_angle(att::dcm_from_euler(e), ref.toRotationMatrix()), kEigenAgreeTol_rad);
    EXPECT_LT(quat_angle(att::quat_from_euler(e), ref), kEigenAgreeTol_rad);
    EXPECT_GE(att::quat_from_euler(e).w(), 0.0);
  }
}

TEST(EulerFromDcm, RecoversAnglesAwayFromGimbalLock) {
  // GIVEN Euler angles with |pitch| <= 89 deg (roll, yaw uniquely defined)
  std::mt19937_64 rng(kSeedProperties);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  std::uniform_real_distribution<double> pit(-89.0 * kPi / 180.0, 89.0 * kPi / 180.0);
  for (int i = 0; i < 1000; ++i) {
    const att::Euler321 e{ang(rng), pit(rng), ang(rng)};
    // WHEN extracted from the DCM and from the quaternion
    for (const att::Euler321& got :
         {att::euler_from_dcm(att::dcm_from_euler(e)), att::euler_from_quat(att::quat_from_euler(e))}) {
      // THEN the same angles come back (roll, yaw modulo 2 pi) and lie in range
      EXPECT_NEAR(wrap_pi(got.roll - e.roll), 0.0, kEulerAngleTol_rad);
      EXPECT_NEAR(got.pitch, e.pitch, kEulerAngleTol_rad);
      EXPECT_NEAR(wrap_pi(got.yaw - e.yaw), 0.0, kEulerAngleTol_rad);
      EXPECT_LE(std::abs(got.roll), kPi);
      EXPECT_LE(std::abs(got.yaw), kPi);
    }
  }
}

TEST(EulerFromDcm, GimbalLockAssignsVerticalRotationToYaw) {
  // GIVEN pitch exactly +-90 deg: C = Rz(yaw -+ roll) Ry(+-90)
  for (double roll : {0.3, -1.0, 2.5}) {
    for (double yaw : {0.2, -2.0, 3.0}) {
      for (double sign : {1.0, -1.0}) {
        const att::Euler321 e{roll, sign * kHalfPi, yaw};
        // WHEN extracted
        const att::Euler321 got = att::euler_from_dcm(att::dcm_from_euler(e));
        // THEN roll is zero, pitch is +-90 deg and yaw carries yaw -+ roll
        EXPECT_EQ(got.roll, 0.0);
        EXPECT_NEAR(got.pitch, sign * kHalfPi, kSignCaseTol);
        EXPECT_NEAR(wrap_pi(got.yaw - (yaw - sign * roll)), 0.0, kSignCaseTol);
        EXPECT_LE(std::abs(got.pitch), kHalfPi);
      }
    }
  }
}

}  // namespace
