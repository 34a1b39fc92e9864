/// @file kinematic_trajectory_test.cpp
/// Tests of models/aircraft/kinematic_trajectory.hpp: the sampled truth is self-consistent
/// (velocity, acceleration and body rate are the derivatives of position, velocity and
/// attitude), smooth across leg boundaries, coordinated (no lateral specific force), the
/// legs do what they say (turn headings, weave, wing rock, targets, 2 g), the presets have the
/// shape the paper, the closure test and the transfer-alignment studies need, and every
/// infeasible spec is rejected with the field that causes it.
///
/// Reference quantities are formed here from the earth model and Eigen only (specific
/// force, bank, load factor, rotation vectors), not from the generator's internals.

#include "aircraft/kinematic_trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "earth/earth.hpp"
#include "core/units.hpp"

namespace {

using navmc::ConfigError;
using navmc::kTicksPerSecond;
using navmc::Quat;
using navmc::Ticks;
using navmc::Vec3;
using navmc::aircraft::alignment_s_turns;
using navmc::aircraft::alignment_straight;
using navmc::aircraft::alignment_wing_rock;
using navmc::aircraft::closure_2g;
using navmc::aircraft::HeadingManeuver;
using navmc::units::kDeg_rad;
using navmc::aircraft::KinematicTrajectory;
using navmc::aircraft::KinematicTrajectoryConfig;
using navmc::aircraft::Leg;
using navmc::aircraft::paper_weave_north;
using navmc::aircraft::TruthSample;
namespace earth = navmc::earth;

constexpr double kPi = std::numbers::pi;
constexpr Ticks kMs = kTicksPerSecond / 1000;

// Tolerances, each with the reason for its size.
// RK4 at 10 ms vs 1 ms over 100 s: the requirement of the brief.
constexpr double kPosIntegrationTol_m = 1e-6;
// Central difference of positions over +-1 ms: truncation dt^2/6 |da/dt| <= 2e-6 m/s
// (|da/dt| <= ~11 m/s^3 in the roll-ins), rounding of lat/lon (ulp ~1e-16..4e-16 rad
// * 6.4e6 m / 2 ms) ~ 1e-6.
constexpr double kVelocityDiffTol_mps = 1e-5;
// Central difference of velocities over +-1 ms: truncation dt^2/6 |d2a/dt2| with
// |d2a/dt2| <= ~15 m/s^4 (V psi''' in closure_2g's 3 s roll-ins) -> 2.5e-6; rounding
// 1e-16 * 240 / 2e-3 ~ 1e-11.
constexpr double kAccelDiffTol_mps2 = 1e-5;
// log(q_k^-1 q_k+1)/dt vs the mean of the end rates over 1 ms: trapezoid error
// dt^2/12 |omega''| (<= ~3 rad/s^3 in 3 s roll-ins) plus coning dt^2/12 |omega x omega'|.
constexpr double kBodyRateDiffTol_rps = 1e-6;
// Lateral specific force: zero by construction; rounding of ~20 m/s^2 through a rotation.
constexpr double kLateralForceTol_mps2 = 1e-11;
// Heading at the end of a turn or a weave cycle: closed-form profiles, rounding only.
constexpr double kHeadingTol_rad = 1e-9;
// Load factor of closure_2g's turns (brief: 2 g within 1 %).
constexpr double kLoadFactorRelTol = 0.01;

// ---------------------------------------------------------------------------------------
// Independent helpers.

/// A measured figure for RecordProperty (shows in --gtest_output=xml).
std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

double heading_of(const Vec3& v_n) { return std::atan2(v_n.y(), v_n.x()); }
double gamma_of(const Vec3& v_n) { return std::asin(-v_n.z() / v_n.norm()); }

/// Specific force in NED from the sample (Groves eq. 5.54 rearranged).
Vec3 specific_force_n(const TruthSample& s) {
  const earth::Lla& p = s.pva.pos;
  const Vec3& v = s.pva.v_eb_n;
  return s.a_eb_n + (2.0 * earth::omega_ie_n(p.lat) + earth::omega_en_n(p, v)).cross(v) -
         earth::gravity_n(p.lat, p.h);
}

/// The wings-level right-wing and "down" axes perpendicular to the velocity.
void wings_level_axes(const Vec3& v_n, Vec3& y0, Vec3& z0) {
  const Vec3 u = v_n.normalized();
  y0 = Vec3::UnitZ().cross(u).normalized();
  z0 = u.cross(y0);
}

/// Aerodynamic bank: the rotation of the body y axis about the velocity from wings-level.
double bank_of(const TruthSample& s) {
  Vec3 y0, z0;
  wings_level_axes(s.pva.v_eb_n, y0, z0);
  const Vec3 y_b = s.pva.q_b_n.toRotationMatrix().col(1);
  return std::atan2(y_b.dot(z0), y_b.dot(y0));
}

/// Normal load factor |f_perp| / |g_n|.
double load_factor_of(const TruthSample& s) {
  const Vec3 f = specific_force_n(s);
  const Vec3 u = s.pva.v_eb_n.normalized();
  return (f - f.dot(u) * u).norm() / earth::gravity_n(s.pva.pos.lat, s.pva.pos.h).norm();
}

/// Rotation vector of a unit quaternion (Eigen's angle-axis, angle folded into [0, pi]).
Vec3 rotvec(const Quat& q) {
  const Quat qq = q.w() < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  const Eigen::AngleAxisd aa(qq);
  return aa.angle() * aa.axis();
}

const TruthSample& at(const std::vector<TruthSample>& s, Ticks t, Ticks period) {
  return s.at(static_cast<std::size_t>(t / period));
}

KinematicTrajectoryConfig single_leg(const Leg& leg, double lat_deg = 45.0, double speed_mps = 200.0) {
  KinematicTrajectoryConfig c;
  c.start.pos = earth::Lla{lat_deg * kDeg_rad, 7.0 * kDeg_rad, 1000.0};
  c.start.heading_rad = 10.0 * kDeg_rad;
  c.start.speed_mps = speed_mps;
  c.legs = {Leg{.duration_s = 5.0}, leg, Leg{.duration_s = 5.0}};
  return c;
}

struct Preset {
  const char* name;
  KinematicTrajectoryConfig (*make)();
};
// The presets that manoeuvre (alignment_straight has no body rate to check: it is tested on
// its own below).
const Preset kPresets[] = {{"closure_2g", closure_2g},
                           {"paper_weave_north", paper_weave_north},
                           {"alignment_wing_rock", alignment_wing_rock},
                           {"alignment_s_turns", alignment_s_turns}};

// ---------------------------------------------------------------------------------------
// Self-consistency: each output is the derivative of another.

TEST(KinematicTrajectory, PositionIntegrationConvergesToFineIntegration) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    // GIVEN the preset integrated with the default 10 ms RK4 step and with a 1 ms step
    KinematicTrajectoryConfig fine_cfg = preset.make();
    fine_cfg.integration_step_s = 1e-3;
    KinematicTrajectoryConfig coarse_cfg = preset.make();
    coarse_cfg.integration_step_s = 0.5;
    const Ticks period = 500 * kMs;
    // WHEN both are sampled every 0.5 s
    const auto nominal = KinematicTrajectory(preset.make()).sample(period);
    const auto fine = KinematicTrajectory(fine_cfg).sample(period);
    const auto coarse = KinematicTrajectory(coarse_cfg).sample(period);
    // THEN they agree to within 1e-6 m over the whole 100 s
    double max_err_m = 0.0, max_coarse_err_m = 0.0;
    for (std::size_t k = 0; k < fine.size(); ++k) {
      max_err_m = std::max(max_err_m, earth::ned_offset(fine[k].pva.pos, nominal[k].pva.pos).norm());
      max_coarse_err_m =
          std::max(max_coarse_err_m, earth::ned_offset(fine[k].pva.pos, coarse[k].pva.pos).norm());
    }
    RecordProperty(std::string(preset.name) + "_pos_integration_err_m", fmt_g(max_err_m));
    EXPECT_LT(max_err_m, kPosIntegrationTol_m);
    // AND the comparison can see integration error: a 0.5 s step is worse than the bound.
    EXPECT_GT(max_coarse_err_m, kPosIntegrationTol_m);
  }
}

