/// @file autopilot.cpp
/// Waypoint guidance and the F-16 autopilot (see autopilot.hpp for the laws and their gains).

#include "aircraft/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Book control ranges (f16_model.hpp): the saturation limits.
constexpr double kElevatorMax_rad = 25.0 * units::kDeg_rad;
constexpr double kAileronMax_rad = 21.5 * units::kDeg_rad;
constexpr double kRudderMax_rad = 30.0 * units::kDeg_rad;

double wrap_pi(double a) { return std::remainder(a, 2.0 * kPi); }

/// `next` moved toward `target` by at most `max_step`; sets `limited` when held back.
double rate_limit(double target, double prev, double max_step, bool& limited) {
  const double d = target - prev;
  if (d > max_step) { limited = true; return prev + max_step; }
  if (d < -max_step) { limited = true; return prev - max_step; }
  return target;
}

/// `v` clipped to [lo, hi]; sets `clipped` when it was outside.
double clip(double v, double lo, double hi, bool& clipped) {
  if (v > hi) { clipped = true; return hi; }
  if (v < lo) { clipped = true; return lo; }
  return v;
}

/// [-] 3 sqrt(3) / 4, the peak of sin x - sin(2x)/2 (at x = 2 pi / 3): the wing rock's
/// normalization (kinematic_trajectory.hpp).
const double kWingRockPeak = 3.0 * std::sqrt(3.0) / 4.0;
/// [-] relative slack of "a whole number of wing rock periods" (kinematic_trajectory.cpp's).
constexpr double kWholePeriodsTol = 1e-9;

/// [periods] length of the smooth turn that takes out the wing rock's mean course offset at its
/// start and puts it back at its end (autopilot.hpp): 2 periods keep its bank below 2 deg for
/// the preset's +-20 deg.
constexpr double kWingRockRampPeriods = 2.0;

/// The quintic smootherstep S(u) = 6 u^5 - 15 u^4 + 10 u^3 on [0, 1] and its first three
/// derivatives (S', S'' vanish at 0 and 1), constant outside.
struct Smootherstep {
  double s = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
};
Smootherstep smootherstep(double u) {
  if (u <= 0.0) return {};
  if (u >= 1.0) return {1.0, 0.0, 0.0, 0.0};
  return {u * u * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u * u * (1.0 - u) * (1.0 - u),
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u), 60.0 * (1.0 + u * (-6.0 + 6.0 * u))};
}

/// The wing rock manoeuvre at a flight time (see autopilot.hpp): its bank, the bank's first two
/// time derivatives, and its course change, which the guidance discounts.
struct WingRockAt {
  bool active = false;        ///< inside (start_s, end_s) of a wing rock that is on
  double phi_rad = 0.0;       ///< [rad] φ_m = atan(u_m)
  double phi_rate_rps = 0.0;  ///< [rad/s] its rate
  double phi_acc_rps2 = 0.0;  ///< [rad/s^2] its acceleration
  double course_rad = 0.0;    ///< [rad] Δχ_m, the course change of a coordinated turn at φ_m
};

