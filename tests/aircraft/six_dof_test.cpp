/// @file six_dof_test.cpp
/// Tests of the WGS-84 6-DOF F-16 (models/aircraft/six_dof.hpp) and of the trims of a flight
/// (flight.hpp, trim_in_wind):
///  - the loads and the Euler equation reproduce the book's derivative exactly (same tables,
///    same moment equations), so the 6-DOF differs from the book only in the Earth model;
///  - over 20 s of an elevator and aileron doublet, the 6-DOF and the book's flat-Earth model
///    (integrated here) agree to what the Earth's rotation and curvature explain;
///  - RK4 converges at fourth order and its dense output at third order, the dense output is
///    continuous, ends on the step's end point, and its derivative is the rates;
///  - a steady wind changes nothing relative to the air (the air-relative motion of a flight
///    in a 20 m/s wind equals that in still air) — the wind enters through the air velocity;
///  - the trims: still air first (the book's), then the wind-corrected steady state whose
///    ground track is the course; its residual on the WGS-84 model is reported.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "aircraft/f16_model.hpp"
#include "aircraft/f16_trim.hpp"
#include "aircraft/flight.hpp"
#include "aircraft/six_dof.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "core/units.hpp"

namespace {

namespace ac = navmc::aircraft;
namespace f16 = navmc::aircraft::f16;
using navmc::Quat;
using navmc::Vec3;

ac::FlightStart seoul_start() {
  ac::FlightStart s;
  s.pos = {37.5665 * navmc::units::kDeg_rad, 126.9780 * navmc::units::kDeg_rad, 3048.0};
  s.course_rad = 0.0;
  s.airspeed_mps = 200.0;
  return s;
}

/// A doublet on elevator (0.1 deg from 0.5 s) and aileron (1 deg from 2 s) about the trim:
/// +d for 1 s, -d for 1 s. Small, because the open-loop airframe is unstable in pitch at this
/// condition (a pitch-rate divergence doubling about every second after a 1 deg doublet, in
/// the book's model as in this one): the comparisons below are over 6 s.
f16::Controls doublet(const f16::Controls& trim, double t) {
  f16::Controls u = trim;
  auto pulse = [](double t, double t0) { return (t >= t0 && t < t0 + 1.0) ? 1.0 : (t >= t0 + 1.0 && t < t0 + 2.0) ? -1.0 : 0.0; };
  u.elevator_rad += 0.1 * navmc::units::kDeg_rad * pulse(t, 0.5);
  u.aileron_rad += 1.0 * navmc::units::kDeg_rad * pulse(t, 2.0);
  return u;
}

/// Flies the 6-DOF open loop for T seconds with step h and the doublet; returns the end state.
ac::RigidBodyState fly_open_loop(const ac::RigidBodyState& x0, const f16::Controls& trim, const ac::AirMotion& air,
                                 double T, double h) {
  ac::RigidBodyState x = x0;
  ac::SixDofStep st;
  const f16::Params params;
  const int n = static_cast<int>(std::llround(T / h));
  for (int k = 0; k < n; ++k) st.step(x, doublet(trim, k * h), air, params, h);
  return x;
}

double pos_diff_m(const ac::RigidBodyState& a, const ac::RigidBodyState& b) {
  return navmc::earth::ned_offset(a.pos, b.pos).norm();
}

TEST(SixDof, LoadsAndEulerEquationReproduceTheBookDerivative) {
  // Table 3.5-2 check-case state (book units converted), xcg 0.4.
  f16::State x;
  x.vt_mps = 500.0 * navmc::units::kFoot_m;
  x.alpha_rad = 0.5;
  x.beta_rad = -0.2;
  x.phi_rad = -1.0;
  x.theta_rad = 1.0;
  x.psi_rad = -1.0;
  x.p_rps = 0.7;
  x.q_rps = -0.8;
  x.r_rps = 0.9;
  x.h_m = 10000.0 * navmc::units::kFoot_m;
  x.power_pct = 90.0;
  const f16::Controls u{0.9, 20.0 * navmc::units::kDeg_rad, -15.0 * navmc::units::kDeg_rad, -20.0 * navmc::units::kDeg_rad};
  f16::Params params;
  params.xcg = 0.4;
  const f16::Derivative d = f16::derivative(x, u, params);
  const Vec3 v_b = d.v_b_mps;
  const Vec3 w(x.p_rps, x.q_rps, x.r_rps);
  const f16::Loads l = f16::loads(v_b, w, x.h_m, x.power_pct, u, params);
  EXPECT_NEAR((l.f_b_mps2 - d.f_b_mps2).norm(), 0.0, 1e-12 * d.f_b_mps2.norm());
  const Vec3 wd = ac::angular_acceleration(w, l.moment_b_nm, params);
  const Vec3 book(d.x_dot.p_rps, d.x_dot.q_rps, d.x_dot.r_rps);
  std::printf("book p',q',r' = %.9f %.9f %.9f; 6-DOF %.9f %.9f %.9f\n", book.x(), book.y(), book.z(), wd.x(),
              wd.y(), wd.z());
  // The book evaluates in slug ft^2 and ft lbf; here J is in kg m^2 and M in N m, whose
  // factors (1.3558179 and 4.4482216 x 0.3048) differ in the 8th digit.
  EXPECT_NEAR((wd - book).norm(), 0.0, 1e-7 * book.norm());
  EXPECT_NEAR(l.power_dot, d.x_dot.power_pct, 1e-12);
  EXPECT_NEAR(l.alpha_rad, x.alpha_rad, 1e-15);
  EXPECT_NEAR(l.beta_rad, x.beta_rad, 1e-15);
}

TEST(SixDof, AgreesWithTheBookFlatEarthModelToTheEarthTerms) {
  // Trim in still air, then 6 s of the doublet in both models at 100 Hz.
  const ac::WindTrim tr = ac::trim_in_wind(seoul_start(), Vec3::Zero(), f16::Params{});
  const double h = 0.01, T = 6.0;
  const ac::RigidBodyState x6 = fly_open_loop(tr.initial, tr.controls, ac::AirMotion{}, T, h);
  // The book's model, RK4 on its 13 states.
  f16::State xb = tr.still_air.x;
  xb.psi_rad = tr.heading_rad;
  xb.h_m = tr.initial.pos.h;
  const f16::Params params;
  auto add = [](const f16::State& a, double c, const f16::State& k) {
    f16::State o;
    o.vt_mps = a.vt_mps + c * k.vt_mps;
    o.alpha_rad = a.alpha_rad + c * k.alpha_rad;
    o.beta_rad = a.beta_rad + c * k.beta_rad;
    o.phi_rad = a.phi_rad + c * k.phi_rad;
    o.theta_rad = a.theta_rad + c * k.theta_rad;
    o.psi_rad = a.psi_rad + c * k.psi_rad;
    o.p_rps = a.p_rps + c * k.p_rps;
    o.q_rps = a.q_rps + c * k.q_rps;
    o.r_rps = a.r_rps + c * k.r_rps;
    o.north_m = a.north_m + c * k.north_m;
    o.east_m = a.east_m + c * k.east_m;
    o.h_m = a.h_m + c * k.h_m;
    o.power_pct = a.power_pct + c * k.power_pct;
    return o;
  };
  const int n = static_cast<int>(std::llround(T / h));
  double max_roll = 0.0;
  for (int k = 0; k < n; ++k) {
    max_roll = std::max(max_roll, std::fabs(xb.phi_rad));
    const f16::Controls u = doublet(tr.controls, k * h);
    const f16::State k1 = f16::derivative(xb, u, params).x_dot;
    const f16::State k2 = f16::derivative(add(xb, h / 2, k1), u, params).x_dot;
    const f16::State k3 = f16::derivative(add(xb, h / 2, k2), u, params).x_dot;
    const f16::State k4 = f16::derivative(add(xb, h, k3), u, params).x_dot;
    xb = add(add(add(add(xb, h / 6, k1), h / 3, k2), h / 3, k3), h / 6, k4);
  }
  const ac::AirData ad = ac::air_data(x6, ac::AirMotion{});
  const navmc::att::Euler321 e = navmc::att::euler_from_quat(x6.q_b_n);
  const Vec3 ned = navmc::earth::ned_offset(tr.initial.pos, x6.pos);
  std::printf("after 6 s: dV %.4f m/s  dalpha %.3e  dbeta %.3e  dphi %.3e  dtheta %.3e  dpsi %.3e rad\n",
              ad.vt_mps - xb.vt_mps, ad.alpha_rad - xb.alpha_rad, ad.beta_rad - xb.beta_rad, e.roll - xb.phi_rad,
              e.pitch - xb.theta_rad, e.yaw - xb.psi_rad);
  std::printf("            dN %.3f  dE %.3f  dh %.3f m (ground range %.0f m)\n", ned.x() - xb.north_m,
              ned.y() - xb.east_m, x6.pos.h - xb.h_m, std::hypot(xb.north_m, xb.east_m));
  // What the Earth explains: Coriolis 2 w_ie v ~ 0.02 m/s^2 and the transport/curvature terms
  // (the curvature alone drops the flat Earth's level line by 1200^2 / 2R ~ 0.1 m), integrated
  // over 6 s: decimetres in position and 1e-4 rad in attitude.
  EXPECT_LT(std::fabs(ad.vt_mps - xb.vt_mps), 0.05);
  EXPECT_LT(std::fabs(ad.alpha_rad - xb.alpha_rad), 5e-4);
  EXPECT_LT(std::fabs(ad.beta_rad - xb.beta_rad), 5e-4);
  EXPECT_LT(std::fabs(e.roll - xb.phi_rad), 1e-3);
  EXPECT_LT(std::fabs(e.pitch - xb.theta_rad), 1e-3);
  EXPECT_LT(std::fabs(std::remainder(e.yaw - xb.psi_rad, 2 * std::numbers::pi)), 1e-3);
  EXPECT_LT(std::fabs(ned.x() - xb.north_m), 1.0);
  EXPECT_LT(std::fabs(ned.y() - xb.east_m), 1.0);
  EXPECT_LT(std::fabs(x6.pos.h - xb.h_m), 1.0);
  // and the doublet did move the aircraft: the comparison is not trivial
  std::printf("            max |roll| %.2f deg\n", max_roll / navmc::units::kDeg_rad);
  EXPECT_GT(max_roll, 2.0 * navmc::units::kDeg_rad);
}

TEST(SixDof, Rk4ConvergesAtFourthOrderAndTheDenseOutputAtThird) {
  // The tables are piecewise linear in alpha, beta, the controls, altitude and Mach, so the
  // equations are only continuous where a state crosses a breakpoint and RK4 drops to second
  // order there. The convergence is measured inside one cell of every table: 3500 m (between
  // the thrust table's 10,000 and 20,000 ft), Mach 0.61 (between 0.6 and 0.8), alpha 1.4 deg
  // (between 0 and 5), a held 2 deg aileron rolling the aircraft for 0.4 s.
  ac::FlightStart start = seoul_start();
  start.pos.h = 3500.0;
  const ac::WindTrim tr = ac::trim_in_wind(start, Vec3::Zero(), f16::Params{});
  const ac::AirMotion air;
  const ac::RigidBodyState x0 = tr.initial;
  f16::Controls u = tr.controls;
  u.aileron_rad += 2.0 * navmc::units::kDeg_rad;
  const f16::Params params;
  auto run = [&](double h, double T) {
    ac::RigidBodyState x = x0;
    ac::SixDofStep st;
    const int n = static_cast<int>(std::llround(T / h));
    for (int k = 0; k < n; ++k) st.step(x, u, air, params, h);
    return x;
  };
  const double T = 0.4;
  const ac::RigidBodyState ref = run(0.4 / 512, T);
  double prev = 0.0;
  for (double h : {0.1, 0.05, 0.025}) {
    const ac::RigidBodyState x = run(h, T);
    const double err = (x.omega_ib_b - ref.omega_ib_b).norm();
    std::printf("RK4 h = %.3f s: |d omega| = %.3e rad/s, |d v| = %.3e m/s, |d p| = %.3e m\n", h, err,
                (x.v_eb_n - ref.v_eb_n).norm(), pos_diff_m(x, ref));
    if (prev > 0.0) {
      const double order = std::log2(prev / err);
      std::printf("   observed order %.2f\n", order);
      EXPECT_GT(order, 3.6);
      EXPECT_LT(order, 4.6);
    }
    prev = err;
  }
  // Dense output at theta = 0.5 of one step of h against the reference at t0 + h/2.
  double prev_dense = 0.0;
  for (double h : {0.2, 0.1, 0.05}) {
    ac::RigidBodyState x = x0, mid;
    ac::RigidBodyRates mid_rates;
    ac::SixDofStep st;
    st.step(x, u, air, params, h);
    st.dense(0.5, mid, mid_rates);
    const ac::RigidBodyState r = run(h / 256, h / 2);
    const double err = (mid.omega_ib_b - r.omega_ib_b).norm();
    std::printf("dense h = %.3f s: |d omega| at h/2 = %.3e rad/s, |d p| = %.3e m\n", h, err, pos_diff_m(mid, r));
    if (prev_dense > 0.0) {
      const double order = std::log2(prev_dense / err);
      std::printf("   observed local order %.2f (3rd-order dense output: 4)\n", order);
      EXPECT_GT(order, 3.5);
    }
    prev_dense = err;
  }
}

TEST(SixDof, DenseOutputIsContinuousAndItsDerivativeIsTheRates) {
  const ac::WindTrim tr = ac::trim_in_wind(seoul_start(), Vec3::Zero(), f16::Params{});
  ac::RigidBodyState x = fly_open_loop(tr.initial, tr.controls, ac::AirMotion{}, 1.3, 0.02);
  const f16::Params params;
  const double h = 0.04;
  ac::SixDofStep st;
  const ac::RigidBodyState start = x;
  st.step(x, doublet(tr.controls, 1.3), ac::AirMotion{}, params, h);
  ac::RigidBodyState a, b;
  ac::RigidBodyRates ra, rb;
  st.dense(0.0, a, ra);
  EXPECT_EQ(a.pos.lat, start.pos.lat);
  EXPECT_EQ(a.v_eb_n, start.v_eb_n);
  EXPECT_NEAR(navmc::att::angle_between(a.q_b_n, start.q_b_n), 0.0, 1e-15);
  st.dense(1.0, b, rb);
  EXPECT_EQ(b.pos.lat, x.pos.lat);
  EXPECT_EQ(b.pos.h, x.pos.h);
  EXPECT_EQ(b.v_eb_n, x.v_eb_n);
  EXPECT_EQ(b.omega_ib_b, x.omega_ib_b);
  // d/dt of the dense output by a central difference in theta equals its rates.
  const double th = 0.37, dth = 1e-4;
  ac::RigidBodyState m, p;
  ac::RigidBodyRates rm, rp, r0;
  st.dense(th - dth, m, rm);
  st.dense(th + dth, p, rp);
  ac::RigidBodyState c;
  st.dense(th, c, r0);
  const double dt = 2.0 * dth * h;
  const Vec3 a_fd = (p.v_eb_n - m.v_eb_n) / dt;
  const Vec3 v_fd = navmc::earth::ned_offset(m.pos, p.pos) / dt;
  const Vec3 w_fd = navmc::att::rotvec_from_quat(m.q_b_n.conjugate() * p.q_b_n) / dt;
  std::printf("dense derivative: |a - dv/dt| %.2e m/s^2, |v - dp/dt| %.2e m/s, |w_nb - dq/dt| %.2e rad/s\n",
              (a_fd - r0.a_eb_n).norm(), (v_fd - c.v_eb_n).norm(), (w_fd - r0.omega_nb_b).norm());
  EXPECT_LT((a_fd - r0.a_eb_n).norm(), 1e-6);
  EXPECT_LT((w_fd - r0.omega_nb_b).norm(), 1e-7);
  // The dense position's derivative is a combination of the stage velocities, not the dense
  // velocity; they differ within the step by O(h^2) but have the same integral over the step
  // (both are h v0 + h^2 (k1 + k2 + k3)/6 in the accelerations), so the truth's position
  // sequence is the integral of its velocity: checked by Simpson's rule on the dense velocity.
  EXPECT_LT((v_fd - c.v_eb_n).norm(), 1e-3);
  Vec3 integral = Vec3::Zero();
  const int n = 200;
  for (int i = 0; i <= n; ++i) {
    ac::RigidBodyState s;
    ac::RigidBodyRates r;
    st.dense(static_cast<double>(i) / n, s, r);
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    integral += w * s.v_eb_n;
  }
  integral *= h / (3.0 * n);
  const Vec3 dp = navmc::earth::ned_offset(start.pos, x.pos);
  std::printf("step position increment minus the integral of the dense velocity: %.2e m\n", (dp - integral).norm());
  // Tolerance: the NED frame turns by |dp|/R over the step, |dp|^2/R ~ 1e-5 m at 8 m.
  EXPECT_LT((dp - integral).norm(), 3e-5);
}

TEST(SixDof, SteadyWindChangesNothingRelativeToTheAir) {
  const f16::Params params;
  const Vec3 wind(5.0, 20.0, 0.0);  // [m/s] NED
  const ac::WindTrim windy = ac::trim_in_wind(seoul_start(), wind, params);
  // Same air-relative initial state: same attitude as the windy trim, velocity relative to air.
  ac::RigidBodyState a = windy.initial;
  ac::RigidBodyState b = windy.initial;
  b.v_eb_n = windy.initial.v_eb_n - wind;  // still air, same air velocity
  ac::AirMotion air_a;
  air_a.wind_n = wind;
  ac::SixDofStep sa, sb;
  double worst_alpha = 0.0, worst_vt = 0.0, worst_att = 0.0;
  const double h = 0.02;
  for (int k = 0; k < 300; ++k) {  // 6 s of the doublet
    const f16::Controls u = doublet(windy.controls, k * h);
    sa.step(a, u, air_a, params, h);
    sb.step(b, u, ac::AirMotion{}, params, h);
    const ac::AirData da = ac::air_data(a, air_a);
    const ac::AirData db = ac::air_data(b, ac::AirMotion{});
    worst_alpha = std::max(worst_alpha, std::fabs(da.alpha_rad - db.alpha_rad));
    worst_vt = std::max(worst_vt, std::fabs(da.vt_mps - db.vt_mps));
    worst_att = std::max(worst_att, navmc::att::angle_between(a.q_b_n, b.q_b_n));
  }
  const Vec3 drift = navmc::earth::ned_offset(b.pos, a.pos);
  std::printf("6 s in a 20.6 m/s wind vs still air: max |d alpha| %.2e rad, |d V_T| %.2e m/s, attitude %.2e rad;"
              " position offset %.2f m (wind x 20 s = %.1f m)\n",
              worst_alpha, worst_vt, worst_att, drift.norm(), wind.norm() * 6.0);
  // The only differences come from the Earth terms of a different ground velocity
  // (2 w_ie x w ~ 3e-3 m/s^2).
  EXPECT_LT(worst_alpha, 1e-4);
  EXPECT_LT(worst_vt, 0.05);
  EXPECT_LT(worst_att, 1e-3);
  EXPECT_NEAR((drift - wind * 6.0).norm(), 0.0, 0.05);
}

/// The largest change of alpha [rad] and of the attitude relative to NED [rad] over T seconds
/// of open-loop flight from a trimmed state with its controls held.
std::pair<double, double> drift_from(const ac::WindTrim& t, const Vec3& wind, double T) {
  ac::RigidBodyState x = t.initial;
  ac::SixDofStep st;
  const ac::AirMotion air{wind, Vec3::Zero()};
  const double alpha0 = ac::air_data(x, air).alpha_rad;
  double da = 0.0, datt = 0.0;
  for (int k = 0; k < static_cast<int>(std::llround(T / 0.02)); ++k) {
    st.step(x, t.controls, air, f16::Params{}, 0.02);
    da = std::max(da, std::fabs(ac::air_data(x, air).alpha_rad - alpha0));
    datt = std::max(datt, navmc::att::angle_between(x.q_b_n, t.initial.q_b_n));
  }
  return {da, datt};
}

TEST(FlightTrim, StillAirThenSteadyWindWithTheCourseAsGroundTrack) {
  const f16::Params params;
  // 1. still air: the book's trim; on the WGS-84 model its residual is the Earth terms, which
  // the second stage removes.
  const ac::WindTrim still = ac::trim_in_wind(seoul_start(), Vec3::Zero(), params);
  std::printf("still air: book trim throttle %.6f elevator %.5f deg alpha %.6f rad (book cost %.2e); on WGS-84: "
              "residual of the book trim %.3e, after the second stage %.2e (%d iterations): throttle %.6f "
              "elevator %.5f deg\n",
              still.still_air.u.throttle, still.still_air.u.elevator_rad / navmc::units::kDeg_rad, still.still_air.x.alpha_rad,
              still.still_air.residual, still.still_air_residual, still.residual, still.iterations,
              still.controls.throttle, still.controls.elevator_rad / navmc::units::kDeg_rad);
  EXPECT_LT(still.still_air.residual, 1e-20);
  EXPECT_GT(still.still_air_residual, 1e-8);  // the Earth's rotation and curvature are there
  EXPECT_LT(still.still_air_residual, 1e-3);
  EXPECT_LT(still.residual, 1e-20);
  EXPECT_NEAR(still.ground_speed_mps, 200.0, 1e-3);
  EXPECT_NEAR(std::atan2(still.initial.v_eb_n.y(), still.initial.v_eb_n.x()), 0.0, 1e-12);

  // 2. in a 15 m/s westerly: the ground track is the course, the airspeed the requested one.
  const Vec3 wind(0.0, 15.0, 0.0);
  const ac::WindTrim w = ac::trim_in_wind(seoul_start(), wind, params);
  const double track = std::atan2(w.initial.v_eb_n.y(), w.initial.v_eb_n.x());
  const ac::AirData ad = ac::air_data(w.initial, ac::AirMotion{wind, Vec3::Zero()});
  std::printf("15 m/s from the west: heading %.4f deg (WCA %.4f deg), ground speed %.3f m/s, track %.2e rad, "
              "alpha %.6f beta %.2e rad, rudder %.4f deg; residual %.2e (book trim there: %.3e)\n",
              w.heading_rad / navmc::units::kDeg_rad, w.wind_correction_rad / navmc::units::kDeg_rad, w.ground_speed_mps, track, ad.alpha_rad,
              ad.beta_rad, w.controls.rudder_rad / navmc::units::kDeg_rad, w.residual, w.still_air_residual);
  EXPECT_NEAR(track, 0.0, 1e-12);
  EXPECT_NEAR(w.wind_correction_rad, -std::asin(15.0 / 200.0), 1e-5);
  EXPECT_NEAR(w.ground_speed_mps, std::sqrt(200.0 * 200.0 - 15.0 * 15.0), 1e-3);
  EXPECT_NEAR(ad.vt_mps, 200.0, 1e-9);
  EXPECT_NEAR(ad.alpha_rad, still.still_air.x.alpha_rad, 1e-3);
  EXPECT_NEAR(ad.beta_rad, 0.0, 1e-3);
  EXPECT_LT(w.residual, 1e-20);

  // 3. it is a steady state: 5 s open loop (the airframe is unstable in pitch, so any residual
  // grows) moves alpha and the attitude far less than the still-air trim set down in the wind.
  const auto [da, datt] = drift_from(w, wind, 5.0);
  // The book's still-air trim set down in the same wind (its angles and controls, the same
  // wind-corrected heading): the first stage alone.
  ac::WindTrim unrefined = w;
  unrefined.controls = w.still_air.u;
  unrefined.initial.q_b_n = navmc::att::quat_from_euler({0.0, w.still_air.x.theta_rad, w.heading_rad});
  const auto [da0, datt0] = drift_from(unrefined, wind, 5.0);
  std::printf("5 s open loop: from the wind trim |d alpha| %.2e rad, attitude %.2e rad; from the still-air trim "
              "%.2e rad, %.2e rad\n", da, datt, da0, datt0);
  EXPECT_LT(da, 1e-7);
  EXPECT_LT(datt, 1e-6);
  EXPECT_GT(datt0, 10.0 * datt);
}

TEST(FlightTrim, UntrimmableStartIsATypedError) {
  ac::FlightStart s = seoul_start();
  s.airspeed_mps = 40.0;
  EXPECT_THROW(ac::trim_in_wind(s, Vec3::Zero(), f16::Params{}), f16::TrimError);
}

}  // namespace