TEST(KinematicTrajectory, VelocityIsDerivativeOfPosition) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    // GIVEN the preset sampled every 1 ms
    const Ticks period = kMs;
    const double dt = navmc::to_seconds(period);
    const auto s = KinematicTrajectory(preset.make()).sample(period);
    // WHEN positions are differenced over +-1 ms and mapped to NED metres at the centre
    double max_err = 0.0;
    for (std::size_t k = 1; k + 1 < s.size(); ++k) {
      const earth::Lla& a = s[k - 1].pva.pos;
      const earth::Lla& b = s[k + 1].pva.pos;
      const Vec3 v_diff =
          earth::ned_from_lla_delta(s[k].pva.pos, b.lat - a.lat, b.lon - a.lon, b.h - a.h) / (2.0 * dt);
      max_err = std::max(max_err, (v_diff - s[k].pva.v_eb_n).norm());
    }
    RecordProperty(std::string(preset.name) + "_velocity_diff_err_mps", fmt_g(max_err));
    // THEN they match the sampled velocity
    EXPECT_LT(max_err, kVelocityDiffTol_mps);
  }
}

TEST(KinematicTrajectory, AccelerationIsDerivativeOfVelocity) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    const Ticks period = kMs;
    const double dt = navmc::to_seconds(period);
    const auto s = KinematicTrajectory(preset.make()).sample(period);
    double max_err = 0.0;
    for (std::size_t k = 1; k + 1 < s.size(); ++k) {
      const Vec3 a_diff = (s[k + 1].pva.v_eb_n - s[k - 1].pva.v_eb_n) / (2.0 * dt);
      max_err = std::max(max_err, (a_diff - s[k].a_eb_n).norm());
    }
    RecordProperty(std::string(preset.name) + "_accel_diff_err_mps2", fmt_g(max_err));
    EXPECT_LT(max_err, kAccelDiffTol_mps2);
  }
}

TEST(KinematicTrajectory, BodyRateIsDerivativeOfAttitude) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    // GIVEN the preset sampled every 1 ms
    const Ticks period = kMs;
    const double dt = navmc::to_seconds(period);
    const auto s = KinematicTrajectory(preset.make()).sample(period);
    // WHEN the attitude increment over each interval is compared with the mean body rate
    double max_err = 0.0, max_rate = 0.0;
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      const Vec3 w_diff = rotvec(s[k].pva.q_b_n.conjugate() * s[k + 1].pva.q_b_n) / dt;
      const Vec3 w_mid = 0.5 * (s[k].omega_nb_b + s[k + 1].omega_nb_b);
      max_err = std::max(max_err, (w_diff - w_mid).norm());
      max_rate = std::max(max_rate, w_mid.norm());
    }
    RecordProperty(std::string(preset.name) + "_body_rate_diff_err_rps", fmt_g(max_err));
    // THEN they agree (and the flight really rotates, so the check is not vacuous)
    EXPECT_LT(max_err, kBodyRateDiffTol_rps);
    EXPECT_GT(max_rate, 0.1);
  }
}

// ---------------------------------------------------------------------------------------
// Smoothness across leg and ramp boundaries.

// a_eb_n is C^1 when each increment equals the mean of its neighbours up to half a third
// difference, dt^2/2 |jump of d2a/dt2| (<= 2 x 15 m/s^4 -> 1.5e-5 m/s^2 at 1 ms), where a step
// of size J would leave J.
constexpr double kAccelKinkTol_mps2 = 3e-5;
// omega_nb_b is continuous with a bounded (piecewise continuous) derivative when no increment
// exceeds twice the larger of its neighbours plus rounding, where a step would stand alone.
constexpr double kRateJumpFactor = 2.0;
constexpr double kRateRounding_rps = 1e-12;

/// [m/s^2] the largest |increment - mean of its neighbours| of a_eb_n over the increments
/// k = k0 .. k1 - 1 (each needs k - 1 and k + 2), clamped to the samples.
double accel_kink_mps2(const std::vector<TruthSample>& s, std::size_t k0 = 1,
                       std::size_t k1 = std::numeric_limits<std::size_t>::max()) {
  double max_resid = 0.0;
  for (std::size_t k = std::max<std::size_t>(k0, 1); k < k1 && k + 2 < s.size(); ++k) {
    const Vec3 d0 = s[k].a_eb_n - s[k - 1].a_eb_n;
    const Vec3 d1 = s[k + 1].a_eb_n - s[k].a_eb_n;
    const Vec3 d2 = s[k + 2].a_eb_n - s[k + 1].a_eb_n;
    max_resid = std::max(max_resid, (d1 - 0.5 * (d0 + d2)).norm());
  }
  return max_resid;
}

/// [-] the largest ratio of an omega_nb_b increment to the larger of its neighbours, over the
/// same increments as accel_kink_mps2.
double rate_jump_ratio(const std::vector<TruthSample>& s, std::size_t k0 = 1,
                       std::size_t k1 = std::numeric_limits<std::size_t>::max()) {
  double worst_ratio = 0.0;
  for (std::size_t k = std::max<std::size_t>(k0, 1); k < k1 && k + 2 < s.size(); ++k) {
    const double d0 = (s[k].omega_nb_b - s[k - 1].omega_nb_b).norm();
    const double d1 = (s[k + 1].omega_nb_b - s[k].omega_nb_b).norm();
    const double d2 = (s[k + 2].omega_nb_b - s[k + 1].omega_nb_b).norm();
    worst_ratio = std::max(worst_ratio, d1 / (std::max(d0, d2) + kRateRounding_rps));
  }
  return worst_ratio;
}

TEST(KinematicTrajectory, AccelerationAndBodyRateHaveNoJumps) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    // GIVEN the preset sampled every 1 ms (leg boundaries fall on samples)
    const Ticks period = kMs;
    const auto s = KinematicTrajectory(preset.make()).sample(period);
    // THEN a_eb_n is C^1
    const double max_resid = accel_kink_mps2(s);
    RecordProperty(std::string(preset.name) + "_accel_kink_mps2", fmt_g(max_resid));
    EXPECT_LT(max_resid, kAccelKinkTol_mps2);
    // AND omega_nb_b is continuous with a bounded (piecewise continuous) derivative
    const double worst_ratio = rate_jump_ratio(s);
    RecordProperty(std::string(preset.name) + "_rate_jump_ratio", fmt_g(worst_ratio));
    EXPECT_LT(worst_ratio, kRateJumpFactor);
  }
}

