/// @file f16_trim.cpp
/// Bounded Levenberg-Marquardt trim of the F-16 model (see f16_trim.hpp).

#include "core/units.hpp"
#include "aircraft/f16_trim.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "aircraft/f16_data.hpp"
#include "core/error.hpp"

namespace navmc::aircraft::f16 {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kG0_mps2 = data::kG0_ftps2 * units::kFoot_m;  // [m/s^2] the book's constant gravity
constexpr double kRad = 1.0 / kDegPerRad;             // [rad] one degree

// Unknown indices and bounds
enum : int { kThrottle = 0, kElevator = 1, kAlpha = 2, kAileron = 3, kRudder = 4, kBeta = 5 };
const Vec6 kLower = (Vec6() << 0.0, -data::kElevatorMax_deg * kRad, -30.0 * kRad,
                     -data::kAileronMax_deg * kRad, -data::kRudderMax_deg * kRad, -30.0 * kRad).finished();
const Vec6 kUpper = (Vec6() << 1.0, data::kElevatorMax_deg * kRad, 80.0 * kRad,
                     data::kAileronMax_deg * kRad, data::kRudderMax_deg * kRad, 30.0 * kRad).finished();

/// Residual weights: the book's CLF16 cost V_dot^2 + 100 (a_dot^2 + b_dot^2) + 10 (p_dot^2 + ...).
const Vec6 kWeight = (Vec6() << 1.0, 10.0, 10.0, std::sqrt(10.0), std::sqrt(10.0), std::sqrt(10.0)).finished();

Vec6 clamp(const Vec6& z) { return z.cwiseMax(kLower).cwiseMin(kUpper); }

Controls controls_of(const Vec6& z) {
  return {z[kThrottle], z[kElevator], z[kAileron], z[kRudder]};
}

struct Problem {
  const TrimRequest& req;
  Params params;