namespace {

double max_pos_diff(const ac::FlightResult& a, const ac::FlightResult& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.body.size(); ++k)
    d = std::max(d, navmc::earth::ned_offset(a.body[k].pva.pos, b.body[k].pva.pos).norm());
  return d;
}

TEST(Flight, RungeKuttaAtTheDynamicsRateIsAccurateToATenthOfAMillimetre) {
  // The paper route in moderate turbulence, autopilot and gusts at 25 Hz, truth at 400 Hz:
  // one RK4 step per autopilot step against 16 (the controls and the air held the same), so
  // the difference is the integration error alone.
  ac::FlightConfig c = ac::paper_route();
  c.wind.turbulence.level = ac::DrydenConfig::Level::moderate;
  c.dynamics_rate_hz = 25.0;
  c.truth_rate_hz = 400.0;
  c.integration_substeps = 16;
  const navmc::Ticks T = 100'000'000'000;
  const ac::FlightResult ref = ac::fly(c, T, 7, 3);
  c.integration_substeps = 1;
  const ac::FlightResult f = ac::fly(c, T, 7, 3);
  ASSERT_EQ(f.body.size(), ref.body.size());
  double dv = 0.0, da = 0.0, dw = 0.0;
  for (std::size_t k = 0; k < f.body.size(); ++k) {
    dv = std::max(dv, (f.body[k].pva.v_eb_n - ref.body[k].pva.v_eb_n).norm());
    da = std::max(da, navmc::att::angle_between(f.body[k].pva.q_b_n, ref.body[k].pva.q_b_n));
    dw = std::max(dw, (f.body[k].omega_nb_b - ref.body[k].omega_nb_b).norm());
  }
  const double dp = max_pos_diff(f, ref);
  std::printf("RK4 at 25 Hz vs 400 Hz over the 100 s route, moderate turbulence: max |dp| %.2e m, |dv| %.2e m/s, "
              "attitude %.2e rad, |d omega_nb| %.2e rad/s (dense output between the 25 Hz steps)\n", dp, dv, da, dw);
  EXPECT_LT(dp, 1e-4);
  EXPECT_LT(dv, 1e-4);
  EXPECT_LT(da, 1e-5);
  EXPECT_LT(dw, 1e-3);
  EXPECT_TRUE(f.route_complete);
}