TEST(KinematicTrajectory, WingRockLegIsSmoothAcrossItsBoundaries) {
  for (double bank_deg : {25.0, -25.0}) {
    SCOPED_TRACE(bank_deg);
    // GIVEN a 2-cycle wing rock of +-25 deg, 8 s period, between two holds, sampled every 1 ms
    const Leg rock{.duration_s = 16.0, .heading = HeadingManeuver::wing_rock,
                   .wing_rock_bank_rad = bank_deg * kDeg_rad, .wing_rock_period_s = 8.0};
    const KinematicTrajectory traj(single_leg(rock));
    const auto s = traj.sample(kMs);
    for (std::size_t leg : {1u, 2u}) {
      // WHEN the smoothness metrics are taken over +-50 ms about the leg's start and end
      const auto k_b = static_cast<std::size_t>(traj.leg_starts()[leg] / kMs);
      const double kink = accel_kink_mps2(s, k_b - 50, k_b + 50);
      const double ratio = rate_jump_ratio(s, k_b - 50, k_b + 50);
      RecordProperty("wing_rock_boundary_accel_kink_mps2", fmt_g(kink));
      // THEN a_eb_n is C^1 and omega_nb_b continuous there (psi is C^3 at the boundary)
      EXPECT_LT(kink, kAccelKinkTol_mps2) << "boundary " << leg;
      EXPECT_LT(ratio, kRateJumpFactor) << "boundary " << leg;
      // AND the boundary is flown wings level with no roll rate (Earth terms only)
      EXPECT_LT(s[k_b].omega_nb_b.norm(), 1e-6) << "boundary " << leg;
      EXPECT_LT(std::abs(bank_of(s[k_b])), 3e-3) << "boundary " << leg;  // the Coriolis share
    }
    // AND over the whole flight
    EXPECT_LT(accel_kink_mps2(s), kAccelKinkTol_mps2);
    EXPECT_LT(rate_jump_ratio(s), kRateJumpFactor);
  }
}

TEST(KinematicTrajectory, InjectedJumpsAreDetectedBySmoothnessMetrics) {
  // GIVEN closure_2g at 1 ms with small steps added to a_eb_n and omega_nb_b at the start
  // of the first turn (leg 2)
  const auto traj = KinematicTrajectory(closure_2g());
  auto s = traj.sample(kMs);
  const std::size_t k0 = static_cast<std::size_t>(traj.leg_starts()[2] / kMs);
  for (std::size_t k = k0; k < s.size(); ++k) {
    s[k].a_eb_n.x() += 1e-4;
    s[k].omega_nb_b.y() += 1e-5;
  }
  // THEN the metrics of AccelerationAndBodyRateHaveNoJumps see them (so that test can fail)
  const auto incr = [&s](std::size_t k, bool accel) {
    return accel ? Vec3(s[k + 1].a_eb_n - s[k].a_eb_n) : Vec3(s[k + 1].omega_nb_b - s[k].omega_nb_b);
  };
  const std::size_t k = k0 - 1;  // the increment that carries the step
  EXPECT_GT((incr(k, true) - 0.5 * (incr(k - 1, true) + incr(k + 1, true))).norm(), 3e-5);
  EXPECT_GT(incr(k, false).norm() / (std::max(incr(k - 1, false).norm(), incr(k + 1, false).norm()) + 1e-12),
            2.0);
}

// ---------------------------------------------------------------------------------------
// Coordination and the bank from the turn rate.

TEST(KinematicTrajectory, CoordinatedFlightHasNoLateralSpecificForce) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    const auto s = KinematicTrajectory(preset.make()).sample(10 * kMs);
    double max_lateral = 0.0, max_up = -1e9;
    for (const TruthSample& x : s) {
      const Vec3 f_b = x.pva.q_b_n.conjugate() * specific_force_n(x);
      max_lateral = std::max(max_lateral, std::abs(f_b.y()));
      max_up = std::max(max_up, f_b.z());  // lift along -z: f_b.z < 0 always
    }
    RecordProperty(std::string(preset.name) + "_max_lateral_f_mps2", fmt_g(max_lateral));
    EXPECT_LT(max_lateral, kLateralForceTol_mps2);
    EXPECT_LT(max_up, 0.0);
  }
}

TEST(KinematicTrajectory, BodyXIsVelocityPitchedUpByAlphaInSymmetryPlane) {
  for (const Preset& preset : kPresets) {
    SCOPED_TRACE(preset.name);
    const KinematicTrajectoryConfig cfg = preset.make();
    const auto s = KinematicTrajectory(cfg).sample(100 * kMs);
    // THEN body x is the velocity turned by +alpha about body y (nose up, zero sideslip)
    double max_err = 0.0;
    for (const TruthSample& x : s) {
      const navmc::Mat3 C_b_n = x.pva.q_b_n.toRotationMatrix();
      const Vec3 u = x.pva.v_eb_n.normalized();
      const Vec3 expected_x = std::cos(cfg.alpha_rad) * u + std::sin(cfg.alpha_rad) * C_b_n.col(1).cross(u);
      max_err = std::max(max_err, (C_b_n.col(0) - expected_x).norm());
      max_err = std::max(max_err, std::abs(C_b_n.col(1).dot(u)));  // y_b perpendicular to v
    }
    EXPECT_LT(max_err, 1e-14);  // orthonormal-matrix rounding
    // AND at the start (level, wings level, heading north) pitch = gamma + alpha = alpha
    const Vec3 x_b = s.front().pva.q_b_n * Vec3::UnitX();
    EXPECT_NEAR(std::asin(-x_b.z()), cfg.alpha_rad, 1e-5);  // Coriolis tilts f by < 1e-5 rad
  }
}

TEST(KinematicTrajectory, SteadyLevelTurnAtEquatorBanksForLateralAndVerticalForce) {
  // GIVEN a level turn at 0.05 rad/s, 200 m/s, starting on the equator
  constexpr double kRate_rps = 0.05;
  constexpr double kV_mps = 200.0;
  const Leg turn{.duration_s = 70.0, .heading = HeadingManeuver::turn, .heading_change_rad = kPi,
                 .turn_rate_rps = kRate_rps, .ramp_s = 3.0};
  const KinematicTrajectory traj(single_leg(turn, 0.0, kV_mps));
  const auto s = traj.sample(10 * kMs);
  // WHEN sampled in the steady part of the turn
  const Ticks t_mid = traj.leg_starts()[1] + 30 * kTicksPerSecond;
  const TruthSample& x = at(s, t_mid, 10 * kMs);
  // THEN all earth terms are vertical there and tan(bank) = V psi_dot / (effective g)
  const Vec3 vertical_n = x.a_eb_n - kV_mps * kRate_rps * Vec3::UnitZ().cross(x.pva.v_eb_n.normalized());
  EXPECT_LT(vertical_n.norm(), 1e-9);  // level and steady: a = V psi_dot y0 exactly
  // (up to the horizontal Coriolis/transport part, which grows as the turn drifts off the
  // equator: its share of |f| bounds the bank difference)
  const Vec3 f_n = specific_force_n(x);
  const double f_down = f_n.z();
  const double expected = std::atan(kV_mps * kRate_rps / -f_down);
  const Vec3 earth_terms = f_n - x.a_eb_n + earth::gravity_n(x.pva.pos.lat, x.pva.pos.h);
  const double horizontal_share = earth_terms.head<2>().norm() / f_n.norm();
  EXPECT_LT(horizontal_share, 1e-5);
  EXPECT_NEAR(bank_of(x), expected, horizontal_share + 1e-12);
  // AND the classical tan(phi) = V psi_dot / g holds to what the Coriolis terms explain
  const double g = earth::gravity_n(x.pva.pos.lat, x.pva.pos.h).norm();
  const double classical = std::atan(kV_mps * kRate_rps / g);
  const double explained = std::abs(-f_down - g) / g + horizontal_share;
  EXPECT_NEAR(bank_of(x), classical, explained);
  EXPECT_GT(std::abs(bank_of(x) - classical), 1e-5);  // and they are visible
}