  Vec6 residual(const Vec6& z, Derivative* out = nullptr) const {
    const State x = trim_state(req, z[kThrottle], z[kAlpha], z[kBeta]);
    const Derivative d = derivative(x, controls_of(z), params);
    if (out) *out = d;
    const State& xd = d.x_dot;
    Vec6 e;
    e << xd.vt_mps, xd.alpha_rad, xd.beta_rad, xd.p_rps, xd.q_rps, xd.r_rps;
    return e.cwiseProduct(kWeight);
  }
};

double cost_of(const Vec6& e) { return e.allFinite() ? e.squaredNorm() : std::numeric_limits<double>::infinity(); }

struct Solve {
  Vec6 z;
  double cost;
  int iterations;
};

template <class Residual>
Solve levenberg_marquardt(const Residual& residual, Vec6 z, const TrimOptions& opt) {
  z = clamp(z);
  Vec6 e = residual(z);
  double cost = cost_of(e);
  double lambda = 1e-3;
  int it = 0;
  const double stop_cost = opt.max_cost * 1e-6;  // keep polishing well below the acceptance level
  for (; it < opt.max_iterations && cost > stop_cost; ++it) {
    Mat6 jac;
    for (int j = 0; j < 6; ++j) {
      Vec6 zp = z, zm = z;
      zp[j] += opt.jacobian_step;
      zm[j] -= opt.jacobian_step;
      jac.col(j) = (residual(zp) - residual(zm)) / (2.0 * opt.jacobian_step);
    }
    if (!jac.allFinite()) break;
    const Mat6 a = jac.transpose() * jac;
    const Vec6 g = jac.transpose() * e;
    const Vec6 diag = a.diagonal().cwiseMax(1e-12);
    bool improved = false;
    while (lambda < 1e16) {
      Mat6 m = a;
      m.diagonal() += lambda * diag;
      const Vec6 step = m.ldlt().solve(-g);
      const Vec6 z_new = clamp(z + step);
      const Vec6 e_new = residual(z_new);
      const double c_new = cost_of(e_new);
      if (c_new < cost) {
        const double rel_step = (z_new - z).norm();
        z = z_new;
        e = e_new;
        cost = c_new;
        lambda = std::max(lambda / 10.0, 1e-15);
        improved = true;
        if (rel_step < 1e-15) lambda = 1e16;  // no further progress possible
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) break;  // stalled: a local minimum (possibly on a bound)
  }
  return {z, cost, it};
}

TrimBoundsActive bounds_active(const Vec6& z) {
  auto on = [&](int i) { return z[i] <= kLower[i] || z[i] >= kUpper[i]; };
  TrimBoundsActive b;
  b.throttle = on(kThrottle);
  b.elevator = on(kElevator);
  b.alpha = on(kAlpha);
  b.aileron = on(kAileron);
  b.rudder = on(kRudder);
  b.beta = on(kBeta);
  return b;
}

}  // namespace

std::string TrimBoundsActive::describe() const {
  std::string s;
  auto add = [&](bool f, const char* name) {
    if (f) s += (s.empty() ? "" : ", ") + std::string(name);
  };
  add(throttle, "throttle");
  add(elevator, "elevator");
  add(aileron, "aileron");
  add(rudder, "rudder");
  add(alpha, "alpha");
  add(beta, "beta");
  return s.empty() ? "none" : s;
}

void TrimRequest::validate() const {
  require(std::isfinite(vt_mps) && vt_mps > 0.0 && vt_mps <= 1000.0, "vt_mps", vt_mps, "must be in (0, 1000]");
  require(std::isfinite(h_m) && h_m >= -500.0 && h_m <= 15240.0, "h_m", h_m,
          "must be in [-500, 15240] (the thrust tables end at 50 000 ft)");
  require(std::isfinite(xcg) && xcg >= 0.0 && xcg <= 1.0, "xcg", xcg, "must be in [0, 1] (fraction of c-bar)");
  require(std::isfinite(gamma_rad) && std::fabs(gamma_rad) < std::numbers::pi / 2, "gamma_rad", gamma_rad,
          "must satisfy |gamma_rad| < pi/2");
  require(std::isfinite(turn_rate_rps) && std::fabs(turn_rate_rps) <= 1.0, "turn_rate_rps", turn_rate_rps,
          "must satisfy |turn_rate_rps| <= 1");
  require(std::isfinite(psi_rad), "psi_rad", psi_rad, "must be finite");
}

void TrimOptions::validate() const {
  require(max_iterations > 0, "max_iterations", max_iterations, "must be > 0");
  require(std::isfinite(max_cost) && max_cost > 0.0, "max_cost", max_cost, "must be finite and > 0");
  require(std::isfinite(jacobian_step) && jacobian_step > 0.0 && jacobian_step < 1e-2, "jacobian_step",
          jacobian_step, "must be in (0, 1e-2)");
}

State trim_state(const TrimRequest& req, double throttle, double alpha_rad, double beta_rad) {
  State x;
  x.vt_mps = req.vt_mps;
  x.alpha_rad = alpha_rad;
  x.beta_rad = beta_rad;
  x.psi_rad = req.psi_rad;
  x.h_m = req.h_m;
  x.power_pct = book::tgear(throttle);

  const double ca = std::cos(alpha_rad), sa = std::sin(alpha_rad), ta = sa / ca;
  const double cb = std::cos(beta_rad), sb = std::sin(beta_rad);
  const double sg = std::sin(req.gamma_rad);
  const double tr = req.turn_rate_rps;

  // Roll: wings level, or the turn-coordination constraint (book eq. 3.6-5)
  double phi = 0.0;
  if (tr != 0.0) {
    const double gg = tr * req.vt_mps / kG0_mps2;
    const double a = 1.0 - gg * ta * sb;
    const double b = sg / cb;
    const double c = 1.0 + gg * gg * cb * cb;
    phi = std::atan(gg * (cb / ca) * ((a - b * b) + b * ta * std::sqrt(c * (1.0 - b * b) + gg * gg * sb * sb)) /
                    (a * a - b * b * (1.0 + c * ta * ta)));
  }
  x.phi_rad = phi;

  // Pitch: rate-of-climb constraint (book eq. 3.6-3)
  const double a = ca * cb;
  const double b = std::sin(phi) * sb + std::cos(phi) * sa * cb;
  const double sq = std::sqrt(a * a - sg * sg + b * b);
  x.theta_rad = std::atan((a * b + sg * sq) / (a * a - sg * sg));

  // Body rates of a steady turn about the vertical
  x.p_rps = -tr * std::sin(x.theta_rad);
  x.q_rps = tr * std::cos(x.theta_rad) * std::sin(phi);
  x.r_rps = tr * std::cos(x.theta_rad) * std::cos(phi);
  return x;
}

TrimResult trim(const TrimRequest& req, const TrimOptions& opt) {
  req.validate();
  opt.validate();
  Problem pb{req, Params{}};
  pb.params.xcg = req.xcg;

  // Starting points: throttle, alpha pairs (controls and beta start at 0).
  constexpr std::array<std::array<double, 2>, 5> kStarts = {{
      {0.5, 0.1}, {0.2, 0.03}, {0.8, 0.3}, {0.5, 0.6}, {1.0, 0.8}}};
  Solve best{Vec6::Zero(), std::numeric_limits<double>::infinity(), 0};
  int total_iterations = 0;
  for (const auto& s : kStarts) {
    Vec6 z0 = Vec6::Zero();
    z0[kThrottle] = s[0];
    z0[kAlpha] = s[1];
    const Solve sol = levenberg_marquardt([&](const Vec6& z) { return pb.residual(z); }, z0, opt);
    total_iterations += sol.iterations;
    if (sol.cost < best.cost) best = sol;
    if (best.cost <= opt.max_cost) break;
  }

  TrimResult res;
  res.x = trim_state(req, best.z[kThrottle], best.z[kAlpha], best.z[kBeta]);
  res.u = controls_of(best.z);
  res.residual = best.cost;
  res.iterations = total_iterations;
  res.at_bound = bounds_active(best.z);
  pb.residual(best.z, &res.xdot);
  if (!(best.cost <= opt.max_cost)) {
    std::ostringstream os;
    os.precision(6);
    os << "F-16 trim failed at vt_mps = " << req.vt_mps << ", h_m = " << req.h_m << ", xcg = " << req.xcg
       << ", gamma_rad = " << req.gamma_rad << ", turn_rate_rps = " << req.turn_rate_rps
       << ": best residual " << best.cost << " > max_cost " << opt.max_cost << " after " << total_iterations
       << " iterations; at bound: " << res.at_bound.describe() << " (throttle " << res.u.throttle
       << ", elevator " << res.u.elevator_rad * kDegPerRad << " deg, alpha " << res.x.alpha_rad * kDegPerRad
       << " deg)";
    throw TrimError(os.str(), res);
  }
  return res;
}

TrimSolution trim_least_squares(const std::function<TrimVector(const TrimVector&)>& weighted_residual,
                                const TrimVector& start, const TrimOptions& options) {
  options.validate();
  const Solve s = levenberg_marquardt(weighted_residual, start, options);
  TrimSolution out;
  out.z = s.z;
  out.cost = s.cost;
  out.iterations = s.iterations;
  out.at_bound = bounds_active(s.z);
  return out;
}

}  // namespace navmc::aircraft::f16
