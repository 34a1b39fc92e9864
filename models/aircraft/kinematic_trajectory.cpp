#include "aircraft/kinematic_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "core/error.hpp"

namespace navmc::aircraft {
namespace {

constexpr double kPi = std::numbers::pi;
/// [-] peak of sin x (1 - cos x) = sin x - sin(2x)/2, at x = 2 pi / 3: the normalization of the
/// weave's heading and of the wing rock's heading rate.
const double kWeavePeak = 3.0 * std::sqrt(3.0) / 4.0;
/// [s] step of the central difference of the Coriolis/transport/gravity part of f along the
/// trajectory tangent. Exact for its quadratic velocity dependence; the position dependence
/// contributes < 1e-12 m/s^3 truncation, and rounding (|f| ~ 10 m/s^2, eps 1e-16) ~ 1e-13.
constexpr double kTangentStep_s = 0.01;
/// [s] slack when comparing a time given in seconds against the ns grid.
constexpr double kTimeSlack_s = 1e-9;
/// [-] relative slack of "a whole number of weave periods".
constexpr double kWholePeriodsTol = 1e-9;
/// [rad] largest angle of attack accepted; beyond stall for any fixed-wing aircraft.
constexpr double kMaxAbsAlpha_rad = 0.5;

std::string leg_field(std::size_t i, const char* name) {
  return "legs[" + std::to_string(i) + "]." + name;
}

/// A short number for rule text (the ConfigError value itself carries full precision).
std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

[[noreturn]] void fail(const std::string& field, double value, const std::string& rule) {
  throw ConfigError(field, to_error_string(value), rule);
}

bool finite(double x) { return std::isfinite(x); }

// Quintic smootherstep S(s) = 6 s^5 - 15 s^4 + 10 s^3 on [0, 1], its derivatives and its
// integral I(s) = int_0^s S = s^6 - 3 s^5 + 5/2 s^4 (I(1) = 1/2).
double S(double s) { return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)); }
double S_d(double s) { return 30.0 * s * s * (1.0 - s) * (1.0 - s); }
double S_dd(double s) { return 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s); }
double S_int(double s) { return s * s * s * s * (2.5 + s * (-3.0 + s)); }

/// x0 + dx S(tau / T) with its first two time derivatives (x0 before, x0 + dx after).
void transition(double tau, double x0, double dx, double T, double& x, double& x_d, double& x_dd) {
  x_d = 0.0;
  x_dd = 0.0;
  if (dx == 0.0 || tau >= T) {
    x = x0 + dx;
  } else if (tau <= 0.0) {
    x = x0;
  } else {
    const double s = tau / T;
    x = x0 + dx * S(s);
    x_d = dx * S_d(s) / T;
    x_dd = dx * S_dd(s) / (T * T);
  }
}

/// Curvilinear position rate [rad/s, rad/s, m/s] (Groves eq. 5.56).
Vec3 position_rate(const earth::Lla& p, const Vec3& v_eb_n) {
  const earth::Radii R = earth::radii(p.lat);
  return Vec3(v_eb_n.x() / (R.meridian + p.h),
              v_eb_n.y() / ((R.transverse + p.h) * std::cos(p.lat)),
              -v_eb_n.z());
}

/// The non-kinematic part of the specific force: (2 omega_ie_n + omega_en_n) x v - g_n.
Vec3 earth_terms(const earth::Lla& p, const Vec3& v_eb_n) {
  return (2.0 * earth::omega_ie_n(p.lat) + earth::omega_en_n(p, v_eb_n)).cross(v_eb_n) -
         earth::gravity_n(p.lat, p.h);
}

earth::Lla lla_step(const earth::Lla& p, const Vec3& d) {
  return earth::Lla{p.lat + d.x(), p.lon + d.y(), p.h + d.z()};
}

}  // namespace

// ------------------------------------------------------------------------------------
// validate