WingRockAt wing_rock_at(const WingRockConfig& c, double t_s, double va_mps) {
  WingRockAt r;
  if (c.bank_rad == 0.0 || !(t_s > c.start_s && t_s < c.end_s)) return r;
  r.active = true;
  const double tau = t_s - c.start_s, w0 = 2.0 * kPi / c.period_s, x = w0 * tau;
  const double sx = std::sin(x), s2x = std::sin(2.0 * x), cx = std::cos(x), c2x = std::cos(2.0 * x);
  // The ramp R = S(τ / T_r) S((D − τ) / T_r) and its first three time derivatives.
  const double Tr = kWingRockRampPeriods * c.period_s;
  const Smootherstep a = smootherstep(tau / Tr), b = smootherstep((c.end_s - t_s) / Tr);
  const double R = a.s * b.s;
  const double R1 = (a.s1 * b.s - a.s * b.s1) / Tr;
  const double R2 = (a.s2 * b.s - 2.0 * a.s1 * b.s1 + a.s * b.s2) / (Tr * Tr);
  const double R3 = (a.s3 * b.s - 3.0 * a.s2 * b.s1 + 3.0 * a.s1 * b.s2 - a.s * b.s3) / (Tr * Tr * Tr);
  // u_m = tan φ_m = (tan B / k) [sin x − sin(2x)/2 − (3/4) dR/dt / w0] and its time derivatives.
  const double tb = std::tan(c.bank_rad) / kWingRockPeak;
  const double u = tb * (sx - 0.5 * s2x - 0.75 * R1 / w0);
  const double u_d = tb * (w0 * (cx - c2x) - 0.75 * R2 / w0);
  const double u_dd = tb * (w0 * w0 * (2.0 * s2x - sx) - 0.75 * R3 / w0);
  const double d = 1.0 + u * u;
  r.phi_rad = std::atan(u);
  r.phi_rate_rps = u_d / d;
  r.phi_acc_rps2 = u_dd / d - 2.0 * u * u_d * u_d / (d * d);
  // Δχ_m = ∫ g0 u_m / V_a dt = g0 tan B / (k w0 V_a) [(3/4)(1 − R) − cos x + cos(2x)/4] (V_a held).
  r.course_rad = units::kStandardGravity * tb / (va_mps * w0) * (0.75 * (1.0 - R) - cx + 0.25 * c2x);
  return r;
}

void require_positive(double v, const char* field) {
  require(std::isfinite(v) && v > 0.0, std::string("autopilot.") + field, v, "must be finite and > 0");
}

}  // namespace

