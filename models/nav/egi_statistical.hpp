#pragma once
/// @file egi_statistical.hpp
/// The statistical EGI: the EGI's navigation output as truth plus random errors with the
/// standard deviations of the paper's Table 1 (§2.6), in place of running the loosely coupled
/// EGI filter. It is what aids the radar's integrated navigation (paper §2.4, eq. 27) when
/// the campaign sets the EGI mode to "statistical".
///
/// Output at the EGI's reference point, per sample k at t_k = k·period():
///   pos_k   = lla_plus_ned(true_pos, δp_n,k)          δp_n  [m]   NED metres
///   v_k     = true_v_eb_n + δv_n,k                    δv_n  [m/s] NED
///   q_b_n,k = exp(δψ_n,k) ⊗ q_b_n,true                δψ_n  [rad] NED rotation vector
/// The attitude error is applied on the left, in NED, exactly as a rotation vector:
/// C_b_n,out = exp([δψ_n×]) C_b_n,true ≈ (I + [δψ_n×]) C_b_n,true. This is the error
/// convention of the navigation filters (estimate = exp(δψ) ⊗ truth), so the recovered error
/// att::rotvec_from_quat(q_out ⊗ q_true⁻¹) is δψ_n itself.
///
/// Each error vector is a GaussMarkov3 (nav/gauss_markov.hpp) with the configured σ per axis
/// and one correlation time τ for all nine components: τ = 0 (default) draws white errors
/// at every sample, τ > 0 first-order Gauss–Markov, τ = +inf a constant per run. Streams:
/// StreamSource::egi_errors with instance 0 (position), 1 (velocity), 2 (attitude).
///
/// Table 1's axes. The paper lists "1st / 2nd / 3rd axis" without naming them. Here they are
/// read as N, E, D for position and velocity, and as the NED rotation-vector components of
/// the attitude error — tilt about north, tilt about east, heading (about down). This is an
/// interpretation: "attitude" could also mean roll, pitch, yaw Euler-angle errors, which
/// coincide with the NED components only at level flight and zero heading. Table 1 prints the
/// velocity unit as "m"; it is read as m/s.

#include <cstdint>
#include <numbers>

#include "core/random.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/pva.hpp"
#include "messages/messages.hpp"
#include "nav/gauss_markov.hpp"
#include "core/units.hpp"

namespace navmc::nav {

struct StatisticalEgiConfig {

  Vec3 sigma_pos_m{1.2, 1.2, 1.9};                    ///< [m] 1σ per NED axis (paper Table 1)
  Vec3 sigma_vel_mps{0.03, 0.03, 0.03};               ///< [m/s] 1σ per NED axis (paper Table 1)
  Vec3 sigma_att_rad{0.02 * units::kDeg_rad, 0.02 * units::kDeg_rad, 0.005 * units::kDeg_rad};  ///< [rad] 1σ per NED rotation-vector axis (paper Table 1)
  /// [s] correlation time of all errors: 0 = white (default; the paper gives only σ),
  /// > 0 first-order Gauss–Markov per axis, +inf = a random constant per run.
  double tau_s = 0.0;
  /// [Hz] output rate; must divide one second into whole nanoseconds. Assumption: 50 Hz
  /// (the paper gives no rate; a typical EGI navigation-output rate).
  double rate_hz = 50.0;

  /// Throws ConfigError naming the field (`sigma_pos_m[i]`, `sigma_vel_mps[i]`,
  /// `sigma_att_rad[i]`, `tau_s`, `rate_hz`), its value and the rule it broke.
  void validate() const;
};

using navmc::EgiOutput;

class StatisticalEgi {
 public:
  /// Validates `cfg` (ConfigError).
  StatisticalEgi(const StatisticalEgiConfig& cfg, std::uint64_t seed, std::uint64_t run);

  /// [ns] interval between outputs.
  Ticks period() const { return period_; }

  /// The output at time t given the true PVA of the EGI reference point (for a mounted EGI,
  /// nav::sensor_pva of the body truth). Called once per period, in time order: correlated
  /// errors advance one step per call. Reported σ = configured σ.
  EgiOutput measure(Ticks t, const earth::Pva& truth_at_egi);

  const StatisticalEgiConfig& config() const { return cfg_; }
  /// Errors of the last output (zero before the first): [m], [m/s], [rad], NED.
  const Vec3& position_error_n() const { return pos_err_.current(); }
  const Vec3& velocity_error_n() const { return vel_err_.current(); }
  const Vec3& attitude_error_n() const { return att_err_.current(); }

 private:
  StatisticalEgiConfig cfg_;
  Ticks period_;
  RandomStream pos_stream_, vel_stream_, att_stream_;
  GaussMarkov3 pos_err_, vel_err_, att_err_;
};

}  // namespace navmc::nav