void KinematicTrajectoryConfig::validate() const {
  // Limits first: the other rules refer to them.
  require(finite(max_bank_rad) && max_bank_rad > 0.0 && max_bank_rad < kPi / 2, "max_bank_rad",
          max_bank_rad, "must be in (0, pi/2)");
  require(finite(max_load_factor) && max_load_factor > 1.0, "max_load_factor", max_load_factor,
          "must be finite and > 1");
  require(finite(min_load_factor) && min_load_factor > 0.0 && min_load_factor < 1.0,
          "min_load_factor", min_load_factor, "must be in (0, 1)");
  require(finite(min_speed_mps) && min_speed_mps > 0.0, "min_speed_mps", min_speed_mps,
          "must be finite and > 0");
  require(finite(max_abs_gamma_rad) && max_abs_gamma_rad > 0.0 && max_abs_gamma_rad < kPi / 2,
          "max_abs_gamma_rad", max_abs_gamma_rad, "must be in (0, pi/2)");
  require(finite(max_abs_lat_rad) && max_abs_lat_rad > 0.0 && max_abs_lat_rad < kPi / 2,
          "max_abs_lat_rad", max_abs_lat_rad, "must be in (0, pi/2)");
  require(finite(integration_step_s) && integration_step_s > 0.0 && integration_step_s <= 1.0,
          "integration_step_s", integration_step_s, "must be in (0, 1] s");
  require(finite(check_step_s) && check_step_s > 0.0 && check_step_s <= 1.0, "check_step_s",
          check_step_s, "must be in (0, 1] s");
  require(finite(alpha_rad) && std::abs(alpha_rad) <= kMaxAbsAlpha_rad, "alpha_rad", alpha_rad,
          "must be finite with |alpha| <= 0.5 rad");

  require(finite(start.pos.lat) && std::abs(start.pos.lat) <= max_abs_lat_rad, "start.pos.lat",
          start.pos.lat, "must be finite with |lat| <= max_abs_lat_rad");
  require(finite(start.pos.lon), "start.pos.lon", start.pos.lon, "must be finite");
  require(finite(start.pos.h), "start.pos.h", start.pos.h, "must be finite");
  require(finite(start.heading_rad), "start.heading_rad", start.heading_rad, "must be finite");
  require(finite(start.speed_mps) && start.speed_mps >= min_speed_mps, "start.speed_mps",
          start.speed_mps, "must be finite and >= min_speed_mps (> 0)");
  require(finite(start.gamma_rad) && std::abs(start.gamma_rad) < max_abs_gamma_rad,
          "start.gamma_rad", start.gamma_rad, "must be finite with |gamma| < max_abs_gamma_rad");

  require(!legs.empty(), "legs", legs.size(), "must contain at least one leg");

  for (std::size_t i = 0; i < legs.size(); ++i) {
    const Leg& L = legs[i];
    const auto F = [i](const char* name) { return leg_field(i, name); };
    const bool turn = L.heading == HeadingManeuver::turn;
    const bool weave = L.heading == HeadingManeuver::weave;
    const bool wing_rock = L.heading == HeadingManeuver::wing_rock;

    // Duration.
    require(finite(L.duration_s) && (turn ? L.duration_s >= 0.0 : L.duration_s > 0.0),
            F("duration_s"), L.duration_s,
            turn ? "must be finite and >= 0 (0 = the turn's own length)" : "must be finite and > 0");
    if (L.duration_s > 0.0) (void)ticks_from_seconds(L.duration_s, F("duration_s"));

    // Turn fields.
    if (turn) {
      require(finite(L.heading_change_rad) && L.heading_change_rad != 0.0, F("heading_change_rad"),
              L.heading_change_rad, "must be finite and non-zero for a turn");
      if (L.turn_rate_rps.has_value() == L.bank_rad.has_value()) {
        throw ConfigError(F("turn_rate_rps"), L.turn_rate_rps ? to_error_string(*L.turn_rate_rps) : "unset",
                          "a turn needs exactly one of turn_rate_rps and bank_rad");
      }
      if (L.turn_rate_rps) {
        require(finite(*L.turn_rate_rps) && *L.turn_rate_rps > 0.0, F("turn_rate_rps"),
                *L.turn_rate_rps, "must be finite and > 0 (the sign of heading_change_rad turns)");
      }
      if (L.bank_rad) {
        require(finite(*L.bank_rad) && *L.bank_rad > 0.0 && *L.bank_rad <= max_bank_rad,
                F("bank_rad"), *L.bank_rad, "must be in (0, max_bank_rad]");
      }
      require(finite(L.ramp_s) && L.ramp_s > 0.0, F("ramp_s"), L.ramp_s,
              "must be finite and > 0 (the turn rate must ramp in and out smoothly)");
      if (L.turn_rate_rps) {
        const double max_ramp_s = std::abs(L.heading_change_rad) / *L.turn_rate_rps;
        if (!(L.ramp_s <= max_ramp_s)) {
          fail(F("ramp_s"), L.ramp_s,
               "must be <= |heading_change_rad| / turn rate = " + fmt(max_ramp_s) +
                   " s (each ramp turns through rate * ramp_s / 2)");
        }
        const double turn_s = max_ramp_s + L.ramp_s;
        if (L.duration_s > 0.0 && L.duration_s + kTimeSlack_s < turn_s) {
          fail(F("duration_s"), L.duration_s,
               "must be 0 or >= the turn's own length " + fmt(turn_s) + " s");
        }
      }
    } else {
      require(L.heading_change_rad == 0.0, F("heading_change_rad"), L.heading_change_rad,
              "is used by turn legs only and must stay 0");
      if (L.turn_rate_rps) fail(F("turn_rate_rps"), *L.turn_rate_rps, "is used by turn legs only");
      if (L.bank_rad) fail(F("bank_rad"), *L.bank_rad, "is used by turn legs only");
    }

    // Weave and wing rock fields: a signed amplitude below its limit, a period, whole periods.
    const auto periodic = [&](bool used, const char* name, const char* amplitude_field, double amplitude,
                              double limit, const char* limit_text, const char* period_field, double period) {
      if (!used) {
        const std::string rule = std::string("is used by ") + name + " legs only and must stay 0";
        require(amplitude == 0.0, F(amplitude_field), amplitude, rule.c_str());
        require(period == 0.0, F(period_field), period, rule.c_str());
        return;
      }
      require(finite(amplitude) && amplitude != 0.0 && std::abs(amplitude) < limit, F(amplitude_field), amplitude,
              (std::string("must be finite, non-zero and below ") + limit_text + " in magnitude").c_str());
      require(finite(period) && period > 0.0, F(period_field), period, "must be finite and > 0");
      const double cycles = L.duration_s / period;
      const double whole = std::round(cycles);
      require(whole >= 1.0 && std::abs(cycles - whole) <= kWholePeriodsTol * whole, F("duration_s"), L.duration_s,
              (std::string("must be a whole number (>= 1) of ") + period_field).c_str());
    };
    periodic(weave, "weave", "weave_amplitude_rad", L.weave_amplitude_rad, kPi / 2, "pi/2", "weave_period_s",
             L.weave_period_s);
    periodic(wing_rock, "wing_rock", "wing_rock_bank_rad", L.wing_rock_bank_rad, max_bank_rad, "max_bank_rad",
             "wing_rock_period_s", L.wing_rock_period_s);

    // Vertical and speed targets.
    if (L.gamma_rad) {
      require(finite(*L.gamma_rad) && std::abs(*L.gamma_rad) < max_abs_gamma_rad, F("gamma_rad"),
              *L.gamma_rad, "must be finite with |gamma| < max_abs_gamma_rad");
    }
    require(finite(L.gamma_ramp_s) && L.gamma_ramp_s >= 0.0, F("gamma_ramp_s"), L.gamma_ramp_s,
            "must be finite and >= 0 (0 = the whole leg)");
    if (L.duration_s > 0.0 && L.gamma_ramp_s > L.duration_s + kTimeSlack_s) {
      fail(F("gamma_ramp_s"), L.gamma_ramp_s, "must not exceed the leg's duration " + fmt(L.duration_s) + " s");
    }
    if (L.speed_mps) {
      require(finite(*L.speed_mps) && *L.speed_mps >= min_speed_mps, F("speed_mps"), *L.speed_mps,
              "must be finite and >= min_speed_mps (> 0)");
    }
    require(finite(L.speed_ramp_s) && L.speed_ramp_s >= 0.0, F("speed_ramp_s"), L.speed_ramp_s,
            "must be finite and >= 0 (0 = the whole leg)");
    if (L.duration_s > 0.0 && L.speed_ramp_s > L.duration_s + kTimeSlack_s) {
      fail(F("speed_ramp_s"), L.speed_ramp_s, "must not exceed the leg's duration " + fmt(L.duration_s) + " s");
    }
  }
}

