#pragma once
/// @file f16_trim.hpp
/// Steady-state trim of the Stevens & Lewis F-16 model (f16_model.hpp): wings-level flight
/// and steady coordinated turns at a given speed, altitude, flight-path angle and turn rate.
///
/// Method (Stevens, Lewis & Johnson, 3rd ed., §3.6, subroutines CONSTR and CLF16 of App. A),
/// with the book's simplex minimizer replaced by a bounded Levenberg-Marquardt solver:
///  - Unknowns z = [throttle, elevator, alpha, aileron, rudder, beta].
///  - Constraints fill the other states from z and the request:
///     * power P = TGEAR(throttle) (the engine is in equilibrium, Pdot = 0 exactly);
///     * roll: phi = 0 when turn_rate_rps = 0 (wings level), else the turn-coordination
///       constraint (book eq. 3.6-5), with G = psi_dot V_T / g0:
///         a = 1 - G tan(a) sin(b), b' = sin(gamma) / cos(b), c = 1 + G^2 cos^2(b),
///         tan(phi) = G (cos b / cos a) [(a - b'^2) + b' tan(a) sqrt(c (1 - b'^2) + G^2 sin^2 b)]
///                    / [a^2 - b'^2 (1 + c tan^2 a)];
///     * pitch: the rate-of-climb constraint (book eq. 3.6-3), with a = cos(a) cos(b),
///       b = sin(phi) sin(b) + cos(phi) sin(a) cos(b):
///         tan(theta) = (a b + sin(gamma) sqrt(a^2 - sin^2 gamma + b^2)) / (a^2 - sin^2 gamma);
///     * body rates of a steady turn about the vertical: p = -psi_dot sin(theta),
///       q = psi_dot cos(theta) sin(phi), r = psi_dot cos(theta) cos(phi).
///  - Residuals (6 equations in the 6 unknowns, the book's CLF16 weights):
///       e = [dV_T/dt [m/s^2], 10 dalpha/dt, 10 dbeta/dt, sqrt(10) dp/dt, sqrt(10) dq/dt,
///            sqrt(10) dr/dt]  (rates in rad/s, rad/s^2),   cost = e . e.
///    (The book's cost has dV_T/dt in ft/s^2; here it is in m/s^2, the other terms are the same.)
///  - Levenberg-Marquardt (Marquardt diagonal scaling) with a central-difference Jacobian,
///    each step projected onto the bounds (book control ranges: throttle 0..1, elevator
///    +-25 deg, aileron +-21.5 deg, rudder +-30 deg; alpha -30..80 deg, beta -30..30 deg keep
///    the constraint equations defined). A few starting points are tried in turn.
///  - Success: cost <= TrimOptions::max_cost. Otherwise TrimError with the best cost and the
///    variables that ended on a bound: a bad trim is never returned silently.

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "aircraft/f16_model.hpp"

namespace navmc::aircraft::f16 {

struct TrimRequest {
  double vt_mps = 0.0;         ///< [m/s] true airspeed, in (0, 1000]
  double h_m = 0.0;            ///< [m] altitude, in [-500, 15240] (thrust tables 0..50 000 ft)
  double xcg = 0.35;           ///< [c-bar] CG position, in [0, 1]
  double gamma_rad = 0.0;      ///< [rad] flight-path angle, climb positive, |gamma| < pi/2
  double turn_rate_rps = 0.0;  ///< [rad/s] psi_dot, > 0 turns right; 0 = wings level, |.| <= 1
  double psi_rad = 0.0;        ///< [rad] heading of the returned state (does not affect the trim)

  /// Throws ConfigError naming the field, its value and the rule.
  void validate() const;
};

struct TrimOptions {
  int max_iterations = 200;   ///< [-] LM iterations per starting point, > 0
  /// [-] largest accepted cost e.e. 1e-20 means every weighted rate below 1e-10 (SI), far below
  /// the rounding of the book's printed trim values (4 to 7 digits).
  double max_cost = 1e-20;
  double jacobian_step = 1e-7;  ///< [-, rad] central-difference step on each unknown, > 0

  void validate() const;
};

/// Which unknowns ended on a bound.
struct TrimBoundsActive {
  bool throttle = false, elevator = false, aileron = false, rudder = false, alpha = false, beta = false;
  bool any() const { return throttle || elevator || aileron || rudder || alpha || beta; }
  std::string describe() const;  ///< e.g. "throttle, alpha" or "none"
};

struct TrimResult {
  State x;             ///< trimmed state (north = east = 0, h and psi from the request)
  Controls u;          ///< trimmed controls
  double residual = 0.0;  ///< [-] cost e.e (see file comment)
  int iterations = 0;  ///< LM iterations (all starting points)
  TrimBoundsActive at_bound;  ///< unknowns on a bound at the solution
  Derivative xdot;     ///< the model's derivative at the trim
};

/// The request could not be trimmed: the best cost stays above TrimOptions::max_cost.
class TrimError : public std::runtime_error {
 public:
  TrimError(const std::string& what, TrimResult best) : std::runtime_error(what), best_(std::move(best)) {}
  const TrimResult& best() const noexcept { return best_; }  ///< best point found (not a trim)
  double residual() const noexcept { return best_.residual; }

 private:
  TrimResult best_;
};

/// Trims the F-16 (mass properties Params{} with xcg from the request). Validates both
/// arguments; throws ConfigError for a bad field, TrimError if no trim is found.
TrimResult trim(const TrimRequest& request, const TrimOptions& options = {});

/// The unknowns in trim()'s order [throttle, elevator, alpha, aileron, rudder, beta] (SI).
using TrimVector = Eigen::Matrix<double, 6, 1>;
struct TrimSolution {
  TrimVector z = TrimVector::Zero();
  double cost = 0.0;     ///< [-] e.e at z
  int iterations = 0;
  TrimBoundsActive at_bound;
};
/// trim()'s bounded Levenberg-Marquardt for another model of the same unknowns: minimises
/// e.e of `weighted_residual` (6 weighted rates) from `start`, within the same bounds. Used
/// by the steady state in a wind on the WGS-84 model (flight.hpp). Does not throw on a poor
/// minimum: the caller judges the cost.
TrimSolution trim_least_squares(const std::function<TrimVector(const TrimVector&)>& weighted_residual,
                                const TrimVector& start, const TrimOptions& options = {});

/// The state the trim constraints build from the unknowns (exposed for tests): power, phi,
/// theta and p, q, r as in the file comment.
State trim_state(const TrimRequest& request, double throttle, double alpha_rad, double beta_rad);

}  // namespace navmc::aircraft::f16