void AutopilotConfig::validate() const {
  require(std::isfinite(max_bank_rad) && max_bank_rad > 0.0 && max_bank_rad <= 80.0 * units::kDeg_rad, "autopilot.max_bank_rad",
          max_bank_rad, "must be in (0, 80 deg]");
  require(std::isfinite(max_load_factor) && max_load_factor > 1.0 && max_load_factor <= 9.0,
          "autopilot.max_load_factor", max_load_factor, "must be in (1, 9] g0 (level flight needs 1)");
  require(std::isfinite(min_load_factor) && min_load_factor < 1.0 && min_load_factor >= -3.0,
          "autopilot.min_load_factor", min_load_factor, "must be in [-3, 1) g0 (level flight needs 1)");
  require_positive(max_bank_rate_rps, "max_bank_rate_rps");
  require_positive(max_roll_rate_rps, "max_roll_rate_rps");
  require_positive(max_pitch_rate_rps, "max_pitch_rate_rps");
  require(std::isfinite(max_flight_path_rad) && max_flight_path_rad > 0.0 && max_flight_path_rad <= 60.0 * units::kDeg_rad,
          "autopilot.max_flight_path_rad", max_flight_path_rad, "must be in (0, 60 deg]");
  require_positive(max_speed_rate_mps2, "max_speed_rate_mps2");
  require_positive(elevator_rate_rps, "elevator_rate_rps");
  require_positive(aileron_rate_rps, "aileron_rate_rps");
  require_positive(rudder_rate_rps, "rudder_rate_rps");
  require_positive(wind_filter_time_s, "wind_filter_time_s");
  require_positive(terminal_time_s, "terminal_time_s");
  require(std::isfinite(crossing_accel_fraction) && crossing_accel_fraction >= 0.0 && crossing_accel_fraction <= 1.0,
          "autopilot.crossing_accel_fraction", crossing_accel_fraction, "must be in [0, 1]");
  require_positive(course_gain_rps, "course_gain_rps");
  require_positive(bank_reference_wn_rps, "bank_reference_wn_rps");
  require_positive(climb_filter_wn_rps, "climb_filter_wn_rps");
  require_positive(altitude_gain_rps, "altitude_gain_rps");
  require_positive(climb_angle_gain, "climb_angle_gain");
  require_positive(climb_integral_gain_rps, "climb_integral_gain_rps");
  require_positive(max_climb_integral_rad, "max_climb_integral_rad");
  require_positive(pitch_gain_rps, "pitch_gain_rps");
  require_positive(pitch_rate_gain_s, "pitch_rate_gain_s");
  require_positive(bank_gain_rps, "bank_gain_rps");
  require_positive(roll_rate_gain_s, "roll_rate_gain_s");
  require_positive(yaw_rate_gain_s, "yaw_rate_gain_s");
  require_positive(sideslip_gain, "sideslip_gain");
  require_positive(sideslip_integral_gain_rps, "sideslip_integral_gain_rps");
  require_positive(max_sideslip_integral_rad, "max_sideslip_integral_rad");
  require_positive(speed_gain_pmps, "speed_gain_pmps");
  require_positive(speed_integral_gain_pmps2, "speed_integral_gain_pmps2");
  require_positive(max_speed_integral, "max_speed_integral");
  require_positive(throttle_per_mps2, "throttle_per_mps2");
  const WingRockConfig& wr = wing_rock;
  require(std::isfinite(wr.bank_rad) && std::fabs(wr.bank_rad) < max_bank_rad, "autopilot.wing_rock.bank_rad",
          wr.bank_rad, "must be finite and below autopilot.max_bank_rad in magnitude (0 = off)");
  if (wr.bank_rad != 0.0) {
    require(std::isfinite(wr.period_s) && wr.period_s > 0.0, "autopilot.wing_rock.period_s", wr.period_s,
            "must be finite and > 0 [s]");
    require(std::isfinite(wr.start_s) && wr.start_s >= 0.0, "autopilot.wing_rock.start_s", wr.start_s,
            "must be finite and >= 0 [s]");
    const double cycles = (wr.end_s - wr.start_s) / wr.period_s;
    const double whole = std::round(cycles);
    require(std::isfinite(wr.end_s) && whole >= 1.0 && std::fabs(cycles - whole) <= kWholePeriodsTol * whole,
            "autopilot.wing_rock.end_s", wr.end_s,
            "must be start_s plus a whole number (>= 1) of period_s [s] (the bank ends at 0 with no rate)");
    // Its own peak bank rate, tan B (2 / (3 sqrt 3 / 4)) (2 pi / T) at the reversals, must be
    // one the roll-rate command can give.
    const double peak_rate = std::tan(std::fabs(wr.bank_rad)) * (2.0 / kWingRockPeak) * (2.0 * kPi / wr.period_s);
    if (!(peak_rate <= max_roll_rate_rps)) {
      throw ConfigError("autopilot.wing_rock.period_s", to_error_string(wr.period_s),
                        "gives a peak bank rate of " + to_error_string(peak_rate) +
                            " rad/s, beyond autopilot.max_roll_rate_rps = " + to_error_string(max_roll_rate_rps));
    }
  }
}

void validate_route(const std::vector<Waypoint>& route) {
  require(!route.empty(), "route", route.size(), "must have at least one waypoint");
  for (std::size_t i = 0; i < route.size(); ++i) {
    const std::string f = "route[" + std::to_string(i) + "]";
    const Waypoint& w = route[i];
    require(std::isfinite(w.pos.lat) && std::fabs(w.pos.lat) < 89.0 * units::kDeg_rad, f + ".pos.lat", w.pos.lat,
            "must be a latitude within 89 deg of the equator [rad]");
    require(std::isfinite(w.pos.lon), f + ".pos.lon", w.pos.lon, "must be finite [rad]");
    require(std::isfinite(w.pos.h) && w.pos.h >= -500.0 && w.pos.h <= 15240.0, f + ".pos.h", w.pos.h,
            "must be in [-500, 15240] m (the engine tables' altitudes)");
    require(std::isfinite(w.airspeed_mps) && w.airspeed_mps > 50.0 && w.airspeed_mps <= 1000.0,
            f + ".airspeed_mps", w.airspeed_mps, "must be in (50, 1000] m/s");
  }
}