// ------------------------------------------------------------------------------------
// construction and feasibility

KinematicTrajectory::KinematicTrajectory(KinematicTrajectoryConfig cfg) : cfg_(std::move(cfg)) {
  cfg_.validate();
  const std::size_t n_legs = cfg_.legs.size();
  seg_.reserve(n_legs);
  leg_start_.reserve(n_legs + 1);
  leg_start_.push_back(0);

  constexpr double kInf = std::numeric_limits<double>::infinity();
  envelope_ = FlightEnvelope{0.0, 0.0, kInf, kInf, 0.0, 0.0};

  double psi = cfg_.start.heading_rad, speed = cfg_.start.speed_mps, gamma = cfg_.start.gamma_rad;
  earth::Lla pos = cfg_.start.pos;
  Vec3 comp = Vec3::Zero();
  Ticks t0 = 0;

  for (std::size_t i = 0; i < n_legs; ++i) {
    const Leg& L = cfg_.legs[i];
    const auto F = [i](const char* name) { return leg_field(i, name); };
    Segment s;
    s.t0_s = to_seconds(t0);
    s.heading = L.heading;
    s.psi0_rad = psi;
    Ticks len = L.duration_s > 0.0 ? ticks_from_seconds(L.duration_s, F("duration_s")) : 0;

    if (L.heading == HeadingManeuver::turn) {
      double rate_rps = 0.0;
      if (L.turn_rate_rps) {
        rate_rps = *L.turn_rate_rps;
      } else {
        // Level coordinated turn at the entry speed: psi_dot = g tan(bank) / V.
        const double g = earth::gravity_n(pos.lat, pos.h).norm();
        rate_rps = g * std::tan(*L.bank_rad) / speed;
      }
      const double plateau_plus_ramp_s = std::abs(L.heading_change_rad) / rate_rps;
      if (!(L.ramp_s <= plateau_plus_ramp_s)) {
        fail(F("ramp_s"), L.ramp_s,
             "must be <= |heading_change_rad| / turn rate = " + fmt(plateau_plus_ramp_s) +
                 " s (each ramp turns through rate * ramp_s / 2)");
      }
      s.turn_rate_rps = std::copysign(rate_rps, L.heading_change_rad);
      s.ramp_s = L.ramp_s;
      s.turn_s = plateau_plus_ramp_s + L.ramp_s;
      s.heading_change_rad = L.heading_change_rad;
      if (len == 0) {
        // Rounded up to the next ns (a rounding residue below 1e-3 ns does not count).
        len = static_cast<Ticks>(std::ceil(s.turn_s * 1e9 - 1e-3));
      } else if (to_seconds(len) + kTimeSlack_s < s.turn_s) {
        fail(F("duration_s"), L.duration_s, "must be 0 or >= the turn's own length " + fmt(s.turn_s) + " s");
      }
      psi += L.heading_change_rad;
    } else if (L.heading == HeadingManeuver::weave) {
      s.weave_k_rad = L.weave_amplitude_rad / kWeavePeak;
      s.weave_w_rps = 2.0 * kPi / L.weave_period_s;
    } else if (L.heading == HeadingManeuver::wing_rock) {
      // Peak heading rate of a level coordinated turn at the peak bank, at the entry:
      // Omega = g tan(B) / V (signed with B), normalized by the waveform's peak.
      const double g = earth::gravity_n(pos.lat, pos.h).norm();
      s.wing_rock_rate_rps = g * std::tan(L.wing_rock_bank_rad) / speed / kWeavePeak;
      s.wing_rock_w_rps = 2.0 * kPi / L.wing_rock_period_s;
    }
    const double len_s = to_seconds(len);

    // Speed and gamma transitions (0 = over the whole leg): start value, change, ramp length.
    const auto transition = [&](const std::optional<double>& target, double ramp_in, const char* ramp_field,
                                double& current, double& start, double& change, double& ramp) {
      start = current;
      if (!target) return;
      change = *target - current;
      ramp = ramp_in > 0.0 ? ramp_in : len_s;
      if (ramp > len_s + kTimeSlack_s) {
        fail(F(ramp_field), ramp_in, "must not exceed the leg's length " + fmt(len_s) + " s");
      }
      current = *target;
    };
    transition(L.speed_mps, L.speed_ramp_s, "speed_ramp_s", speed, s.speed0_mps, s.dspeed_mps, s.speed_ramp_s);
    transition(L.gamma_rad, L.gamma_ramp_s, "gamma_ramp_s", gamma, s.gamma0_rad, s.dgamma_rad, s.gamma_ramp_s);
    seg_.push_back(s);
    const Ticks t1 = t0 + len;
    leg_start_.push_back(t1);

    // The leg field blamed for a bank or load-factor violation, and its value.
    std::string blame;
    double blame_value = 0.0;
    if (L.heading == HeadingManeuver::turn) {
      blame = L.turn_rate_rps ? F("turn_rate_rps") : F("bank_rad");
      blame_value = L.turn_rate_rps ? *L.turn_rate_rps : *L.bank_rad;
    } else if (L.heading == HeadingManeuver::weave) {
      blame = F("weave_amplitude_rad");
      blame_value = L.weave_amplitude_rad;
    } else if (L.heading == HeadingManeuver::wing_rock) {
      blame = F("wing_rock_bank_rad");
      blame_value = L.wing_rock_bank_rad;
    } else if (L.gamma_rad) {
      blame = F("gamma_ramp_s");
      blame_value = L.gamma_ramp_s;
    } else if (L.speed_mps) {
      blame = F("speed_ramp_s");
      blame_value = L.speed_ramp_s;
    } else {
      blame = F("duration_s");
      blame_value = L.duration_s;
    }
    // A push-over below min_load_factor is caused by the gamma transition when there is one.
    const std::string low_n_blame = L.gamma_rad ? F("gamma_ramp_s") : blame;
    const double low_n_value = L.gamma_rad ? L.gamma_ramp_s : blame_value;

    // Feasibility scan over [t0, t1] with RK4 position integration.
    const double t0_s = to_seconds(t0), t1_s = to_seconds(t1);
    const auto steps = static_cast<long>(std::max(1.0, std::ceil((t1_s - t0_s) / cfg_.check_step_s)));
    const double h_s = (t1_s - t0_s) / static_cast<double>(steps);
    for (long j = 0; j <= steps; ++j) {
      const double t_s = j == steps ? t1_s : t0_s + static_cast<double>(j) * h_s;
      const State x = state(t_s, pos);
      const auto at = [t_s] { return " at t = " + fmt(t_s) + " s"; };  // only on failure
      if (!(std::abs(x.bank_rad) <= cfg_.max_bank_rad)) {
        fail(blame, blame_value,
             "realized bank " + fmt(x.bank_rad / kDeg_rad) + " deg" + at() + " exceeds max_bank_rad = " +
                 fmt(cfg_.max_bank_rad / kDeg_rad) + " deg");
      }
      if (!(x.load_factor <= cfg_.max_load_factor)) {
        fail(blame, blame_value,
             "realized load factor " + fmt(x.load_factor) + at() + " exceeds max_load_factor = " +
                 fmt(cfg_.max_load_factor));
      }
      if (!(x.load_factor >= cfg_.min_load_factor)) {
        fail(low_n_blame, low_n_value,
             "realized load factor " + fmt(x.load_factor) + at() + " is below min_load_factor = " +
                 fmt(cfg_.min_load_factor) + " (bank undefined near 0 g)");
      }
      if (!(std::abs(pos.lat) <= cfg_.max_abs_lat_rad)) {
        fail(F("duration_s"), L.duration_s,
             "the flight reaches latitude " + fmt(pos.lat / kDeg_rad) + " deg" + at() +
                 ", beyond max_abs_lat_rad");
      }
      const double V = x.v_eb_n.norm();
      envelope_.max_abs_bank_rad = std::max(envelope_.max_abs_bank_rad, std::abs(x.bank_rad));
      envelope_.max_load_factor = std::max(envelope_.max_load_factor, x.load_factor);
      envelope_.min_load_factor = std::min(envelope_.min_load_factor, x.load_factor);
      envelope_.min_speed_mps = std::min(envelope_.min_speed_mps, V);
      envelope_.max_speed_mps = std::max(envelope_.max_speed_mps, V);
      envelope_.max_abs_gamma_rad =
          std::max(envelope_.max_abs_gamma_rad, std::abs(std::asin(-x.v_eb_n.z() / V)));
      if (j < steps) rk4_step(t_s, j + 1 == steps ? t1_s - t_s : h_s, pos, comp);
    }
    t0 = t1;
  }
}