TEST(KinematicTrajectory, SteadyLevelTurnBankMatchesTurnRateAt45N) {
  // GIVEN right and left level turns at 0.05 rad/s, 200 m/s, at 45 N
  for (double dir : {1.0, -1.0}) {
    SCOPED_TRACE(dir);
    constexpr double kRate_rps = 0.05;
    constexpr double kV_mps = 200.0;
    const Leg turn{.duration_s = 70.0, .heading = HeadingManeuver::turn,
                   .heading_change_rad = dir * kPi, .turn_rate_rps = kRate_rps, .ramp_s = 3.0};
    const KinematicTrajectory traj(single_leg(turn, 45.0, kV_mps));
    const auto s = traj.sample(10 * kMs);
    const TruthSample& x = at(s, traj.leg_starts()[1] + 30 * kTicksPerSecond, 10 * kMs);
    // THEN bank = atan(V psi_dot / g) to within the Coriolis/transport terms' share
    const double g = earth::gravity_n(x.pva.pos.lat, x.pva.pos.h).norm();
    const earth::Lla& p = x.pva.pos;
    const Vec3& v = x.pva.v_eb_n;
    const double coriolis = (2.0 * earth::omega_ie_n(p.lat) + earth::omega_en_n(p, v)).cross(v).norm();
    const double classical = dir * std::atan(kV_mps * kRate_rps / g);
    EXPECT_NEAR(bank_of(x), classical, coriolis / g);
    EXPECT_NEAR(bank_of(x), classical, 3e-3);  // the brief's "loose" figure, ~2e-3 here
  }
}

TEST(KinematicTrajectory, BankSpecifiedTurnRealizesThatBank) {
  // GIVEN a 30 deg bank left turn at 150 m/s whose length follows from the bank
  Leg turn{.heading = HeadingManeuver::turn, .heading_change_rad = -kPi / 2,
           .bank_rad = 30.0 * kDeg_rad, .ramp_s = 2.0};
  const KinematicTrajectory auto_length(single_leg(turn, 45.0, 150.0));
  // THEN the turn's length is T = |dpsi| / (g tan(bank) / V) + ramp, g at the entry point
  KinematicTrajectoryConfig to_entry = single_leg(turn, 45.0, 150.0);
  to_entry.legs.resize(1);  // the 5 s hold before the turn
  const earth::Lla entry = KinematicTrajectory(to_entry).sample(5 * kTicksPerSecond).back().pva.pos;
  const double g = earth::gravity_n(entry.lat, entry.h).norm();
  const double turn_s = (kPi / 2) / (g * std::tan(30.0 * kDeg_rad) / 150.0) + 2.0;
  EXPECT_NEAR(navmc::to_seconds(auto_length.leg_starts()[2] - auto_length.leg_starts()[1]), turn_s,
              1e-9);  // closed form, rounded up to the next ns
  // AND mid-turn (here with a 45 s leg) the realized bank is -30 deg up to the Coriolis share
  turn.duration_s = 45.0;
  const KinematicTrajectory traj(single_leg(turn, 45.0, 150.0));
  const auto s = traj.sample(10 * kMs);
  const TruthSample& x = at(s, traj.leg_starts()[1] + 5 * kTicksPerSecond, 10 * kMs);
  EXPECT_NEAR(bank_of(x), -30.0 * kDeg_rad, 3e-3);
}

// ---------------------------------------------------------------------------------------
// Legs do what they say.

TEST(KinematicTrajectory, TurnEndsOnStartPlusHeadingChange) {
  for (double dpsi : {0.7, -2.5, 4.0}) {
    SCOPED_TRACE(dpsi);
    // GIVEN a turn leg whose duration follows from rate and ramp (duration_s = 0)
    const Leg turn{.heading = HeadingManeuver::turn, .heading_change_rad = dpsi,
                   .turn_rate_rps = 0.1, .ramp_s = 2.0};
    const KinematicTrajectory traj(single_leg(turn));
    // THEN it lasts |dpsi| / rate + ramp
    const Ticks len = traj.leg_starts()[2] - traj.leg_starts()[1];
    EXPECT_NEAR(navmc::to_seconds(len), std::abs(dpsi) / 0.1 + 2.0, 1e-9);
    // AND the heading at its end is the start heading plus the change
    const auto s = traj.sample(traj.duration());  // first and last sample only
    const double expected = 10.0 * kDeg_rad + dpsi;
    EXPECT_NEAR(wrap_pi(heading_of(s.back().pva.v_eb_n) - expected), 0.0, kHeadingTol_rad);
  }
}

TEST(KinematicTrajectory, TurnWithLongerDurationHoldsFinalHeading) {
  const Leg turn{.duration_s = 20.0, .heading = HeadingManeuver::turn, .heading_change_rad = 1.0,
                 .turn_rate_rps = 0.1, .ramp_s = 2.0};
  const KinematicTrajectory traj(single_leg(turn));
  const auto s = traj.sample(100 * kMs);
  const Ticks t0 = traj.leg_starts()[1];
  for (double after_s : {12.0, 15.0, 20.0}) {
    const TruthSample& x = at(s, t0 + static_cast<Ticks>(after_s * 1e9), 100 * kMs);
    EXPECT_NEAR(wrap_pi(heading_of(x.pva.v_eb_n) - (10.0 * kDeg_rad + 1.0)), 0.0, kHeadingTol_rad);
    EXPECT_LT(x.omega_nb_b.norm(), 1e-6);  // wings level again (Earth terms only)
  }
}

TEST(KinematicTrajectory, WeaveReturnsToBaseHeadingEachCycleAndSwingsBothWays) {
  // GIVEN a 3-cycle weave of +-15 deg, 20 s period (right first)
  constexpr double kA_rad = 15.0 * kDeg_rad;
  const Leg weave{.duration_s = 60.0, .heading = HeadingManeuver::weave,
                  .weave_amplitude_rad = kA_rad, .weave_period_s = 20.0};
  const KinematicTrajectory traj(single_leg(weave));
  const Ticks period = 10 * kMs;
  const auto s = traj.sample(period);
  const Ticks t0 = traj.leg_starts()[1];
  const double base = 10.0 * kDeg_rad;
  // THEN every cycle ends on the base heading
  for (int cycle = 0; cycle <= 3; ++cycle) {
    const TruthSample& x = at(s, t0 + cycle * 20 * kTicksPerSecond, period);
    EXPECT_NEAR(wrap_pi(heading_of(x.pva.v_eb_n) - base), 0.0, kHeadingTol_rad) << "cycle " << cycle;
  }
  // AND it deviates right first then left, by exactly the amplitude (sampling: psi_dot = 0 at
  // the peaks, so a 5 ms offset costs psi_ddot dt^2 / 2 < 1e-6 rad)
  double max_dev = -1.0, min_dev = 1.0;
  Ticks t_max = 0, t_min = 0;
  for (const TruthSample& x : s) {
    if (x.t < t0 || x.t > t0 + 20 * kTicksPerSecond) continue;
    const double dev = wrap_pi(heading_of(x.pva.v_eb_n) - base);
    if (dev > max_dev) max_dev = dev, t_max = x.t;
    if (dev < min_dev) min_dev = dev, t_min = x.t;
  }
  EXPECT_NEAR(max_dev, kA_rad, 1e-6);
  EXPECT_NEAR(min_dev, -kA_rad, 1e-6);
  EXPECT_LT(t_max, t_min);
}

// Realized bank against the leg's wing_rock_bank_rad: the Coriolis and transport share of the
// specific force (|2 omega_ie x v + omega_en x v| / g <= 3e-3 at 200 m/s), as for turns.
constexpr double kWingRockBankTol_rad = 3e-3;

