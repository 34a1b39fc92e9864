#pragma once
/// @file aiding_error.hpp
/// States of an aiding source's time-correlated errors, appended to the 21 inertial error
/// states: a GNSS receiver's position-fix errors for the EGI's filter, the EGI's output errors
/// for the radar filter. A filter that treats such errors as white noise becomes optimistic
/// as soon as the errors outlive its update interval: successive innovations carry the same
/// error, the filter averages it as if it were independent, and its covariance shrinks below
/// the error it follows (Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to
/// Tracking and Navigation*, 2001, §8.2 on coloured measurement noise; Groves, *Principles of
/// GNSS, Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed., 2013, §14.2.7).
///
/// Model. Each group is three first-order Gauss–Markov processes (one per NED axis) added
/// to one measurement type: z = h(x) ⊞ (a + v), ȧ = −a/τ + w, PSD 2σ²/τ, so a has the
/// steady-state σ and correlation time τ of the source's error (+∞: a random constant per
/// run). The states are whole values (the filter keeps â; it is not fed back like the
/// inertial errors), their error coordinate is δa = â − a, and the innovation becomes
/// ν = z ⊟ h(x̂) − â with H_a = −I. Over a covariance interval T, â ← φâ and the block's
/// transition is diag(φ), φ = exp(−T/τ), with Q_d = σ²(1 − φ²) (exact).
///
/// Use. `estimated`: the augmented (Kalman-optimal for the matched model) filter; `considered`:
/// a Schmidt–Kalman filter (consider states; Schmidt 1966, Brown & Hwang 4th ed. §7.6, Zanetti &
/// D'Souza 2013): the states are carried in P, their cross-covariances enter the gain of the
/// inertial states, but their own gain is zero, so â stays 0 and P is the Joseph-form
/// covariance of that suboptimal gain — consistent at the cost of a little accuracy, and the
/// usual choice when the errors are not observable enough to be worth estimating.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/types.hpp"
#include "nav/error_state.hpp"

namespace navmc::nav {

/// The most aiding-error states one filter carries (the fixed capacity of their blocks: no
/// heap allocation in the filter's loops).
inline constexpr int kMaxAidingErrorStates = 32;
using AidVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxAidingErrorStates, 1>;
using AidMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxAidingErrorStates,
                             kMaxAidingErrorStates>;
/// Cross-covariance of the inertial and the aiding-error states (21 × na).
using CrossMat = Eigen::Matrix<double, kNumStates, Eigen::Dynamic, Eigen::ColMajor, kNumStates, kMaxAidingErrorStates>;

/// What an aiding-error state is the error of, in the truth a navigator is scored against
/// (NavigatorTruth::aiding_error): the source's position, velocity or attitude.
enum class AidingQuantity : int { position = 0, velocity = 1, attitude = 2 };

enum class AidingErrorUse : int {
  estimated,   ///< augmented states, estimated
  considered,  ///< Schmidt consider states: in P, never corrected
};
const char* to_string(AidingErrorUse u);

/// How a group's states evolve between covariance epochs.
enum class AidingErrorDynamics : int {
  /// One first-order Gauss–Markov process per state (steady-state σ, correlation time τ).
  gauss_markov,
  /// A receiver clock, two states [bias b, drift d] (Brown & Hwang 4th ed. §9.3): ḃ = d + w_b,
  /// ḋ = w_d, PSDs S_b, S_d; over T the transition [[1, T], [0, 1]] and Q = [[S_b T + S_d T³/3,
  /// S_d T²/2], [S_d T²/2, S_d T]] (exact). σ is the initial 1σ of each.
  clock,
};

/// A group of aiding-error states: Gauss–Markov processes added to one measurement type's
/// three components (type ≥ 0), or states whose measurement Jacobian the navigator gives
/// with each update (type = −1, UpdateOptions::terms: a receiver clock, per-satellite range
/// errors).
struct AidingErrorGroup {
  /// Its block in the navigator's layout ("egi_pos_err"); a clock has two: block + "_bias"
  /// and block + "_drift".
  std::string block;
  std::string unit;         ///< UDUNITS (a clock: the bias's; the drift's is unit/s)
  int type = 0;             ///< the 3-row measurement type it adds to with H_a = −I; −1: none
  AidingQuantity quantity = AidingQuantity::position;  ///< type ≥ 0: what it is the error of
  int size = 3;             ///< states (type ≥ 0: 3; a clock: 2)
  std::vector<double> sigma;  ///< [unit] per state: steady-state 1σ (Gauss–Markov), initial 1σ (clock)
  double tau_s = 0.0;       ///< [s] Gauss–Markov correlation time (> 0; +inf: a random constant)
  AidingErrorDynamics dynamics = AidingErrorDynamics::gauss_markov;
  double clock_psd_bias = 0.0;   ///< [unit²/s] S_b (clock)
  double clock_psd_drift = 0.0;  ///< [unit²/s³] S_d (clock)
  AidingErrorUse use = AidingErrorUse::estimated;
};

struct AidingErrorConfig {
  std::vector<AidingErrorGroup> groups;  ///< empty: none (the errors are treated as white)
  int dim() const {
    int n = 0;
    for (const AidingErrorGroup& g : groups) n += g.size;
    return n;
  }
  /// Throws ConfigError naming `<prefix>.<block>.sigma[i]` / `.tau_s` / `.size`, or a type used twice.
  void validate(const std::string& prefix) const;
};

/// How a navigator treats its aiding source's time-correlated errors (aiding_error.hpp).
enum class AidingErrorModel : int {
  white,      ///< white noise of the reported covariance (their correlation ignored: today's filters)
  inflated,   ///< white, R × the decorrelation factor (1 + φ)/(1 − φ), φ = exp(−Δt/τ): the variance of
              ///< the mean of a Gauss–Markov sequence matches that of as many independent samples
  augmented,  ///< Gauss–Markov states, estimated
  schmidt,    ///< Gauss–Markov consider states (Schmidt–Kalman)
};
const char* to_string(AidingErrorModel m);

/// The assumed correlated error of one aiding quantity: steady-state σ per NED axis and τ.
struct CorrelatedError {
  Vec3 sigma = Vec3::Zero();
  double tau_s = 0.0;  ///< [s] 0: white
};

/// A navigator's treatment of its aiding errors and what it assumes of them.
struct AidingErrorAssumption {
  AidingErrorModel model = AidingErrorModel::white;
  /// augmented, schmidt: the share of the reported variance left white in R (the rest is the
  /// Gauss–Markov states'); a small floor keeps S well conditioned when the source's whole
  /// error is correlated.
  double white_fraction = 0.01;
  double aiding_period_s = 1.0;            ///< [s] interval between updates (inflated)
  std::array<CorrelatedError, 3> errors;   ///< by AidingQuantity
  /// Throws ConfigError naming `<prefix>.<field>`.
  void validate(const std::string& prefix) const;
  /// The factor of R for `quantity` (white: 1; inflated: the decorrelation factor;
  /// augmented, schmidt: white_fraction; a quantity whose τ is 0 is white under every model:
  /// 1, and no states).
  double r_factor(AidingQuantity quantity) const;
};

}  // namespace navmc::nav