// ------------------------------------------------------------------------------------
// evaluation

KinematicTrajectory::Profile KinematicTrajectory::profile(double t_s) const {
  // The last segment whose start is <= t (the first one for t < 0).
  auto it = std::upper_bound(seg_.begin(), seg_.end(), t_s,
                             [](double t, const Segment& s) { return t < s.t0_s; });
  const Segment& s = it == seg_.begin() ? seg_.front() : *(it - 1);
  const double tau = t_s - s.t0_s;

  Profile p;
  transition(tau, s.speed0_mps, s.dspeed_mps, s.speed_ramp_s, p.V, p.V_d, p.V_dd);
  transition(tau, s.gamma0_rad, s.dgamma_rad, s.gamma_ramp_s, p.g, p.g_d, p.g_dd);

  p.psi = s.psi0_rad;
  switch (s.heading) {
    case HeadingManeuver::hold:
      break;
    case HeadingManeuver::turn: {
      const double r = s.turn_rate_rps, Tr = s.ramp_s, Tt = s.turn_s;
      if (tau <= 0.0) {
        // entry heading
      } else if (tau < Tr) {  // roll-in: psi_dot = r S(tau / Tr)
        const double u = tau / Tr;
        p.psi = s.psi0_rad + r * Tr * S_int(u);
        p.psi_d = r * S(u);
        p.psi_dd = r * S_d(u) / Tr;
      } else if (tau <= Tt - Tr) {  // steady rate
        p.psi = s.psi0_rad + r * (tau - 0.5 * Tr);
        p.psi_d = r;
      } else if (tau < Tt) {  // roll-out: psi_dot = r S((Tt - tau) / Tr), mirrored roll-in
        const double u = (Tt - tau) / Tr;
        p.psi = s.psi0_rad + s.heading_change_rad - r * Tr * S_int(u);
        p.psi_d = r * S(u);
        p.psi_dd = -r * S_d(u) / Tr;
      } else {
        p.psi = s.psi0_rad + s.heading_change_rad;
      }
      break;
    }
    case HeadingManeuver::weave: {
      const double x = s.weave_w_rps * tau, k = s.weave_k_rad, w = s.weave_w_rps;
      const double sx = std::sin(x), s2x = std::sin(2.0 * x);
      p.psi = s.psi0_rad + k * (sx - 0.5 * s2x);
      p.psi_d = k * w * (std::cos(x) - std::cos(2.0 * x));
      p.psi_dd = k * w * w * (2.0 * s2x - sx);
      break;
    }
    case HeadingManeuver::wing_rock: {
      // psi_dot = r (sin x - sin(2x)/2), r = Omega / (3 sqrt 3 / 4); psi its integral from 0.
      const double x = s.wing_rock_w_rps * tau, r = s.wing_rock_rate_rps, w = s.wing_rock_w_rps;
      const double cx = std::cos(x), c2x = std::cos(2.0 * x);
      p.psi = s.psi0_rad + (r / w) * (0.75 - cx + 0.25 * c2x);
      p.psi_d = r * (std::sin(x) - 0.5 * std::sin(2.0 * x));
      p.psi_dd = r * w * (cx - c2x);
      break;
    }
  }
  return p;
}

