#pragma once
/// @file measurements.hpp
/// GPS L1 C/A pseudoranges and pseudorange rates of a moving receiver (paper §2.1.2,
/// eq. 7–11), with the error budget and the receiver clock.
///
/// For each satellite of the truth source above the elevation mask at receive time t_r:
///  - transit time τ: the satellite is evaluated at t_tx = t_r − τ and its position rotated
///    into the ECEF frame of t_r by the Earth's rotation during the flight (Sagnac),
///    r_s' = R_z(−ω_ie τ) r_s, with τ = |r_s' − r_r| / c solved by fixed-point iteration
///    (one orbit evaluation at t − 75 ms, the satellite carried to t − τ by its second-order
///    Taylor expansion; three iterations, converged to < 1e-15 s) — Groves §8.5.3,
///    eq. 8.34–8.36, IS-GPS-200 §20.3.3.4.3.3.2 (ω_ie);
///  - @note Eq. (8): P = ρ + c(dT − dt_sv) + c·TGD + I + T + ε_gm + ε_mp + ε_n, with
///      ρ        the geometric range above; dt_sv the satellite clock of the truth source at
///               t_tx (relativistic term included) and TGD its L1 group delay;
///      dT       the receiver clock bias (ReceiverClock, two-state, h₀ / h₋₂);
///      I        Klobuchar L1 delay with the truth source's coefficients (or the defaults);
///      T        Saastamoinen zenith delays mapped with Niell;
///      ε_gm     per satellite, a first-order Gauss–Markov residual (the paper's Markov chain
///               for everything a receiver does not remove: orbit, clock and atmosphere-model
///               residuals), σ_gm, τ_gm, elevation-independent;
///      ε_mp     per satellite, Gauss–Markov multipath, σ_mp / sin(el), τ_mp;
///      ε_n      white code noise, σ_n / sin(el);
///  - @note Eq. (7), (9)–(10): pseudorange rate = (v_s' − v_r)·u + c(dṪ − dṫ_sv) + ε_ṗ,
///    the range rate of the relative velocity along the line of sight u (what the Doppler
///    shift −λ(f_r − f_s) measures), plus the clock drifts;
///  - @note Eq. (11): ε_ṗ,s = ε_c + w_s — one common chain shared by every satellite plus
///    white noise per satellite (σ_w), so Var ε_ṗ,s = σ_c² + σ_w² and Cov(ε_ṗ,s, ε_ṗ,s') =
///    σ_c². The paper's chain is a random walk (ε_k = ε_{k−1} + ω_{k−1}), whose variance grows
///    without bound; here it is a stationary first-order Gauss–Markov (σ_c, τ_c), so that σ_c
///    is the error's σ at every epoch. Over a run much shorter than τ_c it behaves as a random
///    walk with increments of σ_c √(2 dt/τ_c) per step.
///
/// Random streams (StreamKey source / instance = the receiver's instance): gnss_pseudorange
/// draws, per epoch and for every PRN 1..32 whether visible or not, three normals (ε_gm,
/// ε_mp, ε_n); gnss_doppler draws the common chain then one normal per PRN; receiver_clock
/// two normals. So a satellite's errors never depend on which others are visible, on the mask
/// or on the budget's values. Satellites far below the mask are not evaluated again until they
/// could have risen (a bound on the elevation rate), so calls must run forward in time for
/// that short cut (a call earlier than the last one re-evaluates everything).

#include <array>
#include <memory>
#include <numbers>
#include <string>

#include "core/random.hpp"
#include "core/units.hpp"
#include "messages/messages.hpp"
#include "gnss/atmosphere.hpp"
#include "gnss/constellation.hpp"
#include "gnss/receiver_clock.hpp"
#include "gnss/sky.hpp"