Autopilot::Autopilot(const AutopilotConfig& cfg, std::vector<Waypoint> route, const RigidBodyState& x0,
                     const f16::Controls& trim)
    : cfg_(cfg), trim_(trim), last_(trim) {
  cfg_.validate();
  validate_route(route);
  legs_.resize(route.size());
  for (std::size_t i = 0; i < route.size(); ++i) {
    const earth::Lla& from = i == 0 ? x0.pos : route[i - 1].pos;
    Leg& L = legs_[i];
    L.r_wp_e = earth::ecef_from_lla(route[i].pos);
    L.C_e_n = earth::C_e_n(route[i].pos.lat, route[i].pos.lon);
    const Vec3 d = L.C_e_n * (earth::ecef_from_lla(from) - L.r_wp_e);
    L.length_m = std::hypot(d.x(), d.y());
    require(L.length_m >= 100.0, "route[" + std::to_string(i) + "].pos", L.length_m,
            "must be at least 100 m (horizontally) from the previous point [m]");
    L.dir_n = -d.x() / L.length_m;
    L.dir_e = -d.y() / L.length_m;
    L.h_from_m = from.h;
    L.h_to_m = route[i].pos.h;
    L.airspeed_mps = route[i].airspeed_mps;
  }
  // Crossing courses: between the leg's and the next one's, weighted so that each leg turns
  // through a share of the turn proportional to its length.
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    Leg& L = legs_[i];
    const double c_in = std::atan2(L.dir_e, L.dir_n);
    L.cross_course_rad = c_in;
    if (i + 1 < legs_.size()) {
      const Vec3 d = L.C_e_n * (legs_[i + 1].r_wp_e - L.r_wp_e);
      const double c_out = std::atan2(d.y(), d.x());
      const double w = L.length_m / (L.length_m + legs_[i + 1].length_m);
      // The minimum-energy path that starts along the leg and ends on course c_in + δ turns
      // with 4 V² δ / L at its end: keep that within a share of the bank-limited acceleration.
      const double a_max = units::kStandardGravity * std::tan(cfg_.max_bank_rad);
      const double d_max = cfg_.crossing_accel_fraction * a_max * L.length_m / (4.0 * L.airspeed_mps * L.airspeed_mps);
      const double offset = std::clamp(w * wrap_pi(c_out - c_in), -d_max, d_max);
      L.cross_course_rad = wrap_pi(c_in + offset);
    }
    L.sin_cross = std::sin(L.cross_course_rad);
    L.cos_cross = std::cos(L.cross_course_rad);
  }
  max_tan_bank_ = std::min(std::tan(cfg_.max_bank_rad), std::sqrt(cfg_.max_load_factor * cfg_.max_load_factor - 1.0));
  max_bank_cmd_rad_ = std::atan(max_tan_bank_);
  passes_.reserve(route.size());
}

Autopilot::Geometry Autopilot::geometry(std::size_t i, const Vec3& r_eb_e) const {
  const Leg& L = legs_[i];
  const Vec3 d = L.C_e_n * (r_eb_e - L.r_wp_e);
  Geometry g;
  g.north_m = d.x();
  g.east_m = d.y();
  g.along_m = d.x() * L.dir_n + d.y() * L.dir_e;
  g.lateral_m = -d.x() * L.dir_e + d.y() * L.dir_n;
  return g;
}

