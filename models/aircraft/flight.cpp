/// @file flight.cpp
/// One flight of the 6-DOF F-16 (see flight.hpp).

#include "aircraft/flight.hpp"

#include <cmath>
#include <initializer_list>
#include <utility>
#include <sstream>
#include <stdexcept>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {

namespace {


bool finite3(const Vec3& v) { return v.allFinite(); }

}  // namespace

void FlightConfig::validate() const {
  require(std::isfinite(start.pos.lat) && std::fabs(start.pos.lat) < 89.0 * units::kDeg_rad, "start.pos.lat", start.pos.lat,
          "must be a latitude within 89 deg of the equator [rad]");
  require(std::isfinite(start.pos.lon), "start.pos.lon", start.pos.lon, "must be finite [rad]");
  require(std::isfinite(start.pos.h) && start.pos.h >= -500.0 && start.pos.h <= 15240.0, "start.pos.h", start.pos.h,
          "must be in [-500, 15240] m (the engine tables' altitudes)");
  require(std::isfinite(start.course_rad), "start.course_rad", start.course_rad, "must be finite");
  require(std::isfinite(start.airspeed_mps) && start.airspeed_mps > 0.0 && start.airspeed_mps <= 1000.0,
          "start.airspeed_mps", start.airspeed_mps, "must be in (0, 1000] m/s");
  require(std::isfinite(start.gamma_rad) && std::fabs(start.gamma_rad) < 60.0 * units::kDeg_rad, "start.gamma_rad",
          start.gamma_rad, "must be within 60 deg of level");
  validate_route(route);
  require(finite3(wind.steady_n_mps) && wind.steady_n_mps.norm() < 0.5 * start.airspeed_mps, "wind.steady_n_mps",
          wind.steady_n_mps.norm(), "must be finite and slower than half the start airspeed");
  require(std::isfinite(wind.ground_height_m), "wind.ground_height_m", wind.ground_height_m, "must be finite");
  wind.turbulence.validate();
  params.validate();
  autopilot.validate();
  require(std::isfinite(dynamics_rate_hz) && dynamics_rate_hz >= 10.0 && dynamics_rate_hz <= 1000.0,
          "dynamics_rate_hz", dynamics_rate_hz, "must be in [10, 1000] Hz");
  require(std::isfinite(truth_rate_hz) && truth_rate_hz > 0.0 && truth_rate_hz <= 10000.0, "truth_rate_hz",
          truth_rate_hz, "must be in (0, 10000] Hz");
  const double ratio = truth_rate_hz / dynamics_rate_hz;
  require(ratio >= 1.0 && std::fabs(ratio - std::round(ratio)) < 1e-9, "dynamics_rate_hz", dynamics_rate_hz,
          "must divide truth_rate_hz (the truth samples are the dense output of whole steps)");
  require(integration_substeps >= 1 && integration_substeps <= 16 &&
              static_cast<long long>(std::round(ratio)) % integration_substeps == 0,
          "integration_substeps", integration_substeps,
          "must be in [1, 16] and divide truth_rate_hz / dynamics_rate_hz");
  const double step_ns = 1e9 / dynamics_rate_hz;
  require(std::fabs(step_ns - std::round(step_ns)) < 1e-6, "dynamics_rate_hz", dynamics_rate_hz,
          "must give a whole number of nanoseconds per step");
}

FlightResult fly(const FlightConfig& cfg, Ticks duration, std::uint64_t seed, std::uint64_t run) {
  FlightResult out;
  fly_into(cfg, duration, seed, run, out);
  return out;
}