namespace navmc::gnss {

/// [-] The floor on sin(el) in the elevation scaling of the errors and weights (≈ 2.9°):
/// satellites are masked well above it, it only keeps the scaling finite for a zero mask.
inline constexpr double kMinSinElevation = 0.05;

/// What the measurements get wrong, 1σ. Defaults: the "paper" preset.
struct GnssErrorBudget {
  /// [m] per-satellite Gauss–Markov pseudorange residual. Paper §2.1.2: the ionosphere,
  /// troposphere, noise and multipath errors together average about 15 m (its ref. [9]).
  double pr_markov_sigma_m = 15.0;
  /// [s] its correlation time. Assumption (the paper gives none): 300 s, the time scale on
  /// which the ionospheric and orbit/clock residuals of a satellite change.
  double pr_markov_tau_s = 300.0;
  double pr_noise_sigma_m = 0.5;     ///< [m] white code noise at zenith, grows as 1/sin(el)
  double multipath_sigma_m = 0.0;    ///< [m] Gauss–Markov multipath at zenith, grows as 1/sin(el)
  double multipath_tau_s = 30.0;     ///< [s] its correlation time
  /// [m/s] eq. 11 common chain. Paper Fig. 5: pseudorange-rate errors stay below 1 m/s; the
  /// σ split is an assumption: 0.2 m/s common, 0.1 m/s per satellite.
  double prr_common_sigma_mps = 0.2;
  double prr_common_tau_s = 60.0;    ///< [s] correlation time of the common chain (assumption)
  double prr_sat_sigma_mps = 0.1;    ///< [m/s] per-satellite white noise of eq. 11

  /// Named budgets: "paper" (the defaults), "sps_l1" (a single-frequency C/A receiver that
  /// applies the broadcast ionosphere and a troposphere model: residual 3.5 m GM, 0.3 m noise,
  /// 0.4 m multipath — the SPS Performance Standard's UERE class), "dual_frequency"
  /// (ionosphere-free: 1.0 m GM, 0.6 m noise, 0.4 m multipath), "error_free" (all zero).
  /// Throws ConfigError (field `errors`, listing the names) for an unknown name.
  static GnssErrorBudget preset(const std::string& name);
  /// Throws ConfigError naming the field unless every σ is finite and >= 0 and every τ >= 0
  /// (τ = 0 white, +inf random constant).
  void validate() const;

  /// [m] 1σ of the pseudorange error at elevation el (what a receiver assuming this budget
  /// reports and weights by).
  double pseudorange_sigma_m(double elevation_rad) const;
  /// [m/s] 1σ of the pseudorange-rate error (σ_c² + σ_w²)^½.
  double range_rate_sigma_mps() const;
};

struct GnssReceiverConfig {
  double rate_hz = 1.0;                ///< [Hz] measurement epochs per second
  double mask_rad = 10.0 * units::kDeg_rad;  ///< [rad] elevation mask
  bool ionosphere = true;              ///< the signal carries the Klobuchar delay
  bool troposphere = true;             ///< the signal carries the Saastamoinen/Niell delay
  GnssErrorBudget errors;
  ReceiverClockConfig clock;
  void validate() const;
};

/// One satellite's measurements at an epoch (the message part, messages.hpp), and what made
/// them (truth, for analysis and tests).
struct Observation : GnssMeasurement {
  // Components (truth):
  double range_m = 0.0;             ///< [m] geometric range ρ
  double iono_m = 0.0, tropo_m = 0.0;
  double error_m = 0.0;             ///< [m] ε_gm + ε_mp + ε_n
  double rate_error_mps = 0.0;      ///< [m/s] ε_ṗ
  double transit_s = 0.0;           ///< [s] τ
};

struct ObservationEpoch {
  GpsTime t;                        ///< true receive time (GPST)
  double receiver_time_offset_s = 0.0;  ///< [s] dT: the receiver's time tag is t + dT
  ClockState clock;                 ///< true receiver clock
  int count = 0;
  std::array<Observation, kMaxGpsPrn> obs{};

