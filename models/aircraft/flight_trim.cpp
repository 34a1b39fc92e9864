/// @file flight_trim.cpp
/// The trims of a flight: still air, then the steady state in a steady wind (see flight.hpp).

#include <cmath>

#include "aircraft/flight.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::aircraft {

namespace {

/// The book-weighted air-relative rates of a state (see WindTrim::residual).
double weighted_cost(const RigidBodyState& x, const RigidBodyRates& r) {
  const Vec3 v = r.v_air_b;
  // d/dt (C_n_b (v_eb_n - w)) for a wind constant in time and space
  const Vec3 vd = x.q_b_n.conjugate() * r.a_eb_n - r.omega_nb_b.cross(v);
  const double vt = v.norm();
  const double vt_dot = v.dot(vd) / vt;
  const double dum = v.x() * v.x() + v.z() * v.z();
  const double alpha_dot = (v.x() * vd.z() - v.z() * vd.x()) / dum;
  const double beta_dot = (vt * vd.y() - v.y() * vt_dot) * std::cos(r.beta_rad) / dum;
  const Vec3& wd = r.omega_dot_ib_b;
  return vt_dot * vt_dot + 100.0 * (alpha_dot * alpha_dot + beta_dot * beta_dot) + 10.0 * wd.squaredNorm();
}

}  // namespace

WindTrim trim_in_wind(const FlightStart& start, const Vec3& wind_n, const f16::Params& params) {
  require(wind_n.allFinite(), "wind.steady_n_mps", wind_n.norm(), "must be finite");
  f16::TrimRequest req;
  req.vt_mps = start.airspeed_mps;
  req.h_m = start.pos.h;
  req.xcg = params.xcg;
  req.gamma_rad = start.gamma_rad;
  req.turn_rate_rps = 0.0;
  req.psi_rad = 0.0;
  WindTrim out;
  out.still_air = f16::trim(req);
  out.controls = out.still_air.u;
  const f16::State& s = out.still_air.x;

  // The air-relative velocity at heading 0 and its azimuth offset from the heading.
  const Quat q0 = att::quat_from_euler({s.phi_rad, s.theta_rad, 0.0});
  const Vec3 v_air_b = out.still_air.xdot.v_b_mps;
  const Vec3 v_air_n0 = q0 * v_air_b;
  const double v_h = std::hypot(v_air_n0.x(), v_air_n0.y());
  const double delta = std::atan2(v_air_n0.y(), v_air_n0.x());
  // Ground track along the course: the air track chi_a with V_h sin(chi_a - c) = -w_perp.
  const Vec3 e_perp(-std::sin(start.course_rad), std::cos(start.course_rad), 0.0);
  const double w_perp = wind_n.dot(e_perp);
  require(std::fabs(w_perp) < v_h, "wind.steady_n_mps", wind_n.norm(), "crosswind must be slower than the airspeed");
  const double wca = std::asin(-w_perp / v_h);
  const double chi_a = start.course_rad + wca;
  out.wind_correction_rad = wca;
  out.heading_rad = chi_a - delta;

  RigidBodyState& x = out.initial;
  x.pos = start.pos;
  x.q_b_n = att::quat_from_euler({s.phi_rad, s.theta_rad, out.heading_rad});
  x.v_eb_n = x.q_b_n * v_air_b + wind_n;
  const earth::Radii r = earth::radii(x.pos.lat);
  const Vec3 w_ie = earth::omega_ie_n(x.pos.lat);
  const Vec3 w_en(x.v_eb_n.y() / (r.transverse + x.pos.h), -x.v_eb_n.x() / (r.meridian + x.pos.h),
                  -x.v_eb_n.y() * std::tan(x.pos.lat) / (r.transverse + x.pos.h));
  // Steady relative to the local level frame: omega_nb_b = 0.
  x.omega_ib_b = x.q_b_n.conjugate() * (w_ie + w_en);
  x.power_pct = s.power_pct;
  out.ground_speed_mps = std::hypot(x.v_eb_n.x(), x.v_eb_n.y());

  AirMotion air;
  air.wind_n = wind_n;
  const RigidBodyRates rates = six_dof_rates(x, out.controls, air, params);
  out.residual = weighted_cost(x, rates);
  return out;
}

}  // namespace navmc::aircraft