void fly_into(const FlightConfig& cfg, Ticks duration, std::uint64_t seed, std::uint64_t run, FlightResult& out,
              const FlyOptions& options) {
  cfg.validate();
  const Ticks step = static_cast<Ticks>(std::llround(1e9 / cfg.dynamics_rate_hz));
  const int sub = static_cast<int>(std::llround(cfg.truth_rate_hz / cfg.dynamics_rate_hz));
  const Ticks truth_period = step / sub;
  require(duration > 0 && duration % step == 0, "duration_ns", duration,
          "must be > 0 and a whole number of dynamics steps");
  require(step % sub == 0, "truth_rate_hz", cfg.truth_rate_hz, "must give a whole number of ns per truth sample");
  const double h = to_seconds(step);
  const std::int64_t steps = duration / step;
  const int n_int = cfg.integration_substeps;
  const int sub_int = sub / n_int;  // truth samples per RK4 step
  const double h_int = h / n_int;

  out.body.clear();
  out.w_gust_mps.clear();
  out.w_gust_state.clear();
  out.log.clear();
  out.passes.clear();
  out.trim = trim_in_wind(cfg.start, cfg.wind.steady_n_mps, cfg.params);
  RigidBodyState x = out.trim.initial;
  Autopilot ap(cfg.autopilot, cfg.route, x, out.trim.controls);
  DrydenTurbulence turb(cfg.wind.turbulence, h, seed, run, 0);
  const Vec3& w0 = cfg.wind.steady_n_mps;
  // The mean-wind axes of the low-altitude turbulence: along the mean wind, or with none, along
  // the current heading (dryden.hpp).
  const bool has_wind = std::hypot(w0.x(), w0.y()) > 0.0;
  const double mean_wind_az = std::atan2(w0.y(), w0.x());

  const std::size_t n_truth = static_cast<std::size_t>(steps * sub) + 1;
  out.body.reserve(n_truth);
  out.w_gust_mps.assign(n_truth, 0.0);
  out.w_gust_state.assign(n_truth, {0.0, 0.0});
  if (options.keep_log) out.log.reserve(static_cast<std::size_t>(steps));
  SixDofStep st;
  double an_g = six_dof_rates(x, out.trim.controls, AirMotion{w0, Vec3::Zero()}, cfg.params).an_g;
  RigidBodyState xs;
  RigidBodyRates rs;
  for (std::int64_t k = 0; k < steps; ++k) {
    const double t = to_seconds(k * step);
    AirMotion air;
    air.wind_n = w0;
    const double vt_steady = (x.v_eb_n - w0).norm();  // airspeed in the steady wind, for the gust filters
    const DrydenGust g = turb.step(vt_steady, x.pos.h - cfg.wind.ground_height_m);
    const Mat3 C_b_n = x.q_b_n.toRotationMatrix();
    const Mat3 C_n_b = C_b_n.transpose();
    const double wind_az = has_wind ? mean_wind_az : std::atan2(C_b_n(1, 0), C_b_n(0, 0));
    const Vec3 v_gust_b = gust_to_body(g.v_gust_t_mps, g.low_altitude_weight, C_n_b, wind_az);
    air.wind_n = w0 + C_b_n * v_gust_b;
    air.omega_gust_b = gust_to_body(g.omega_gust_t_rps, g.low_altitude_weight, C_n_b, wind_az);
    const AirData ad = air_data(x, air);
    const f16::Controls u = ap.step(t, x, ad, an_g, h);

    if (options.keep_log) {
      FlightLogRow row;
      row.t_s = t;
      row.controls = u;
      row.vt_mps = ad.vt_mps;
      row.alpha_rad = ad.alpha_rad;
      row.beta_rad = ad.beta_rad;
      row.an_g = an_g;
      const att::Euler321 e = att::euler_from_quat(x.q_b_n);
      row.euler_rad = Vec3(e.roll, e.pitch, e.yaw);
      row.gust_n_mps = C_b_n * v_gust_b;
      out.log.push_back(row);
    }

    for (int i = 0; i < n_int; ++i) {
      st.step(x, u, air, cfg.params, h_int);
      if (i == 0) an_g = st.k1().an_g;
      if (!(x.v_eb_n.allFinite() && x.omega_ib_b.allFinite() && std::isfinite(x.pos.h) && st.k1().vt_mps > 1.0)) {
        std::ostringstream m;
        m << "6-DOF flight left the model's domain at t = " << t << " s (airspeed " << st.k1().vt_mps
          << " m/s, height " << x.pos.h << " m)";
        throw std::runtime_error(m.str());
      }
      for (int j = 0; j < sub_int; ++j) {
        st.dense(static_cast<double>(j) / sub_int, xs, rs);
        out.body.push_back(truth_sample(k * step + (i * sub_int + j) * truth_period, xs, rs));
      }
    }
    out.w_gust_mps[static_cast<std::size_t>(k * sub)] = v_gust_b.z();  // spread to the truth rate below
    out.w_gust_state[static_cast<std::size_t>(k * sub)] = turb.w_state();
  }
  st.dense(1.0, xs, rs);
  out.body.push_back(truth_sample(steps * step, xs, rs));
  // The vibration input at the truth rate: the step gusts joined linearly (not held: a held
  // gust would put its steps' 25-50 Hz content into the structural modes).
  for (std::int64_t k = 0; k < steps; ++k) {
    const std::size_t i0 = static_cast<std::size_t>(k * sub);
    const double a = out.w_gust_mps[i0];
    const double b = k + 1 < steps ? out.w_gust_mps[i0 + static_cast<std::size_t>(sub)] : a;
    for (int j = 1; j < sub; ++j) out.w_gust_mps[i0 + static_cast<std::size_t>(j)] = a + (b - a) * j / sub;
    const std::array<double, 2> sa = out.w_gust_state[i0];
    const std::array<double, 2> sb = k + 1 < steps ? out.w_gust_state[i0 + static_cast<std::size_t>(sub)] : sa;
    for (int j = 1; j < sub; ++j) {
      for (int c = 0; c < 2; ++c) {
        out.w_gust_state[i0 + static_cast<std::size_t>(j)][static_cast<std::size_t>(c)] =
            sa[static_cast<std::size_t>(c)] + (sb[static_cast<std::size_t>(c)] - sa[static_cast<std::size_t>(c)]) * j / sub;
      }
    }
  }
  out.w_gust_mps.back() = out.w_gust_mps[n_truth - 1 - static_cast<std::size_t>(sub)];
  out.w_gust_state.back() = out.w_gust_state[n_truth - 1 - static_cast<std::size_t>(sub)];
  out.passes = ap.passes();
  out.usage = ap.usage();
  out.route_complete = ap.route_complete();
}