  /// What the receiver reports of this epoch (no truth): its time tag and the measurements,
  /// with `t` the simulation's time of validity.
  GnssObservationEpoch message(Ticks t_sim) const;
};
static_assert(kMaxGpsPrn == kMaxGnssChannels);

/// A vector of the ECEF frame of transmission resolved in the ECEF frame of reception, θ =
/// ω_ie τ later: R_z(−θ) x (Groves eq. 8.36). θ < 1e-5 rad, so the sine and cosine are their
/// series to θ³ and θ² (the next terms are below 1e-21).
inline Vec3 rotate_sagnac(const Vec3& x, double theta) {
  const double ct = 1.0 - 0.5 * theta * theta, st = theta - theta * theta * theta / 6.0;
  return Vec3(ct * x.x() + st * x.y(), -st * x.x() + ct * x.y(), x.z());
}
/// d/dτ of rotate_sagnac(x, ω τ) for ω = `omega`.
inline Vec3 sagnac_rate(const Vec3& x, double theta, double omega) {
  const double ct = 1.0 - 0.5 * theta * theta, st = theta - theta * theta * theta / 6.0;
  return Vec3(omega * (-st * x.x() + ct * x.y()), omega * (-ct * x.x() - st * x.y()), 0.0);
}

class MeasurementGenerator {
 public:
  /// Validates `cfg`. `truth` provides the real satellites; `instance` tells the run's
  /// receivers apart (0 = the EGI's).
  MeasurementGenerator(const GnssReceiverConfig& cfg, std::shared_ptr<const SatelliteSource> truth,
                       std::uint64_t seed, std::uint64_t run, std::uint32_t instance = 0);

  /// Measurements at true receive time t of a receiver at r_eb_e with velocity v_eb_e
  /// (ECEF). Called once per epoch in time order (the error processes advance one step per
  /// call; the first call draws their stationary start). No allocation.
  const ObservationEpoch& generate(GpsTime t, const Vec3& r_eb_e, const Vec3& v_eb_e);

  const GnssReceiverConfig& config() const { return cfg_; }
  const SatelliteSource& truth() const { return *truth_; }
  /// [m] the Gauss–Markov pseudorange residual ε_gm of `prn` (1 … kMaxGpsPrn) at the last
  /// epoch, tracked or not (0 before the first): the truth of a filter's range-error state.
  double range_markov_m(int prn) const { return cfg_.errors.pr_markov_sigma_m * gm_[static_cast<std::size_t>(prn)]; }
  /// [-] the unit-variance Gauss–Markov multipath process of `prn` at the last epoch (its
  /// error is multipath_sigma_m / sin(el) times this).
  double multipath_unit(int prn) const { return mp_[static_cast<std::size_t>(prn)]; }
  /// [m/s] the pseudorange-rate error common to every satellite (eq. 11's chain) at the last epoch.
  double rate_common_mps() const { return cfg_.errors.prr_common_sigma_mps * common_; }
  const KlobucharCoefficients& klobuchar() const { return klob_; }

 private:
  GnssReceiverConfig cfg_;
  std::shared_ptr<const SatelliteSource> truth_;
  KlobucharCoefficients klob_;
  RandomStream pr_stream_, prr_stream_, clock_stream_;
  ReceiverClock clock_;
  double dt_s_;
  double phi_gm_, drive_gm_, phi_mp_, drive_mp_, phi_c_, drive_c_;
  std::array<double, kMaxGpsPrn + 1> gm_{}, mp_{};  ///< unit-variance GM states per PRN
  double common_ = 0.0;                            ///< unit-variance common chain
  /// [ns] per PRN: the satellite was far enough below the mask that it cannot be above it
  /// before this time (an exact short cut: it skips the orbit evaluation, nothing else).
  std::array<std::int64_t, kMaxGpsPrn + 1> next_check_ns_{};
  std::int64_t last_t_ns_ = 0;
  bool started_ = false;
  ObservationEpoch epoch_;
};

}  // namespace navmc::gnss
