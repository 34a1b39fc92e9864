// Strapdown mechanization and inverse INS: closure and physics.
//
// The closure tests run truth -> inverse INS -> forward strapdown from the true initial
// state and compare the re-integrated trajectory with the truth. The physics tests check
// that the increments are the true integrals of angular rate and specific force, and that
// the unaided INS shows the Schuler oscillation.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "earth/wgs84.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/strapdown.hpp"
#include "core/units.hpp"

namespace navmc {
namespace {

// Acceptance bounds of the foundation issue.
constexpr double kClosurePos_m = 1e-3;      // inverse INS round trip, position
constexpr double kClosureVel_mps = 1e-3;    // inverse INS round trip, velocity
constexpr double kClosureAtt_rad = 1e-6;    // inverse INS round trip, attitude

struct ClosureErrors {
  double pos_m = 0.0, vel_mps = 0.0, att_rad = 0.0;            // at the end
  double max_pos_m = 0.0, max_vel_mps = 0.0, max_att_rad = 0.0;  // over the run
};

ClosureErrors run_closure(const std::vector<earth::Pva>& truth, double dt,
                          const nav::StrapdownConfig& cfg = {}) {
  const std::vector<nav::ImuIncrement> inc = nav::inverse_ins(cfg, truth, dt);
  nav::StrapdownState s = nav::make_strapdown_state(truth.front());
  ClosureErrors e;
  for (std::size_t k = 0; k < inc.size(); ++k) {
    nav::strapdown_step(cfg, s, inc[k], dt);
    const earth::Pva& t = truth[k + 1];
    e.pos_m = earth::ned_offset(t.pos, s.pva.pos).norm();
    e.vel_mps = (s.pva.v_eb_n - t.v_eb_n).norm();
    e.att_rad = att::angle_between(s.pva.q_b_n, t.q_b_n);
    e.max_pos_m = std::max(e.max_pos_m, e.pos_m);
    e.max_vel_mps = std::max(e.max_vel_mps, e.vel_mps);
    e.max_att_rad = std::max(e.max_att_rad, e.att_rad);
  }
  return e;
}

earth::Pva stationary_pva(double lat, double lon, double h) {
  earth::Pva p;
  p.pos = {lat, lon, h};
  p.q_b_n = att::quat_from_euler({2.0 * units::kDeg_rad, -3.0 * units::kDeg_rad, 30.0 * units::kDeg_rad});
  return p;
}

TEST(StrapdownClosure, TwoGTurnsClimbAndSpeedChanges) {
  // GIVEN the 100 s closure flight (2 g turns both ways, a climb, speed changes) at 100 Hz
  const aircraft::KinematicTrajectory traj(aircraft::closure_2g());
  constexpr Ticks kPeriod = 10'000'000;
  const std::vector<aircraft::TruthSample> samples = traj.sample(kPeriod);
  std::vector<earth::Pva> truth;
  for (const auto& s : samples) truth.push_back(s.pva);
  ASSERT_EQ(truth.size(), 10'001u);
  // WHEN it goes through the inverse INS and back through the strapdown
  const ClosureErrors e = run_closure(truth, to_seconds(kPeriod));
  // THEN the re-integrated trajectory ends on the truth
  RecordProperty("final_pos_m", std::to_string(e.pos_m));
  std::printf("closure 2g: final pos %.3e m vel %.3e m/s att %.3e rad; max pos %.3e m vel %.3e m/s att %.3e rad\n",
              e.pos_m, e.vel_mps, e.att_rad, e.max_pos_m, e.max_vel_mps, e.max_att_rad);
  EXPECT_LT(e.pos_m, kClosurePos_m);
  EXPECT_LT(e.vel_mps, kClosureVel_mps);
  EXPECT_LT(e.att_rad, kClosureAtt_rad);
  EXPECT_LT(e.max_pos_m, kClosurePos_m);
}

TEST(StrapdownClosure, WithoutConingAndScullingStillCloses) {
  // The inverse solves whichever algorithm the forward runs: closure does not depend on
  // the correction terms (their value is physical fidelity, tested below).
  const aircraft::KinematicTrajectory traj(aircraft::closure_2g());
  std::vector<earth::Pva> truth;
  for (const auto& s : traj.sample(10'000'000)) truth.push_back(s.pva);
  nav::StrapdownConfig cfg;
  cfg.coning_sculling = false;
  const ClosureErrors e = run_closure(truth, 0.01, cfg);
  EXPECT_LT(e.pos_m, kClosurePos_m);
  EXPECT_LT(e.vel_mps, kClosureVel_mps);
  EXPECT_LT(e.att_rad, kClosureAtt_rad);
}

TEST(StrapdownClosure, StationaryHourAt45Deg) {
  // GIVEN a stationary IMU at 45 deg latitude for one hour at 100 Hz
  const earth::Pva p0 = stationary_pva(45.0 * units::kDeg_rad, 7.0 * units::kDeg_rad, 250.0);
  const std::vector<earth::Pva> truth(360'001, p0);
  // WHEN inverse INS and forward strapdown (free vertical channel) close the loop
  const ClosureErrors e = run_closure(truth, 0.01);
  std::printf("stationary hour: final pos %.3e m vel %.3e m/s att %.3e rad\n", e.pos_m, e.vel_mps, e.att_rad);
  // THEN the INS stays on the spot
  EXPECT_LT(e.pos_m, kClosurePos_m);
  EXPECT_LT(e.vel_mps, kClosureVel_mps);
  EXPECT_LT(e.att_rad, kClosureAtt_rad);
}

TEST(InverseIns, StationaryIncrementsAreEarthRateAndMinusGravity) {
  // A body fixed to the Earth turns at the Earth rate and its accelerometers sense the
  // reaction to gravity: Δθ = C_n_b ω_ie_n dt, Δv = −C_n_b g_n dt (both exactly, since
  // both are constant in body axes).
  const earth::Pva p = stationary_pva(45.0 * units::kDeg_rad, 7.0 * units::kDeg_rad, 250.0);
  constexpr double dt = 0.01;
  nav::InverseIns inv({}, p);
  const Mat3 C_n_b = p.q_b_n.toRotationMatrix().transpose();
  const Vec3 dtheta_true = C_n_b * earth::omega_ie_n(p.pos.lat) * dt;
  const Vec3 dv_true = -C_n_b * earth::gravity_n(p.pos.lat, p.pos.h) * dt;
  // Second-order terms of the algorithm: |ζ|^2 |Δv| ~ 5e-13 * 0.1.
  constexpr double kTolTheta_rad = 1e-17 + 1e-12 * 7.3e-7;
  constexpr double kTolDv_mps = 1e-13;
  for (int k = 0; k < 5; ++k) {
    const nav::ImuIncrement inc = inv.step(p, dt);
    EXPECT_LT((inc.dtheta_ib_b - dtheta_true).norm(), kTolTheta_rad) << "step " << k;
    EXPECT_LT((inc.dv_ib_b - dv_true).norm(), kTolDv_mps) << "step " << k;
  }
}

TEST(InverseIns, IncrementsAreIntegralsOfTrueRateAndSpecificForce) {
  // GIVEN the 2 g flight sampled at 1 kHz, from which ω_ib_b and f_ib_b are computed
  // analytically (eq. 12 and 15 of the paper, corrected) and integrated by Simpson's rule
  // over each 10 ms IMU interval
  const aircraft::KinematicTrajectory traj(aircraft::closure_2g());
  const std::vector<aircraft::TruthSample> fine = traj.sample(1'000'000);
  constexpr int kSub = 10;
  constexpr double dt = 0.01, h = dt / kSub;
  auto rates = [](const aircraft::TruthSample& s, Vec3& w_ib_b, Vec3& f_ib_b) {
    const nav::EpochTerms e = nav::epoch_terms(s.pva);
    const Mat3 C_n_b = s.pva.q_b_n.toRotationMatrix().transpose();
    w_ib_b = s.omega_nb_b + C_n_b * e.omega_in_n;
    // f = a + (2ω_ie + ω_en) × v − g = a − a_gc
    f_ib_b = C_n_b * (s.a_eb_n - e.a_gc_n);
  };
  nav::InverseIns inv({}, fine.front().pva);
  double max_dtheta_err = 0.0, max_dv_err = 0.0;
  for (std::size_t k = 0; k + kSub < fine.size(); k += kSub) {
    // WHEN the inverse INS gives the increments over [k, k + 10 ms]
    const nav::ImuIncrement inc = inv.step(fine[k + kSub].pva, dt);
    // Simpson: ∫ x dt ≈ h/3 (x0 + 4x1 + 2x2 + ... + xN), with ω_ib_b and f_ib_b in the
    // body axes of each instant — exactly what integrating gyros and accelerometers deliver.
    Vec3 iw = Vec3::Zero(), iv = Vec3::Zero();
    for (int j = 0; j <= kSub; ++j) {
      Vec3 w, f;
      rates(fine[k + j], w, f);
      const double c = (j == 0 || j == kSub) ? 1.0 : (j % 2 ? 4.0 : 2.0);
      iw += c * w;
      iv += c * f;
    }
    iw *= h / 3.0;
    iv *= h / 3.0;
    max_dtheta_err = std::max(max_dtheta_err, (inc.dtheta_ib_b - iw).norm());
    max_dv_err = std::max(max_dv_err, (inc.dv_ib_b - iv).norm());
  }
  std::printf("inverse INS vs integrated truth rates: max |dtheta err| %.3e rad, max |dv err| %.3e m/s\n",
              max_dtheta_err, max_dv_err);
  // THEN they agree to the truncation error of the two-sample coning and sculling
  // algorithms the increments were solved through (third order in the increments:
  // |Δθ|^2 |Δθ| ~ (0.1 rad/s · 0.01 s)^3 = 1e-9 rad; |Δθ| |Δθ_dot| dt |Δv| ~ 1e-5 m/s at 2 g),
  // with Simpson's own error (h^4 ~ 1e-12) far below. Measured: 3.4e-11 rad, 1.1e-6 m/s.
  constexpr double kTolDtheta_rad = 1e-9;
  constexpr double kTolDv_mps = 1e-5;
  EXPECT_LT(max_dtheta_err, kTolDtheta_rad);
  EXPECT_LT(max_dv_err, kTolDv_mps);
}

TEST(StrapdownPhysics, SchulerPeriodFromInitialTilt) {
  // GIVEN a stationary INS at 45 deg with a 100 µrad tilt error about north, error-free
  // increments, and the vertical channel damped on the true height (an unaided vertical
  // channel diverges with a ~570 s time constant and would swamp the test)
  const earth::Pva p0 = stationary_pva(45.0 * units::kDeg_rad, 7.0 * units::kDeg_rad, 0.0);
  constexpr double dt = 0.01;
  nav::InverseIns inv({}, p0);
  inv.step(p0, dt);
  const nav::ImuIncrement inc = inv.step(p0, dt);  // steady-state increments
  earth::Pva start = p0;
  start.q_b_n = att::quat_from_rotvec(Vec3(100e-6, 0.0, 0.0)) * p0.q_b_n;
  nav::StrapdownConfig cfg;
  cfg.vertical = nav::VerticalChannel::damped;
  cfg.vertical_time_constant_s = 50.0;
  nav::StrapdownState s = nav::make_strapdown_state(start);
  // WHEN it navigates for about three Schuler periods
  const earth::Radii R = earth::radii(p0.pos.lat);
  const double g = earth::gravity_n(p0.pos.lat, 0.0).z();
  const double T_expected = 2.0 * std::numbers::pi * std::sqrt(std::sqrt(R.meridian * R.transverse) / g);
  const int steps = static_cast<int>(3.3 * T_expected / dt);
  std::vector<double> horiz;  // horizontal position error [m], once per second
  horiz.reserve(steps / 100 + 1);
  for (int k = 0; k < steps; ++k) {
    nav::strapdown_step(cfg, s, inc, dt, p0.pos.h);
    if ((k + 1) % 100 == 0) horiz.push_back(earth::ned_offset(p0.pos, s.pva.pos).head<2>().norm());
  }
  // THEN the horizontal position error oscillates as R·δ·(1 − cos ω_s t) (mostly east; the
  // Earth rate turns its plane slowly — the Foucault effect — which leaves the magnitude
  // alone): its maxima (1 s resolution, refined by a parabola through the neighbours) are
  // one Schuler period apart
  std::vector<double> peaks;
  for (std::size_t i = 1; i + 1 < horiz.size(); ++i) {
    if (std::abs(horiz[i]) > std::abs(horiz[i - 1]) && std::abs(horiz[i]) >= std::abs(horiz[i + 1]) &&
        std::abs(horiz[i]) > 100.0) {
      const double ym = std::abs(horiz[i - 1]), y0 = std::abs(horiz[i]), yp = std::abs(horiz[i + 1]);
      const double frac = 0.5 * (ym - yp) / (ym - 2.0 * y0 + yp);
      peaks.push_back(static_cast<double>(i) + 1.0 + frac);
    }
  }
  ASSERT_GE(peaks.size(), 3u);
  const double T_measured = (peaks.back() - peaks.front()) / static_cast<double>(peaks.size() - 1);
  double max_abs = 0.0;
  for (double v : horiz) max_abs = std::max(max_abs, std::abs(v));
  std::printf("Schuler: measured period %.2f s = %.3f min (expected %.2f s = %.3f min), peak horizontal error %.1f m (2Rδ = %.1f m)\n",
              T_measured, T_measured / 60.0, T_expected, T_expected / 60.0, max_abs,
              2.0 * std::sqrt(R.meridian * R.transverse) * 100e-6);
  constexpr double kSchulerPeriod_s = 84.4 * 60.0;  // the textbook figure
  EXPECT_NEAR(T_measured, kSchulerPeriod_s, 0.01 * kSchulerPeriod_s);
  EXPECT_NEAR(T_measured, T_expected, 0.002 * T_expected);  // local R and g
  // Amplitude 2Rδ ≈ 1276 m, within the Earth-rate couplings' few per cent.
  EXPECT_NEAR(max_abs, 2.0 * std::sqrt(R.meridian * R.transverse) * 100e-6, 0.05 * max_abs);
}

TEST(StrapdownConfig, RejectsNonPositiveTimeConstant) {
  nav::StrapdownConfig cfg;
  cfg.vertical = nav::VerticalChannel::damped;
  cfg.vertical_time_constant_s = -5.0;
  try {
    cfg.validate();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "vertical_time_constant_s");
    EXPECT_NE(std::string(e.what()).find("-5"), std::string::npos);
  }
}

}  // namespace
}  // namespace navmc