TEST(Flight, ReusedBuffersAndNoLogGiveTheSameTruthBitForBit) {
  ac::FlightConfig c = ac::paper_route();
  c.wind.turbulence.level = ac::DrydenConfig::Level::light;
  const navmc::Ticks T = 20'000'000'000;
  const ac::FlightResult a = ac::fly(c, T, 1, 5);
  ac::FlightResult b = ac::fly(c, T, 1, 9);  // another run first: b's buffers are in use
  ac::fly_into(c, T, 1, 5, b, ac::FlyOptions{false});
  ASSERT_EQ(a.body.size(), b.body.size());
  EXPECT_TRUE(b.log.empty());
  EXPECT_EQ(a.log.size(), 500u);
  for (std::size_t k = 0; k < a.body.size(); ++k) {
    ASSERT_EQ(a.body[k].pva.pos.lat, b.body[k].pva.pos.lat) << k;
    ASSERT_EQ(a.body[k].pva.v_eb_n, b.body[k].pva.v_eb_n) << k;
    ASSERT_EQ(a.body[k].omega_nb_b, b.body[k].omega_nb_b) << k;
    ASSERT_EQ(a.w_gust_mps[k], b.w_gust_mps[k]) << k;
  }
  // another run is another flight
  const ac::FlightResult c9 = ac::fly(c, T, 1, 9);
  EXPECT_GT(max_pos_diff(a, c9), 0.01);
}

TEST(Flight, BadSubstepsNameTheField) {
  ac::FlightConfig c = ac::paper_route();
  c.integration_substeps = 3;  // 100 / 25 = 4 truth samples per step
  try {
    c.validate();
    FAIL() << "no error";
  } catch (const navmc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("integration_substeps"), std::string::npos) << e.what();
  }
}

}  // namespace
