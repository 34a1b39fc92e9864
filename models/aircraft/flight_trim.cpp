/// @file flight_trim.cpp
/// The trims of a flight: still air, then the steady state in a steady wind on the WGS-84
/// model (see flight.hpp).

#include <cmath>
#include <limits>
#include <sstream>

#include "aircraft/flight.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::aircraft {

namespace {

/// The book-weighted air-relative rates of a state: [V_T', 10 α', 10 β', √10 ω_ib_b'] (the
/// weights of f16_trim.hpp), for a wind constant in time and space.
f16::TrimVector weighted_rates(const RigidBodyState& x, const RigidBodyRates& r) {
  const Vec3 v = r.v_air_b;
  const Vec3 vd = x.q_b_n.conjugate() * r.a_eb_n - r.omega_nb_b.cross(v);  // d/dt C_n_b (v_eb_n − w)
  const double vt = v.norm();
  const double vt_dot = v.dot(vd) / vt;
  const double dum = v.x() * v.x() + v.z() * v.z();
  const double alpha_dot = (v.x() * vd.z() - v.z() * vd.x()) / dum;
  const double beta_dot = (vt * vd.y() - v.y() * vt_dot) * std::cos(r.beta_rad) / dum;
  const double s10 = std::sqrt(10.0);
  f16::TrimVector e;
  e << vt_dot, 10.0 * alpha_dot, 10.0 * beta_dot, s10 * r.omega_dot_ib_b.x(), s10 * r.omega_dot_ib_b.y(),
      s10 * r.omega_dot_ib_b.z();
  return e;
}

/// The candidate steady state of the unknowns z (f16::TrimVector order) at `start` in the wind:
/// the book's constraints (wings level, θ from the flight-path angle, P = TGEAR(throttle)),
/// the heading that puts the ground track on the course, and the body at rest in the local
/// level frame (ω_nb_b = 0). Returns false if the crosswind is faster than the airspeed.
bool candidate(const FlightStart& start, const Vec3& wind_n, const f16::TrimRequest& req, const f16::TrimVector& z,
               RigidBodyState& x, f16::Controls& u, double& heading, double& wca) {
  const f16::State s = f16::trim_state(req, z[0], z[2], z[5]);
  u = {z[0], z[1], z[3], z[4]};
  const double V = req.vt_mps;
  const Vec3 v_air_b(V * std::cos(s.alpha_rad) * std::cos(s.beta_rad), V * std::sin(s.beta_rad),
                     V * std::sin(s.alpha_rad) * std::cos(s.beta_rad));
  // The air velocity at heading 0 and its azimuth offset from the heading.
  const Vec3 v_air_n0 = att::quat_from_euler({s.phi_rad, s.theta_rad, 0.0}) * v_air_b;
  const double v_h = std::hypot(v_air_n0.x(), v_air_n0.y());
  const double delta = std::atan2(v_air_n0.y(), v_air_n0.x());
  // Ground track along the course: the air track chi_a with V_h sin(chi_a − c) = −w_perp.
  const Vec3 e_perp(-std::sin(start.course_rad), std::cos(start.course_rad), 0.0);
  const double w_perp = wind_n.dot(e_perp);
  if (!(std::fabs(w_perp) < v_h)) return false;
  wca = std::asin(-w_perp / v_h);
  heading = start.course_rad + wca - delta;
  x.pos = start.pos;
  x.q_b_n = att::quat_from_euler({s.phi_rad, s.theta_rad, heading});
  x.v_eb_n = x.q_b_n * v_air_b + wind_n;
  x.omega_ib_b = x.q_b_n.conjugate() * (earth::omega_ie_n(x.pos.lat) + earth::omega_en_n(x.pos, x.v_eb_n));
  x.power_pct = s.power_pct;
  return true;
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
  out.still_air = f16::trim(req);  // 1. the book's trim, no wind, flat Earth
  const f16::State& s0 = out.still_air.x;
  const f16::Controls& u0 = out.still_air.u;
  f16::TrimVector z0;
  z0 << u0.throttle, u0.elevator_rad, s0.alpha_rad, u0.aileron_rad, u0.rudder_rad, s0.beta_rad;

  AirMotion air;
  air.wind_n = wind_n;
  auto residual = [&](const f16::TrimVector& z) -> f16::TrimVector {
    RigidBodyState x;
    f16::Controls u;
    double heading = 0.0, wca = 0.0;
    if (!candidate(start, wind_n, req, z, x, u, heading, wca))
      return f16::TrimVector::Constant(std::numeric_limits<double>::infinity());
    return weighted_rates(x, six_dof_rates(x, u, air, params));
  };
  {
    const f16::TrimVector e0 = residual(z0);
    require(e0.allFinite(), "wind.steady_n_mps", wind_n.norm(), "crosswind must be slower than the airspeed");
    out.still_air_residual = e0.squaredNorm();
  }
  // 2. from it, the steady state in the wind on the WGS-84 model (the same least squares).
  const f16::TrimOptions options;
  const f16::TrimSolution sol = f16::trim_least_squares(residual, z0, options);
  out.residual = sol.cost;
  out.iterations = sol.iterations;
  candidate(start, wind_n, req, sol.z, out.initial, out.controls, out.heading_rad, out.wind_correction_rad);
  out.ground_speed_mps = std::hypot(out.initial.v_eb_n.x(), out.initial.v_eb_n.y());
  const AirData ad = air_data(out.initial, air);
  out.alpha_rad = ad.alpha_rad;
  out.beta_rad = ad.beta_rad;
  out.theta_rad = att::euler_from_quat(out.initial.q_b_n).pitch;
  if (!(sol.cost <= options.max_cost)) {
    std::ostringstream os;
    os.precision(6);
    os << "F-16 trim in the wind failed at airspeed " << req.vt_mps << " m/s, height " << req.h_m
       << " m, wind " << wind_n.transpose() << " m/s: best residual " << sol.cost << " > max_cost "
       << options.max_cost << " after " << sol.iterations << " iterations; at bound: " << sol.at_bound.describe();
    f16::TrimResult best = out.still_air;
    best.residual = sol.cost;
    best.at_bound = sol.at_bound;
    throw f16::TrimError(os.str(), best);
  }
  return out;
}

}  // namespace navmc::aircraft