/// [rad/s] Omega = g tan(B) / V at the entry of leg 1 of single_leg(leg) (g from the earth model
/// at the position the first 5 s hold reaches).
double wing_rock_omega_rps(const Leg& leg, double speed_mps) {
  KinematicTrajectoryConfig to_entry = single_leg(leg);
  to_entry.legs.resize(1);
  const earth::Lla entry = KinematicTrajectory(to_entry).sample(5 * kTicksPerSecond).back().pva.pos;
  return earth::gravity_n(entry.lat, entry.h).norm() * std::tan(leg.wing_rock_bank_rad) / speed_mps;
}

TEST(KinematicTrajectory, WingRockRealizesItsPeakBankAndReturnsToBaseHeadingEachCycle) {
  for (double bank_deg : {20.0, -35.0}) {
    SCOPED_TRACE(bank_deg);
    // GIVEN a 3-cycle wing rock of peak bank B, 8 s period (B > 0 right first, < 0 left first)
    const double B = bank_deg * kDeg_rad, T = 8.0;
    const Leg rock{.duration_s = 3 * T, .heading = HeadingManeuver::wing_rock,
                   .wing_rock_bank_rad = B, .wing_rock_period_s = T};
    const KinematicTrajectory traj(single_leg(rock));
    const Ticks period = 10 * kMs;
    const auto s = traj.sample(period);
    const Ticks t0 = traj.leg_starts()[1];
    const double base = 10.0 * kDeg_rad;
    const double omega = wing_rock_omega_rps(rock, 200.0);
    const double w0 = 2.0 * kPi / T, k = 3.0 * std::sqrt(3.0) / 4.0;
    for (int cycle = 0; cycle < 3; ++cycle) {
      const Ticks c0 = t0 + static_cast<Ticks>(cycle * T * 1e9), c1 = c0 + static_cast<Ticks>(T * 1e9);
      // THEN the cycle ends on the base heading
      EXPECT_NEAR(wrap_pi(heading_of(at(s, c1, period).pva.v_eb_n) - base), 0.0, kHeadingTol_rad) << cycle;
      // AND the sampled attitude banks to +B then -B (in the order of B's sign), within the
      // Coriolis share (the peaks are at x = 2 pi/3 and 4 pi/3, where the bank rate is 0: a 5 ms
      // sampling offset costs < 1e-5 rad)
      double max_bank = -1.0, min_bank = 1.0, max_dev = -1.0, min_dev = 1.0, sum_dev = 0.0;
      Ticks t_max = 0, t_min = 0;
      int n = 0;
      for (const TruthSample& x : s) {
        if (x.t < c0 || x.t > c1) continue;
        const double mu = bank_of(x);
        if (mu > max_bank) max_bank = mu, t_max = x.t;
        if (mu < min_bank) min_bank = mu, t_min = x.t;
        const double dev = wrap_pi(heading_of(x.pva.v_eb_n) - base);
        max_dev = std::max(max_dev, dev);
        min_dev = std::min(min_dev, dev);
        if (x.t < c1) sum_dev += dev, ++n;  // one full period of samples
      }
      RecordProperty("wing_rock_peak_bank_err_rad", fmt_g(std::max(std::abs(max_bank - std::abs(B)),
                                                                   std::abs(-min_bank - std::abs(B)))));
      EXPECT_NEAR(max_bank, std::abs(B), kWingRockBankTol_rad) << cycle;
      EXPECT_NEAR(min_bank, -std::abs(B), kWingRockBankTol_rad) << cycle;
      EXPECT_EQ(t_max < t_min, B > 0.0) << cycle;
      // AND the heading stays on the side of the first bank, by at most 2 Omega / (k w0) (at
      // x = pi), with the documented mean offset Omega T / (2 sqrt 3 pi) (the samples' mean is
      // the rectangle rule of a periodic function: exact to rounding)
      const double peak = 2.0 * omega / (k * w0), mean = omega * T / (2.0 * std::sqrt(3.0) * kPi);
      if (B > 0.0) {
        EXPECT_NEAR(max_dev, peak, 1e-6) << cycle;
        EXPECT_NEAR(min_dev, 0.0, kHeadingTol_rad) << cycle;
      } else {
        EXPECT_NEAR(min_dev, peak, 1e-6) << cycle;
        EXPECT_NEAR(max_dev, 0.0, kHeadingTol_rad) << cycle;
      }
      EXPECT_NEAR(sum_dev / n, mean, 1e-9) << cycle;
    }
  }
}

TEST(KinematicTrajectory, SpeedAndGammaTargetsAreReachedAndHeld) {
  // GIVEN a hold leg that climbs to 4 deg over 8 s and accelerates to 230 m/s over 6 s
  const Leg leg{.duration_s = 12.0, .gamma_rad = 4.0 * kDeg_rad, .gamma_ramp_s = 8.0,
                .speed_mps = 230.0, .speed_ramp_s = 6.0};
  const KinematicTrajectory traj(single_leg(leg));
  const Ticks period = 100 * kMs;
  const auto s = traj.sample(period);
  const Ticks t0 = traj.leg_starts()[1];
  // THEN halfway through each ramp the value is halfway (S(1/2) = 1/2)
  EXPECT_NEAR(at(s, t0 + 3 * kTicksPerSecond, period).pva.v_eb_n.norm(), 215.0, 1e-9);
  EXPECT_NEAR(gamma_of(at(s, t0 + 4 * kTicksPerSecond, period).pva.v_eb_n), 2.0 * kDeg_rad, 1e-12);
  // AND the targets hold from the end of the ramps to the end of the flight
  for (const TruthSample& x : s) {
    if (x.t >= t0 + 6 * kTicksPerSecond) {
      EXPECT_NEAR(x.pva.v_eb_n.norm(), 230.0, 1e-9);
    }
    if (x.t >= t0 + 8 * kTicksPerSecond) {
      EXPECT_NEAR(gamma_of(x.pva.v_eb_n), 4.0 * kDeg_rad, 1e-12);
    }
  }
  EXPECT_GT(s.back().pva.pos.h - s.front().pva.pos.h, 100.0);
}

// ---------------------------------------------------------------------------------------
// Presets.

TEST(KinematicTrajectory, Closure2gReachesLoadFactorTwoInBothTurns) {
  // GIVEN closure_2g
  const KinematicTrajectory traj(closure_2g());
  EXPECT_EQ(traj.duration(), 100 * kTicksPerSecond);
  const Ticks period = 10 * kMs;
  const auto s = traj.sample(period);
  // THEN in the middle of each turn (legs 2 and 3) the load factor is 2 within 1 %
  for (std::size_t leg : {2u, 3u}) {
    const Ticks mid = (traj.leg_starts()[leg] + traj.leg_starts()[leg + 1]) / 2;
    const TruthSample& x = at(s, mid / period * period, period);
    EXPECT_NEAR(load_factor_of(x), 2.0, 2.0 * kLoadFactorRelTol) << "leg " << leg;
    EXPECT_NEAR(std::abs(bank_of(x)), 60.0 * kDeg_rad, 0.01) << "leg " << leg;
    EXPECT_GT(bank_of(x) * (leg == 2 ? 1.0 : -1.0), 0.0) << "right then left";
  }
  // AND it climbs several degrees then levels off, and changes speed 200 -> 240 -> 210
  double max_gamma = 0.0, max_speed = 0.0;
  for (const TruthSample& x : s) {
    max_gamma = std::max(max_gamma, gamma_of(x.pva.v_eb_n));
    max_speed = std::max(max_speed, x.pva.v_eb_n.norm());
  }
  EXPECT_NEAR(max_gamma, 5.0 * kDeg_rad, 1e-9);
  EXPECT_NEAR(max_speed, 240.0, 1e-9);
  EXPECT_NEAR(s.front().pva.v_eb_n.norm(), 200.0, 1e-9);
  EXPECT_NEAR(s.back().pva.v_eb_n.norm(), 210.0, 1e-9);
  EXPECT_NEAR(gamma_of(s.back().pva.v_eb_n), 0.0, 1e-12);
  // AND the constructor's envelope agrees
  EXPECT_NEAR(traj.envelope().max_load_factor, 2.0, 2.0 * kLoadFactorRelTol);
  RecordProperty("closure_2g_max_load_factor", fmt_g(traj.envelope().max_load_factor));
}