FlightConfig paper_route() {
  FlightConfig c;
  c.start.pos = {37.5665 * units::kDeg_rad, 126.9780 * units::kDeg_rad, 3048.0};
  c.start.course_rad = 0.0;
  c.start.airspeed_mps = 200.0;
  c.start.gamma_rad = 0.0;
  // North and east offsets [m] from the start and heights above it: the track of the kinematic
  // paper_weave_north sampled every 4 km (a one-sided weave: east 0, -341 m, 0, -341 m, 0, the
  // ±10 deg heading swings of its S-weave), its gentle 1.5 deg climb of ~470 m, then north.
  // The paper's Fig. 11 gives no numbers; this reading keeps the autopilot's bank near 26 deg
  // (its limit is 45), and the last point is passed at about 98 s, inside the paper's 100 s.
  struct Point { double north_m, east_m, dh_m; };
  const Point pts[] = {{2000.0, 0.0, 26.0},      {6000.0, -341.0, 131.0}, {10000.0, 0.0, 236.0},
                       {14000.0, -341.0, 340.0}, {18000.0, 0.0, 445.0},   {19500.0, 0.0, 465.0}};
  for (const Point& p : pts) {
    Waypoint w;
    w.pos = earth::lla_plus_ned(c.start.pos, Vec3(p.north_m, p.east_m, -p.dh_m));
    w.airspeed_mps = 200.0;
    c.route.push_back(w);
  }
  return c;
}

namespace {

/// paper_route()'s start with waypoints at (north, east) offsets [m] from it, at its height
/// and 200 m/s.
FlightConfig alignment_route(std::initializer_list<std::pair<double, double>> north_east_m) {
  FlightConfig c = paper_route();
  c.route.clear();
  for (const auto& [north_m, east_m] : north_east_m) {
    Waypoint w;
    w.pos = earth::lla_plus_ned(c.start.pos, Vec3(north_m, east_m, 0.0));
    w.airspeed_mps = 200.0;
    c.route.push_back(w);
  }
  return c;
}

}  // namespace

FlightConfig alignment_straight_route() {
  return alignment_route({{20000.0, 0.0}, {40000.0, 0.0}, {59000.0, 0.0}});
}

FlightConfig alignment_wing_rock_route() {
  // One waypoint, crossed at ~7.5 s, before the wing rock: the autopilot then holds its course
  // (a = V_g course_gain_rps (c_last − χ), autopilot.hpp), which keeps the mean course within
  // 0.05 deg; homing onto a waypoint 59 km ahead left it to drift 0.3 deg (the law's course gain
  // 4 / t_go is 0.016 1/s at 250 s to go) and the last cycles were bent by the homing near the
  // crossing.
  FlightConfig c = alignment_route({{1500.0, 0.0}});
  c.autopilot.wing_rock.bank_rad = 20.0 * units::kDeg_rad;
  c.autopilot.wing_rock.period_s = 10.0;
  c.autopilot.wing_rock.start_s = 10.0;
  c.autopilot.wing_rock.end_s = 280.0;
  return c;
}

FlightConfig alignment_s_turns_route() {
  // The kinematic alignment_s_turns' track (0.1 s samples): 4 km north where its first turn
  // starts, then the middle of each of its 90 deg turns, where it heads north (at 81.3, 141.3,
  // 201.3 s: 14.91 km north 4.74 km east, 25.54 km north 35 m west, 36.18 km north 4.73 km
  // east), the end of its last turn (262.8 s: 47.11 km north, 42 m west), and 53.5 km north;
  // the east offsets evened to 4740 m and 0. The homing law crosses each turn point heading
  // north (the crossing course halves the 47 deg between the legs) and so flies an S of
  // +-38 deg of course at up to 39 deg of bank.
  return alignment_route({{4000.0, 0.0},
                          {14910.0, 4740.0},
                          {25540.0, 0.0},
                          {36180.0, 4740.0},
                          {47110.0, 0.0},
                          {53500.0, 0.0}});
}

}  // namespace navmc::aircraft
