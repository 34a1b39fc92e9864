#pragma once
/// @file fix_source.hpp
/// GNSS position/velocity fixes for the loosely coupled EGI filter (paper §2.3, eq. 26:
/// the filter observes position and velocity), from a pluggable source.
///
/// FixSource is the interface the EGI consumes. Two kinds of source are foreseen:
///  - GaussMarkovFixSource (here): truth plus a first-order Gauss–Markov error per NED axis
///    (nav/gauss_markov.hpp). With τ = 0 (the default) the errors are white, which is the
///    assumption the paper's loosely coupled filter makes about GPS fixes (§2.3).
///  - a satellite-based source (models/gnss, later): ephemeris, pseudorange and Doppler errors,
///    least-squares PVT with its DOP-scaled covariance.
///
/// Error model of GaussMarkovFixSource, per fix k at t_k = k·period():
///   δp_n,k = GM(σ_pos, τ_pos),  pos_k = lla_plus_ned(true_pos, δp_n,k)   [NED metres]
///   δv_n,k = GM(σ_vel, τ_vel),  v_n,k = true_v_n + δv_n,k               [NED m/s]
/// so that earth::ned_offset(true_pos, pos_k) recovers δp_n,k to ~|δp|²/R (< 1e-5 m for
/// errors of tens of metres). Position errors draw from StreamSource::gnss_pseudorange,
/// velocity errors from StreamSource::gnss_doppler, both with the source's instance number
/// (0 for the EGI's receiver). The reported σ are the configured σ: the fix's own covariance
/// (diagonal in NED), as a receiver would report it.

#include <cstdint>

#include "core/random.hpp"
#include "messages/messages.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/earth.hpp"
#include "nav/gauss_markov.hpp"

namespace navmc::nav {

using navmc::FixSource;
using navmc::GnssFix;

struct GaussMarkovFixConfig {
  /// [m] 1σ position error per NED axis. Assumption (not from the paper): a single-frequency
  /// GPS SPS receiver, user equivalent range error ≈ 1.7 m, HDOP ≈ 1.2, VDOP ≈ 1.8, so
  /// σ_N = σ_E = UERE·HDOP/√2 ≈ 1.5 m and σ_D = UERE·VDOP ≈ 3 m.
  Vec3 sigma_pos_m{1.5, 1.5, 3.0};
  /// [m/s] 1σ velocity error per NED axis. Assumption: Doppler-derived velocity, a few cm/s
  /// per horizontal axis and about twice that vertically (the same VDOP/HDOP ratio).
  Vec3 sigma_vel_mps{0.05, 0.05, 0.1};
  /// [s] correlation time of the position errors; 0 = white (the paper's loosely coupled
  /// assumption, §2.3), +inf = a random constant per run.
  double tau_pos_s = 0.0;
  /// [s] correlation time of the velocity errors; 0 = white (paper §2.3).
  double tau_vel_s = 0.0;
  /// [Hz] fix rate; must divide one second into whole nanoseconds. Assumption: 1 Hz, the
  /// common navigation-solution rate of GPS receivers.
  double rate_hz = 1.0;

  /// Throws ConfigError naming the field (`sigma_pos_m[i]`, `sigma_vel_mps[i]`,
  /// `tau_pos_s`, `tau_vel_s`, `rate_hz`), its value and the rule it broke.
  void validate() const;
};

class GaussMarkovFixSource : public FixSource {
 public:
  /// Validates `cfg` (ConfigError). `instance` tells receivers of one run apart (0 = EGI).
  GaussMarkovFixSource(const GaussMarkovFixConfig& cfg, std::uint64_t seed, std::uint64_t run,
                       std::uint32_t instance = 0);

  Ticks period() const override { return period_; }
  GnssFix fix(Ticks t, const earth::Lla& true_pos, const Vec3& true_v_n) override;

  const GaussMarkovFixConfig& config() const { return cfg_; }
  /// [m] NED position error of the last fix (zero before the first).
  const Vec3& position_error_n() const { return pos_err_.current(); }
  /// [m/s] NED velocity error of the last fix (zero before the first).
  const Vec3& velocity_error_n() const { return vel_err_.current(); }

 private:
  GaussMarkovFixConfig cfg_;
  Ticks period_;
  RandomStream pos_stream_, vel_stream_;
  GaussMarkov3 pos_err_, vel_err_;
};

}  // namespace navmc::nav