TEST(KinematicTrajectory, PaperWeaveNorthClimbsWeavesAndEndsNorth) {
  const KinematicTrajectory traj(paper_weave_north());
  const Ticks period = 10 * kMs;
  const auto s = traj.sample(period);
  // THEN it lasts 100 s and starts at Seoul, 10,000 ft, heading north
  EXPECT_EQ(traj.duration(), 100 * kTicksPerSecond);
  EXPECT_NEAR(s.front().pva.pos.lat, 37.5665 * kDeg_rad, 1e-15);
  EXPECT_NEAR(s.front().pva.pos.lon, 126.9780 * kDeg_rad, 1e-15);
  EXPECT_NEAR(s.front().pva.pos.h, 3048.0, 1e-12);
  // AND it climbs gently (1-2 deg) and levels off
  double max_gamma = 0.0, min_dev = 0.0, max_dev = 0.0;
  Ticks t_min = 0, t_max = 0;
  for (const TruthSample& x : s) {
    max_gamma = std::max(max_gamma, gamma_of(x.pva.v_eb_n));
    const double dev = wrap_pi(heading_of(x.pva.v_eb_n));
    if (dev < min_dev) min_dev = dev, t_min = x.t;
    if (dev > max_dev) max_dev = dev, t_max = x.t;
  }
  EXPECT_GT(max_gamma, 1.0 * kDeg_rad);
  EXPECT_LT(max_gamma, 2.0 * kDeg_rad);
  EXPECT_NEAR(gamma_of(s.back().pva.v_eb_n), 0.0, 1e-12);
  EXPECT_GT(s.back().pva.pos.h - s.front().pva.pos.h, 300.0);
  // AND goes left then right by about 10 deg, ending north within 1 deg, having flown north
  EXPECT_NEAR(min_dev, -10.0 * kDeg_rad, 1e-3);
  EXPECT_NEAR(max_dev, 10.0 * kDeg_rad, 1e-3);
  EXPECT_LT(t_min, t_max);
  EXPECT_NEAR(wrap_pi(heading_of(s.back().pva.v_eb_n)), 0.0, 1.0 * kDeg_rad);
  const Vec3 d_n = earth::ned_offset(s.front().pva.pos, s.back().pva.pos);
  EXPECT_GT(d_n.x(), 15'000.0);
  EXPECT_LT(std::abs(d_n.y()), 0.1 * d_n.x());
}

/// The extremes of a sampled flight, from the samples (independent of the generator's scan).
struct SampledEnvelope {
  double max_bank = -1.0, min_bank = 1.0;       ///< [rad]
  double max_n = 0.0, min_n = 1e9;              ///< [-]
  double max_dev = -1.0, min_dev = 1.0;         ///< [rad] heading from north
  double max_lateral_accel = 0.0;               ///< [m/s^2] horizontal, across the track
  double max_abs_gamma = 0.0;                   ///< [rad]
  double max_speed_err = 0.0;                   ///< [m/s] |V - 200|
  double max_roll_rate = 0.0;                   ///< [rad/s] |omega_nb_b x|
};

SampledEnvelope sampled_envelope(const std::vector<TruthSample>& s) {
  SampledEnvelope e;
  for (const TruthSample& x : s) {
    const double mu = bank_of(x), n = load_factor_of(x), dev = wrap_pi(heading_of(x.pva.v_eb_n));
    e.max_bank = std::max(e.max_bank, mu);
    e.min_bank = std::min(e.min_bank, mu);
    e.max_n = std::max(e.max_n, n);
    e.min_n = std::min(e.min_n, n);
    e.max_dev = std::max(e.max_dev, dev);
    e.min_dev = std::min(e.min_dev, dev);
    const Vec3 across = Vec3::UnitZ().cross(x.pva.v_eb_n).normalized();
    e.max_lateral_accel = std::max(e.max_lateral_accel, std::abs(x.a_eb_n.dot(across)));
    e.max_abs_gamma = std::max(e.max_abs_gamma, std::abs(gamma_of(x.pva.v_eb_n)));
    e.max_speed_err = std::max(e.max_speed_err, std::abs(x.pva.v_eb_n.norm() - 200.0));
    e.max_roll_rate = std::max(e.max_roll_rate, std::abs(x.omega_nb_b.x()));
  }
  return e;
}

void print_envelope(const char* name, const KinematicTrajectory& traj, const SampledEnvelope& e,
                    const Vec3& end_offset_n) {
  std::printf("[ figures  ] %s: bank %+.2f..%+.2f deg (scan |bank| <= %.2f deg), load factor %.3f..%.3f, "
              "heading %+.2f..%+.2f deg, |lateral accel| <= %.2f m/s^2, |roll rate| <= %.1f deg/s, ends %.0f m north "
              "%+.0f m east\n",
              name, e.min_bank / kDeg_rad, e.max_bank / kDeg_rad, traj.envelope().max_abs_bank_rad / kDeg_rad,
              e.min_n, e.max_n, e.min_dev / kDeg_rad, e.max_dev / kDeg_rad, e.max_lateral_accel,
              e.max_roll_rate / kDeg_rad, end_offset_n.x(), end_offset_n.y());
}

/// The alignment presets share the paper's start and last 300 s, level at 200 m/s.
void expect_alignment_start_and_length(const KinematicTrajectory& traj, const std::vector<TruthSample>& s) {
  EXPECT_EQ(traj.duration(), 300 * kTicksPerSecond);
  EXPECT_NEAR(s.front().pva.pos.lat, 37.5665 * kDeg_rad, 1e-15);
  EXPECT_NEAR(s.front().pva.pos.lon, 126.9780 * kDeg_rad, 1e-15);
  EXPECT_NEAR(s.front().pva.pos.h, 3048.0, 1e-12);
  EXPECT_NEAR(heading_of(s.front().pva.v_eb_n), 0.0, 1e-15);
  EXPECT_NEAR(wrap_pi(heading_of(s.back().pva.v_eb_n)), 0.0, kHeadingTol_rad);  // ends north
  const SampledEnvelope e = sampled_envelope(s);
  EXPECT_LT(e.max_abs_gamma, 1e-12);   // level
  EXPECT_LT(e.max_speed_err, 1e-9);    // at 200 m/s
  EXPECT_NEAR(s.back().pva.pos.h, 3048.0, 1e-6);
}

TEST(KinematicTrajectory, AlignmentStraightHasNoHorizontalAcceleration) {
  // GIVEN the straight alignment preset
  const KinematicTrajectory traj(alignment_straight());
  const auto s = traj.sample(10 * kMs);
  expect_alignment_start_and_length(traj, s);
  const SampledEnvelope e = sampled_envelope(s);
  print_envelope("alignment_straight", traj, e, earth::ned_offset(s.front().pva.pos, s.back().pva.pos));
  // THEN it never turns: north throughout, no horizontal acceleration, wings level up to the
  // bank that balances the Coriolis side force (2 omega_ie V sin L / g ~ 1.8e-3 rad)
  EXPECT_LT(std::max(e.max_dev, -e.min_dev), kHeadingTol_rad);
  EXPECT_LT(e.max_lateral_accel, 1e-12);
  EXPECT_LT(std::max(e.max_bank, -e.min_bank), kWingRockBankTol_rad);
  EXPECT_NEAR(e.max_n, 1.0, 3e-3);
  EXPECT_NEAR(e.min_n, 1.0, 3e-3);
  RecordProperty("alignment_straight_max_abs_bank_deg", fmt_g(traj.envelope().max_abs_bank_rad / kDeg_rad));
}

TEST(KinematicTrajectory, AlignmentWingRockBanksTwentyDegreesBothWays) {
  // GIVEN the wing rock alignment preset (+-20 deg, 10 s period, 27 cycles from 10 s to 280 s)
  const KinematicTrajectory traj(alignment_wing_rock());
  const auto s = traj.sample(10 * kMs);
  expect_alignment_start_and_length(traj, s);
  const SampledEnvelope e = sampled_envelope(s);
  print_envelope("alignment_wing_rock", traj, e, earth::ned_offset(s.front().pva.pos, s.back().pva.pos));
  // THEN it banks +-20 deg (right first), within the Coriolis share
  EXPECT_NEAR(e.max_bank, 20.0 * kDeg_rad, kWingRockBankTol_rad);
  EXPECT_NEAR(e.min_bank, -20.0 * kDeg_rad, kWingRockBankTol_rad);
  // AND pulls at most 1 / cos(20 deg) = 1.064 g, with the lateral acceleration g tan(20 deg)
  EXPECT_NEAR(e.max_n, 1.0 / std::cos(20.0 * kDeg_rad), 3e-3);
  EXPECT_NEAR(e.max_lateral_accel, 9.79 * std::tan(20.0 * kDeg_rad), 0.02);  // g at 3 km, 37.6 N
  // AND the heading swings between north and 2.5 deg right, back on north every 10 s
  EXPECT_NEAR(e.min_dev, 0.0, kHeadingTol_rad);
  EXPECT_NEAR(e.max_dev, 2.50 * kDeg_rad, 0.01 * kDeg_rad);
  for (int cycle = 0; cycle <= 27; ++cycle) {
    const TruthSample& x = at(s, (10 + 10 * cycle) * kTicksPerSecond, 10 * kMs);
    EXPECT_NEAR(wrap_pi(heading_of(x.pva.v_eb_n)), 0.0, kHeadingTol_rad) << "cycle " << cycle;
  }
  RecordProperty("alignment_wing_rock_max_abs_bank_deg", fmt_g(traj.envelope().max_abs_bank_rad / kDeg_rad));
  RecordProperty("alignment_wing_rock_max_load_factor", fmt_g(traj.envelope().max_load_factor));
}

TEST(KinematicTrajectory, AlignmentSTurnsSwingFortyFiveDegreesEachWay) {
  // GIVEN the S-turn alignment preset (30 deg bank turns through +45, -90, +90, -90, +45 deg)
  const KinematicTrajectory traj(alignment_s_turns());
  const auto s = traj.sample(10 * kMs);
  expect_alignment_start_and_length(traj, s);
  const SampledEnvelope e = sampled_envelope(s);
  print_envelope("alignment_s_turns", traj, e, earth::ned_offset(s.front().pva.pos, s.back().pva.pos));
  // THEN the heading swings to 45 deg right and 45 deg left of north (right first)
  EXPECT_NEAR(e.max_dev, 45.0 * kDeg_rad, kHeadingTol_rad);
  EXPECT_NEAR(e.min_dev, -45.0 * kDeg_rad, kHeadingTol_rad);
  // AND the turns bank 30 deg each way at 1 / cos(30 deg) = 1.155 g
  EXPECT_NEAR(e.max_bank, 30.0 * kDeg_rad, kWingRockBankTol_rad);
  EXPECT_NEAR(e.min_bank, -30.0 * kDeg_rad, kWingRockBankTol_rad);
  EXPECT_NEAR(e.max_n, 1.0 / std::cos(30.0 * kDeg_rad), 3e-3);
  // AND each turn ends before its leg does (the leg lengths hold the new heading a while)
  const double turn_end_heading_deg[] = {45.0, -45.0, 45.0, -45.0, 0.0};
  for (std::size_t leg = 1; leg <= 5; ++leg) {
    const TruthSample& x = at(s, traj.leg_starts()[leg + 1] - kTicksPerSecond, 10 * kMs);
    EXPECT_NEAR(wrap_pi(heading_of(x.pva.v_eb_n)), turn_end_heading_deg[leg - 1] * kDeg_rad, kHeadingTol_rad)
        << "leg " << leg;
  }
  RecordProperty("alignment_s_turns_max_abs_bank_deg", fmt_g(traj.envelope().max_abs_bank_rad / kDeg_rad));
  RecordProperty("alignment_s_turns_max_load_factor", fmt_g(traj.envelope().max_load_factor));
}

// ---------------------------------------------------------------------------------------
// Infeasible specifications.

struct BadSpec {
  const char* name;
  std::function<void(KinematicTrajectoryConfig&)> mutate;
  std::string field;
  double value;  ///< the offending value, which the message must print
};

KinematicTrajectoryConfig base_spec() {
  KinematicTrajectoryConfig c;
  c.start.pos = earth::Lla{45.0 * kDeg_rad, 7.0 * kDeg_rad, 1000.0};
  c.start.speed_mps = 200.0;
  c.legs = {Leg{.duration_s = 10.0},
            Leg{.heading = HeadingManeuver::turn, .heading_change_rad = 1.0, .turn_rate_rps = 0.1,
                .ramp_s = 2.0},
            Leg{.duration_s = 40.0, .heading = HeadingManeuver::weave, .weave_amplitude_rad = 0.1,
                .weave_period_s = 20.0}};
  return c;
}

Leg wing_rock_leg(double bank_rad, double period_s, double duration_s) {
  return Leg{.duration_s = duration_s, .heading = HeadingManeuver::wing_rock,
             .wing_rock_bank_rad = bank_rad, .wing_rock_period_s = period_s};
}

TEST(KinematicTrajectory, BaseSpecForRejectionTestsIsFeasible) {
  EXPECT_NO_THROW(KinematicTrajectory{base_spec()});
  // and with the wing rock leg the rejections append, but for the field they spoil
  KinematicTrajectoryConfig c = base_spec();
  c.legs.push_back(wing_rock_leg(0.3, 10.0, 20.0));
  EXPECT_NO_THROW(KinematicTrajectory{c});
}

TEST(KinematicTrajectory, InfeasibleSpecsThrowNamingFieldAndValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BadSpec> cases = {
      {"bank beyond limit", [](auto& c) { c.legs[1].turn_rate_rps.reset(); c.legs[1].bank_rad = 85.0 * kDeg_rad; },
       "legs[1].bank_rad", 85.0 * kDeg_rad},
      {"turn rate whose bank exceeds the limit", [](auto& c) { c.legs[1].turn_rate_rps = 0.5; c.legs[1].heading_change_rad = 3.0; },
       "legs[1].turn_rate_rps", 0.5},
      {"load factor beyond limit", [](auto& c) { c.max_load_factor = 1.5; c.legs[1].turn_rate_rps.reset(); c.legs[1].bank_rad = 60.0 * kDeg_rad; },
       "legs[1].bank_rad", 60.0 * kDeg_rad},
      {"weave too violent", [](auto& c) { c.legs[2].weave_amplitude_rad = 1.2; c.legs[2].weave_period_s = 10.0; },
       "legs[2].weave_amplitude_rad", 1.2},
      {"push-over to 0 g", [](auto& c) { c.legs[0].gamma_rad = -30.0 * kDeg_rad; c.legs[0].gamma_ramp_s = 3.0; },
       "legs[0].gamma_ramp_s", 3.0},
      {"zero start speed", [](auto& c) { c.start.speed_mps = 0.0; }, "start.speed_mps", 0.0},
      {"negative leg speed", [](auto& c) { c.legs[0].speed_mps = -5.0; }, "legs[0].speed_mps", -5.0},
      {"speed below minimum", [](auto& c) { c.legs[2].speed_mps = 20.0; }, "legs[2].speed_mps", 20.0},
      {"gamma at limit", [](auto& c) { c.legs[0].gamma_rad = 60.0 * kDeg_rad; }, "legs[0].gamma_rad", 60.0 * kDeg_rad},
      {"non-finite gamma", [nan](auto& c) { c.legs[0].gamma_rad = nan; }, "legs[0].gamma_rad", nan},
      {"non-finite heading", [nan](auto& c) { c.start.heading_rad = nan; }, "start.heading_rad", nan},
      {"zero duration", [](auto& c) { c.legs[0].duration_s = 0.0; }, "legs[0].duration_s", 0.0},
      {"negative duration", [](auto& c) { c.legs[2].duration_s = -40.0; }, "legs[2].duration_s", -40.0},
      {"turn ramp too long for the rate", [](auto& c) { c.legs[1].ramp_s = 12.0; }, "legs[1].ramp_s", 12.0},
      {"turn ramp too long for the bank", [](auto& c) { c.legs[1].turn_rate_rps.reset(); c.legs[1].bank_rad = 45.0 * kDeg_rad; c.legs[1].ramp_s = 30.0; },
       "legs[1].ramp_s", 30.0},
      {"zero turn ramp", [](auto& c) { c.legs[1].ramp_s = 0.0; }, "legs[1].ramp_s", 0.0},
      {"turn longer than its duration", [](auto& c) { c.legs[1].duration_s = 11.0; }, "legs[1].duration_s", 11.0},
      {"turn with rate and bank", [](auto& c) { c.legs[1].bank_rad = 0.3; }, "legs[1].turn_rate_rps", 0.1},
      {"non-positive turn rate", [](auto& c) { c.legs[1].turn_rate_rps = -0.1; }, "legs[1].turn_rate_rps", -0.1},
      {"speed ramp longer than the leg", [](auto& c) { c.legs[0].speed_mps = 220.0; c.legs[0].speed_ramp_s = 15.0; },
       "legs[0].speed_ramp_s", 15.0},
      {"gamma ramp longer than an auto-length turn", [](auto& c) { c.legs[1].gamma_rad = 0.02; c.legs[1].gamma_ramp_s = 20.0; },
       "legs[1].gamma_ramp_s", 20.0},
      {"weave not whole periods", [](auto& c) { c.legs[2].duration_s = 50.0; }, "legs[2].duration_s", 50.0},
      {"weave period zero", [](auto& c) { c.legs[2].weave_period_s = 0.0; }, "legs[2].weave_period_s", 0.0},
      {"bank set on a hold leg", [](auto& c) { c.legs[0].bank_rad = 0.2; }, "legs[0].bank_rad", 0.2},
      {"wing rock bank at the limit", [](auto& c) { c.legs.push_back(wing_rock_leg(80.0 * kDeg_rad, 10.0, 20.0)); },
       "legs[3].wing_rock_bank_rad", 80.0 * kDeg_rad},
      {"wing rock bank zero", [](auto& c) { c.legs.push_back(wing_rock_leg(0.0, 10.0, 20.0)); },
       "legs[3].wing_rock_bank_rad", 0.0},
      {"non-finite wing rock bank", [nan](auto& c) { c.legs.push_back(wing_rock_leg(nan, 10.0, 20.0)); },
       "legs[3].wing_rock_bank_rad", nan},
      {"wing rock beyond the load factor limit",
       [](auto& c) { c.max_load_factor = 2.5; c.legs.push_back(wing_rock_leg(-70.0 * kDeg_rad, 10.0, 20.0)); },
       "legs[3].wing_rock_bank_rad", -70.0 * kDeg_rad},  // 1 / cos 70 deg = 2.9 g (the turn of leg 1 pulls 2.3 g)
      {"wing rock period zero", [](auto& c) { c.legs.push_back(wing_rock_leg(0.3, 0.0, 20.0)); },
       "legs[3].wing_rock_period_s", 0.0},
      {"non-finite wing rock period", [nan](auto& c) { c.legs.push_back(wing_rock_leg(0.3, nan, 20.0)); },
       "legs[3].wing_rock_period_s", nan},
      {"wing rock not whole periods", [](auto& c) { c.legs.push_back(wing_rock_leg(0.3, 10.0, 25.0)); },
       "legs[3].duration_s", 25.0},
      {"wing rock shorter than a period", [](auto& c) { c.legs.push_back(wing_rock_leg(0.3, 10.0, 5.0)); },
       "legs[3].duration_s", 5.0},
      {"wing rock bank on a weave leg", [](auto& c) { c.legs[2].wing_rock_bank_rad = 0.3; },
       "legs[2].wing_rock_bank_rad", 0.3},
      {"wing rock period on a hold leg", [](auto& c) { c.legs[0].wing_rock_period_s = 10.0; },
       "legs[0].wing_rock_period_s", 10.0},
      {"weave amplitude on a wing rock leg",
       [](auto& c) { Leg l = wing_rock_leg(0.3, 10.0, 20.0); l.weave_amplitude_rad = 0.1; c.legs.push_back(l); },
       "legs[3].weave_amplitude_rad", 0.1},
      {"start near the pole", [](auto& c) { c.start.pos.lat = 89.5 * kDeg_rad; }, "start.pos.lat", 89.5 * kDeg_rad},
      {"bad bank limit", [](auto& c) { c.max_bank_rad = 2.0; }, "max_bank_rad", 2.0},
  };
  for (const BadSpec& bad : cases) {
    SCOPED_TRACE(bad.name);
    KinematicTrajectoryConfig c = base_spec();
    bad.mutate(c);
    try {
      KinematicTrajectory traj(c);
      ADD_FAILURE() << "no ConfigError";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), bad.field) << e.what();
      EXPECT_NE(std::string(e.what()).find(navmc::to_error_string(bad.value)), std::string::npos) << e.what();
    }
  }
  // AND an empty leg list is rejected
  KinematicTrajectoryConfig empty = base_spec();
  empty.legs.clear();
  EXPECT_THROW(KinematicTrajectory{empty}, ConfigError);
}

TEST(KinematicTrajectory, SamplePeriodMustDivideDuration) {
  const KinematicTrajectory traj(base_spec());  // 10 + 12 + 40 = 62 s
  ASSERT_EQ(traj.duration(), 62 * kTicksPerSecond);
  for (Ticks bad : {Ticks{3 * kMs}, Ticks{0}, Ticks{-kMs}, Ticks{40 * kTicksPerSecond}}) {
    SCOPED_TRACE(bad);
    try {
      (void)traj.sample(bad);
      ADD_FAILURE() << "no ConfigError";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "period_ns");
      EXPECT_NE(std::string(e.what()).find(std::to_string(bad)), std::string::npos) << e.what();
    }
  }
  const auto s = traj.sample(2 * kTicksPerSecond);
  ASSERT_EQ(s.size(), 32u);
  EXPECT_EQ(s.back().t, traj.duration());
}

}  // namespace