KinematicTrajectory::State KinematicTrajectory::state(double t_s, const earth::Lla& pos) const {
  const Profile p = profile(t_s);
  const double cg = std::cos(p.g), sg = std::sin(p.g);
  const double cp = std::cos(p.psi), sp = std::sin(p.psi);

  // Velocity direction and the wings-level wind frame (y0 right wing, z0 "down").
  const Vec3 u(cg * cp, cg * sp, -sg);
  const Vec3 y0(-sp, cp, 0.0);
  const Vec3 z0(sg * cp, sg * sp, cg);
  const Vec3 horiz(cp, sp, 0.0);  // = cg u + sg z0
  const Vec3 u_d = p.psi_d * cg * y0 - p.g_d * z0;
  const Vec3 y0_d = -p.psi_d * horiz;
  const Vec3 z0_d = p.g_d * u + p.psi_d * sg * y0;
  const Vec3 u_dd = (p.psi_dd * cg - p.psi_d * p.g_d * sg) * y0 + p.psi_d * cg * y0_d -
                    p.g_dd * z0 - p.g_d * z0_d;

  State x;
  x.v_eb_n = p.V * u;
  x.a_eb_n = p.V_d * u + p.V * u_d;
  const Vec3 a_d = p.V_dd * u + 2.0 * p.V_d * u_d + p.V * u_dd;

  // Specific force and its rate (Groves eq. 5.54 rearranged).
  const Vec3 f_n = x.a_eb_n + earth_terms(pos, x.v_eb_n);
  const Vec3 dp = kTangentStep_s * position_rate(pos, x.v_eb_n);
  const Vec3 dv = kTangentStep_s * x.a_eb_n;
  const Vec3 earth_d = (earth_terms(lla_step(pos, dp), x.v_eb_n + dv) -
                        earth_terms(lla_step(pos, -dp), x.v_eb_n - dv)) /
                       (2.0 * kTangentStep_s);
  const Vec3 f_d = a_d + earth_d;

  // Bank mu = atan2(f . y0, -f . z0) and its rate.
  const double s = f_n.dot(y0), c = -f_n.dot(z0);
  const double s_d = f_d.dot(y0) + f_n.dot(y0_d);
  const double c_d = -(f_d.dot(z0) + f_n.dot(z0_d));
  const double r2 = s * s + c * c;
  const double mu = std::atan2(s, c);
  const double mu_d = (c * s_d - s * c_d) / r2;
  x.bank_rad = mu;
  x.load_factor = std::sqrt(r2) / earth::gravity_n(pos.lat, pos.h).norm();

  // C_b_n = Rz(psi) Ry(gamma) Rx(mu) Ry(alpha); 3-2-1 Euler rates in the wind frame.
  const double cm = std::cos(mu), sm = std::sin(mu);
  const Vec3 omega_nw_w(mu_d - p.psi_d * sg, p.g_d * cm + p.psi_d * sm * cg,
                        -p.g_d * sm + p.psi_d * cm * cg);
  const double ca = std::cos(cfg_.alpha_rad), sa = std::sin(cfg_.alpha_rad);
  x.omega_nb_b = Vec3(ca * omega_nw_w.x() - sa * omega_nw_w.z(), omega_nw_w.y(),
                      sa * omega_nw_w.x() + ca * omega_nw_w.z());
  x.q_b_n = Quat(Eigen::AngleAxisd(p.psi, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(p.g, Vec3::UnitY())) *
            Quat(Eigen::AngleAxisd(mu, Vec3::UnitX())) *
            Quat(Eigen::AngleAxisd(cfg_.alpha_rad, Vec3::UnitY()));
  x.q_b_n.normalize();
  return x;
}

void KinematicTrajectory::rk4_step(double t_s, double h_s, earth::Lla& pos, Vec3& comp) const {
  const auto rate = [this](double t, const earth::Lla& p) {
    const Profile pr = profile(t);
    const double cg = std::cos(pr.g);
    const Vec3 v(pr.V * cg * std::cos(pr.psi), pr.V * cg * std::sin(pr.psi), -pr.V * std::sin(pr.g));
    return position_rate(p, v);
  };
  const Vec3 k1 = rate(t_s, pos);
  const Vec3 k2 = rate(t_s + 0.5 * h_s, lla_step(pos, 0.5 * h_s * k1));
  const Vec3 k3 = rate(t_s + 0.5 * h_s, lla_step(pos, 0.5 * h_s * k2));
  const Vec3 k4 = rate(t_s + h_s, lla_step(pos, h_s * k3));
  const Vec3 inc = (h_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  // Kahan summation: comp carries the low-order part lost in each addition.
  double* x[3] = {&pos.lat, &pos.lon, &pos.h};
  for (int i = 0; i < 3; ++i) {
    const double y = inc[i] - comp[i];
    const double t = *x[i] + y;
    comp[i] = (t - *x[i]) - y;
    *x[i] = t;
  }
}

std::vector<TruthSample> KinematicTrajectory::sample(Ticks period) const {
  require(period > 0, "period_ns", period, "must be > 0");
  require(duration() % period == 0, "period_ns", period, "must divide the trajectory duration exactly");
  const Ticks n = duration() / period;
  const double period_s = to_seconds(period);
  const auto sub = static_cast<long>(std::max(1.0, std::ceil(period_s / cfg_.integration_step_s - 1e-9)));
  const double h_s = period_s / static_cast<double>(sub);

  std::vector<TruthSample> out;
  out.reserve(static_cast<std::size_t>(n) + 1);
  earth::Lla pos = cfg_.start.pos;
  Vec3 comp = Vec3::Zero();
  for (Ticks k = 0; k <= n; ++k) {
    const Ticks t = k * period;
    const double t_s = to_seconds(t);
    const State x = state(t_s, pos);
    TruthSample ts;
    ts.t = t;
    ts.pva.pos = pos;
    ts.pva.v_eb_n = x.v_eb_n;
    ts.pva.q_b_n = x.q_b_n;
    ts.a_eb_n = x.a_eb_n;
    ts.omega_nb_b = x.omega_nb_b;
    out.push_back(ts);
    if (k == n) break;
    for (long j = 0; j < sub; ++j) rk4_step(t_s + static_cast<double>(j) * h_s, h_s, pos, comp);
  }
  return out;
}

// ------------------------------------------------------------------------------------
// presets

KinematicTrajectoryConfig paper_weave_north() {
  KinematicTrajectoryConfig c;
  c.start.pos = earth::Lla{37.5665 * kDeg_rad, 126.9780 * kDeg_rad, 3048.0};  // Seoul, 10,000 ft
  c.start.heading_rad = 0.0;
  c.start.speed_mps = 200.0;
  c.start.gamma_rad = 0.0;
  c.legs = {
      Leg{.duration_s = 10.0, .gamma_rad = 1.5 * kDeg_rad},  // ease into the climb
      Leg{.duration_s = 80.0,
          .heading = HeadingManeuver::weave,
          .weave_amplitude_rad = -10.0 * kDeg_rad,  // left first, then right
          .weave_period_s = 40.0},
      Leg{.duration_s = 10.0, .gamma_rad = 0.0},  // level off
  };
  return c;
}

namespace {

/// The start of the alignment presets: paper_weave_north's (Seoul, 10,000 ft, north, 200 m/s, level).
KinematicTrajectoryConfig alignment_start() {
  KinematicTrajectoryConfig c;
  c.start.pos = earth::Lla{37.5665 * kDeg_rad, 126.9780 * kDeg_rad, 3048.0};
  c.start.heading_rad = 0.0;
  c.start.speed_mps = 200.0;
  c.start.gamma_rad = 0.0;
  return c;
}

/// A level coordinated turn through `change_rad` at 30 deg of bank, held to `duration_s`.
Leg s_turn(double change_rad, double duration_s) {
  return Leg{.duration_s = duration_s,
             .heading = HeadingManeuver::turn,
             .heading_change_rad = change_rad,
             .bank_rad = 30.0 * kDeg_rad,
             .ramp_s = 3.0};
}

}  // namespace

KinematicTrajectoryConfig alignment_straight() {
  KinematicTrajectoryConfig c = alignment_start();
  c.legs = {Leg{.duration_s = 300.0}};
  return c;
}

KinematicTrajectoryConfig alignment_wing_rock() {
  KinematicTrajectoryConfig c = alignment_start();
  c.legs = {
      Leg{.duration_s = 10.0},
      Leg{.duration_s = 270.0,
          .heading = HeadingManeuver::wing_rock,
          .wing_rock_bank_rad = 20.0 * kDeg_rad,  // right first
          .wing_rock_period_s = 10.0},
      Leg{.duration_s = 20.0},
  };
  return c;
}

KinematicTrajectoryConfig alignment_s_turns() {
  KinematicTrajectoryConfig c = alignment_start();
  const double d45 = 45.0 * kDeg_rad, d90 = 90.0 * kDeg_rad;
  c.legs = {
      Leg{.duration_s = 20.0},
      s_turn(d45, 32.0),   // to 45 deg right of north
      s_turn(-d90, 60.0),  // to 45 deg left
      s_turn(d90, 60.0),
      s_turn(-d90, 60.0),
      s_turn(d45, 32.0),   // back to north
      Leg{.duration_s = 36.0},
  };
  return c;
}

KinematicTrajectoryConfig closure_2g() {
  KinematicTrajectoryConfig c;
  c.start.pos = earth::Lla{45.0 * kDeg_rad, 7.0 * kDeg_rad, 1000.0};
  c.start.heading_rad = 0.0;
  c.start.speed_mps = 200.0;
  c.start.gamma_rad = 0.0;
  const double bank_2g = std::acos(0.5);  // load factor 1 / cos(bank) = 2
  c.legs = {
      Leg{.duration_s = 10.0, .gamma_rad = 5.0 * kDeg_rad, .speed_mps = 240.0},
      Leg{.duration_s = 10.0, .gamma_rad = 0.0},
      Leg{.duration_s = 27.0,
          .heading = HeadingManeuver::turn,
          .heading_change_rad = 90.0 * kDeg_rad,
          .bank_rad = bank_2g,
          .ramp_s = 3.0},
      Leg{.duration_s = 27.0,
          .heading = HeadingManeuver::turn,
          .heading_change_rad = -90.0 * kDeg_rad,
          .bank_rad = bank_2g,
          .ramp_s = 3.0},
      Leg{.duration_s = 26.0, .speed_mps = 210.0, .speed_ramp_s = 15.0},
  };
  return c;
}

}  // namespace navmc::aircraft