f16::Controls Autopilot::step(double t_s, const RigidBodyState& x, const AirData& air, double an_g, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw ConfigError("autopilot.dt_s", to_error_string(dt_s), "must be finite and > 0 [s]");
  }
  const double dt = dt_s;
  // Attitude from C_b_n (3-2-1: C(2,0) = −sin θ, C(2,1) = sin φ cos θ, C(2,2) = cos φ cos θ).
  const Mat3 C_b_n = x.q_b_n.toRotationMatrix();
  const double cth = std::max(std::hypot(C_b_n(2, 1), C_b_n(2, 2)), 1e-9);
  const double sphi = C_b_n(2, 1) / cth, cphi = C_b_n(2, 2) / cth;
  const double phi = std::atan2(C_b_n(2, 1), C_b_n(2, 2));
  const double theta = std::atan2(-C_b_n(2, 0), cth), tth = -C_b_n(2, 0) / cth;
  // Body rates: the inertial rates (what the gyros give; ω_ib − ω_nb = C_n_b (ω_ie + ω_en) is
  // below 1e-4 rad/s here; the pitch and yaw integrators absorb it).
  const double p = x.omega_ib_b.x(), q = x.omega_ib_b.y(), r = x.omega_ib_b.z();
  const Vec3 wind_n = x.v_eb_n - C_b_n * air.v_air_b;  // [m/s] steady wind plus gust
  if (!started_) wind_n_mps_ = wind_n;
  if (dt != wind_gain_dt_s_) {
    wind_gain_ = 1.0 - std::exp(-dt / cfg_.wind_filter_time_s);
    wind_gain_dt_s_ = dt;
  }
  wind_n_mps_ += wind_gain_ * (wind_n - wind_n_mps_);
  // Air velocity relative to the filtered wind: its speed and sideslip drive the speed and
  // yaw loops.
  const Vec3 v_air_b = C_b_n.transpose() * (x.v_eb_n - wind_n_mps_);
  const double va = std::max(v_air_b.norm(), 1.0);
  const double beta = std::asin(std::clamp(v_air_b.y() / va, -1.0, 1.0));
  const double vn = x.v_eb_n.x(), ve = x.v_eb_n.y();
  const double vg = std::max(std::hypot(vn, ve), 1.0);
  const double hdot = -x.v_eb_n.z();
  if (!started_) {
    started_ = true;
    // Trim angle of attack as pitch minus the air-relative climb angle (exact wings level,
    // and free of the gust in the first air data).
    alpha0_rad_ = theta - std::asin(std::clamp(hdot / std::max(air.vt_mps, 1.0), -1.0, 1.0));
    phi_ref_rad_ = phi;
    phi_ref_rate_rps_ = 0.0;
    hdot_ff_mps_ = hdot;
    hdot_ff_rate_mps2_ = 0.0;
    v_ref_mps_ = va;
    sin_gamma0_ = std::clamp(hdot / va, -1.0, 1.0);
    usage_.min_load_factor = usage_.max_load_factor = an_g;
  }

  // ---- guidance: the waypoint crossing and the target's geometry ----
  const std::size_t n = legs_.size();
  const Vec3 r_eb_e = earth::ecef_from_lla(x.pos);
  Geometry g;
  if (target_ < n) {
    g = geometry(target_, r_eb_e);
    if (prev_valid_ && prev_.along_m < 0.0 && g.along_m >= 0.0) {
      const double f = -prev_.along_m / (g.along_m - prev_.along_m);
      WaypointPass ps;
      ps.index = target_;
      ps.t_s = prev_t_s_ + f * (t_s - prev_t_s_);
      ps.lateral_m = prev_.lateral_m + f * (g.lateral_m - prev_.lateral_m);
      ps.vertical_m = prev_h_m_ + f * (x.pos.h - prev_h_m_) - legs_[target_].h_to_m;
      passes_.push_back(ps);
      ++target_;
      if (target_ < n) g = geometry(target_, r_eb_e);
    }
    prev_ = g;
    prev_t_s_ = t_s;
    prev_h_m_ = x.pos.h;
    prev_valid_ = target_ < n;
  }

  // The wing rock at t (inactive outside its window, and when off). The guidance is given the
  // velocity turned back by the manoeuvre's own course change Δχ_m (zero on average between its
  // ramps, autopilot.hpp), so that it does not fight the oscillation; what the flown oscillation
  // leaves it flies off like any other course error.
  const WingRockAt rock = wing_rock_at(cfg_.wing_rock, t_s, va);
  double vn_g = vn, ve_g = ve;  // [m/s] the ground velocity the guidance sees
  if (rock.active) {
    const double cd = std::cos(rock.course_rad), sd = std::sin(rock.course_rad);
    vn_g = vn * cd + ve * sd;
    ve_g = ve * cd - vn * sd;
  }

  // Lateral: the homing law toward the target's crossing line, or the last leg's course.
  double a_lat = 0.0;  // [m/s^2] horizontal acceleration commanded to the right of the track
  if (target_ < n) {
    const Leg& L = legs_[target_];
    const double range = std::hypot(g.north_m, g.east_m);
    const double y = -g.north_m * L.sin_cross + g.east_m * L.cos_cross;
    // sin and cos of the course relative to the crossing course, from the velocity
    const double sin_e = (ve_g * L.cos_cross - vn_g * L.sin_cross) / vg;
    const double cos_e = (vn_g * L.cos_cross + ve_g * L.sin_cross) / vg;
    const double s_e = cos_e >= 0.0 ? sin_e : std::copysign(1.0, sin_e);
    const double tgo = std::max(range / vg, cfg_.terminal_time_s);
    a_lat = -6.0 * y / (tgo * tgo) - 4.0 * vg * s_e / tgo;
  } else {
    const Leg& L = legs_.back();
    // course error c_last − χ from the cross and dot products of the leg and the velocity
    const double err = std::atan2(vn_g * L.dir_e - ve_g * L.dir_n, vn_g * L.dir_n + ve_g * L.dir_e);
    a_lat = vg * cfg_.course_gain_rps * err;
  }
  const double phi_cmd = std::atan(std::clamp(a_lat / units::kStandardGravity, -max_tan_bank_, max_tan_bank_));
  // Bank reference: critically damped second order, rate limited. A wing rock is added to its
  // command with its rate and acceleration as feedforward: the error then obeys the model's own
  // homogeneous equation from rest, so the reference follows it up to the Euler step's O(h)
  // error, within the rate limit.
  {
    const double wn = cfg_.bank_reference_wn_rps;
    const double acc =
        rock.active ? wn * wn * (phi_cmd + rock.phi_rad - phi_ref_rad_) +
                          2.0 * wn * (rock.phi_rate_rps - phi_ref_rate_rps_) + rock.phi_acc_rps2
                    : wn * wn * (phi_cmd - phi_ref_rad_) - 2.0 * wn * phi_ref_rate_rps_;
    phi_ref_rate_rps_ = std::clamp(phi_ref_rate_rps_ + acc * dt, -cfg_.max_bank_rate_rps, cfg_.max_bank_rate_rps);
    phi_ref_rad_ += phi_ref_rate_rps_ * dt;
    if (std::fabs(phi_ref_rad_) > max_bank_cmd_rad_) {
      phi_ref_rad_ = std::copysign(max_bank_cmd_rad_, phi_ref_rad_);
      phi_ref_rate_rps_ = 0.0;
    }
  }

  // Vertical: height profile along the leg; its climb rate, taken 2/ω_c ahead along the route
  // (the low-frequency delay of the critically damped filter), is the filtered feedforward.
  double h_ref = 0.0, hdot_prof = 0.0;
  {
    const double wn = cfg_.climb_filter_wn_rps;
    if (target_ < n) {
      const Leg& L = legs_[target_];
      const double f = std::clamp(1.0 + g.along_m / L.length_m, 0.0, 1.0);
      h_ref = L.h_from_m + f * (L.h_to_m - L.h_from_m);
      const double v_along = vn * L.dir_n + ve * L.dir_e;
      // Distance past the target of the look-ahead point, walked over the following legs.
      double past = g.along_m + v_along * 2.0 / wn;
      double slope = past < -L.length_m ? 0.0 : (L.h_to_m - L.h_from_m) / L.length_m;
      std::size_t j = target_ + 1;
      while (past >= 0.0 && j < n && past > legs_[j].length_m) past -= legs_[j++].length_m;
      if (past >= 0.0) slope = j < n ? (legs_[j].h_to_m - legs_[j].h_from_m) / legs_[j].length_m : 0.0;
      hdot_prof = slope * v_along;
    } else {
      h_ref = legs_.back().h_to_m;
    }
    const double acc = wn * wn * (hdot_prof - hdot_ff_mps_) - 2.0 * wn * hdot_ff_rate_mps2_;
    hdot_ff_rate_mps2_ += acc * dt;
    hdot_ff_mps_ += hdot_ff_rate_mps2_ * dt;
  }
  const double hdot_max = va * std::sin(cfg_.max_flight_path_rad);
  const double hdot_cmd = std::clamp(hdot_ff_mps_ + cfg_.altitude_gain_rps * (h_ref - x.pos.h), -hdot_max, hdot_max);
  const double gamma_cmd = std::asin(hdot_cmd / va);

  // Speed reference.
  const double v_target = target_ < n ? legs_[target_].airspeed_mps : legs_.back().airspeed_mps;
  const double v_prev = v_ref_mps_;
  v_ref_mps_ += std::clamp(v_target - v_ref_mps_, -cfg_.max_speed_rate_mps2 * dt, cfg_.max_speed_rate_mps2 * dt);
  const double vdot_ref = (v_ref_mps_ - v_prev) / dt;

  // ---- inner loops ----
  // [rad/s] coordinated turn rate of the bank (|φ| ≤ 70° in the formula)
  const double turn_rate = units::kStandardGravity * std::clamp(sphi / std::max(cphi, 1e-3), -2.75, 2.75) / va;
  const double q_turn = turn_rate * cth * sphi, r_turn = turn_rate * cth * cphi;

  // Pitch: attitude with pitch-rate damping; the pitch command is the climb angle plus the
  // trim angle of attack plus the climb integrator.
  const double climb_err = (hdot_cmd - hdot) / va;  // [rad] climb-angle error (small angles)
  const double theta_cmd = gamma_cmd + alpha0_rad_ + i_climb_rad_ + cfg_.climb_angle_gain * climb_err;
  const double q_cmd_raw = q_turn + cfg_.pitch_gain_rps * (theta_cmd - theta) / std::max(cphi, 0.5);
  const double q_lo = std::max(-cfg_.max_pitch_rate_rps, (cfg_.min_load_factor - cth * cphi) * units::kStandardGravity / va);
  const double q_hi = std::min(cfg_.max_pitch_rate_rps, (cfg_.max_load_factor - cth * cphi) * units::kStandardGravity / va);
  const double q_cmd = std::clamp(q_cmd_raw, q_lo, q_hi);
  const double el_raw = trim_.elevator_rad + cfg_.pitch_rate_gain_s * (q - q_cmd);

  // Roll: bank with roll-rate damping; the Euler bank rate inverted to a body roll rate.
  const double phidot_cmd = phi_ref_rate_rps_ + cfg_.bank_gain_rps * (phi_ref_rad_ - phi);
  const double p_cmd = std::clamp(phidot_cmd - tth * (q * sphi + r * cphi), -cfg_.max_roll_rate_rps,
                                  cfg_.max_roll_rate_rps);
  const double ail_raw = trim_.aileron_rad + cfg_.roll_rate_gain_s * (p - p_cmd);

  // Yaw: damper about the coordinated yaw rate, sideslip zeroing with integral.
  const double rud_raw = trim_.rudder_rad + cfg_.yaw_rate_gain_s * (r - r_turn) - cfg_.sideslip_gain * beta -
                         i_beta_rad_;

  // Speed: PI on airspeed with climb and acceleration feedforward.
  const double thr_raw = trim_.throttle +
                         cfg_.throttle_per_mps2 * (units::kStandardGravity * (hdot_cmd / va - sin_gamma0_) + vdot_ref) +
                         cfg_.speed_gain_pmps * (v_ref_mps_ - va) + i_speed_;

  // ---- surface rate limits and control ranges ----
  bool rate_limited = false, saturated = false;
  bool el_sat = false, thr_sat = false, rud_sat = false;
  f16::Controls u;
  u.elevator_rad = clip(rate_limit(el_raw, last_.elevator_rad, cfg_.elevator_rate_rps * dt, rate_limited),
                        -kElevatorMax_rad, kElevatorMax_rad, el_sat);
  u.aileron_rad = clip(rate_limit(ail_raw, last_.aileron_rad, cfg_.aileron_rate_rps * dt, rate_limited),
                       -kAileronMax_rad, kAileronMax_rad, saturated);
  u.rudder_rad = clip(rate_limit(rud_raw, last_.rudder_rad, cfg_.rudder_rate_rps * dt, rate_limited),
                      -kRudderMax_rad, kRudderMax_rad, rud_sat);
  u.throttle = clip(thr_raw, 0.0, 1.0, thr_sat);
  saturated = saturated || el_sat || rud_sat || thr_sat;

  // ---- integrators (conditional: frozen while their output is limited) ----
  const bool pitch_limited = q_cmd != q_cmd_raw || el_sat;
  if (!pitch_limited) {
    i_climb_rad_ = std::clamp(i_climb_rad_ + cfg_.climb_integral_gain_rps * climb_err * dt,
                              -cfg_.max_climb_integral_rad, cfg_.max_climb_integral_rad);
  }
  if (!rud_sat) {
    i_beta_rad_ = std::clamp(i_beta_rad_ + cfg_.sideslip_integral_gain_rps * beta * dt,
                             -cfg_.max_sideslip_integral_rad, cfg_.max_sideslip_integral_rad);
  }
  const double v_err = v_ref_mps_ - va;
  if (!thr_sat || (thr_raw > 1.0) != (v_err > 0.0)) {
    i_speed_ = std::clamp(i_speed_ + cfg_.speed_integral_gain_pmps2 * v_err * dt, -cfg_.max_speed_integral,
                          cfg_.max_speed_integral);
  }

  // ---- usage ----
  ++usage_.steps;
  if (saturated) ++usage_.saturated_steps;
  if (rate_limited) ++usage_.rate_limited_steps;
  usage_.max_abs_elevator_rad = std::max(usage_.max_abs_elevator_rad, std::fabs(u.elevator_rad));
  usage_.max_abs_aileron_rad = std::max(usage_.max_abs_aileron_rad, std::fabs(u.aileron_rad));
  usage_.max_abs_rudder_rad = std::max(usage_.max_abs_rudder_rad, std::fabs(u.rudder_rad));
  usage_.min_throttle = std::min(usage_.min_throttle, u.throttle);
  usage_.max_throttle = std::max(usage_.max_throttle, u.throttle);
  usage_.max_abs_bank_rad = std::max(usage_.max_abs_bank_rad, std::fabs(phi));
  usage_.max_load_factor = std::max(usage_.max_load_factor, an_g);
  usage_.min_load_factor = std::min(usage_.min_load_factor, an_g);
  usage_.max_abs_sideslip_rad = std::max(usage_.max_abs_sideslip_rad, std::fabs(air.beta_rad));
  last_ = u;
  return u;
}

const std::vector<WaypointPass>& Autopilot::passes() const { return passes_; }
bool Autopilot::route_complete() const { return target_ >= legs_.size(); }
std::size_t Autopilot::target() const { return target_; }
const ControlUsage& Autopilot::usage() const { return usage_; }

}  // namespace navmc::aircraft
