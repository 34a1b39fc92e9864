#pragma once
/// @file egi_tightly_coupled.hpp
/// The EGI as a tightly coupled GNSS/INS: its 21-state error-state EKF (ins_filter.hpp)
/// updated with every tracked satellite's pseudorange and pseudorange rate, predicted from
/// its own solution at the GNSS antenna's lever arm, instead of with a receiver's position
/// fix. It keeps navigating aided by one to three satellites (a loosely coupled EGI coasts
/// below four) and excludes a faulty satellite by its own innovation (Groves 2nd ed. §14.2.3,
/// §17.4; Brown & Hwang 4th ed. §9.5).
///
/// States: the 21 inertial error states, then (aiding_error.hpp)
///  - clock_bias [m], clock_drift [m/s]: the receiver clock c·dT, c·dṪ, two-state model of the
///    assumed oscillator (S_b = c² h₀/2, S_d = c² 2π² h₋₂; initial σ from its configuration:
///    the first epoch resolves the bias from the pseudoranges);
///  - with correlated range errors modelled (range_errors = augmented or schmidt):
///    prr_common [m/s], the pseudorange-rate error every satellite shares (gnss/measurements.hpp,
///    eq. 11; first-order Gauss–Markov σ_c, τ_c), range_err [m], one Gauss–Markov state per
///    receiver channel for the satellite it tracks (σ_gm, τ_gm of the assumed budget), and
///    range_mp [1], one more per channel: the unit-variance multipath process (τ_mp), which
///    adds σ_mp/sin(el) times itself to the pseudorange (the generator's model exactly: its
///    H_a is −σ_mp/sin(el) at each epoch's elevation; a budget without multipath leaves these
///    unobserved at their prior, so the layout does not depend on the budget).
/// A channel keeps its satellite while it is tracked. A satellite newly tracked takes the
/// channel whose satellite has gone untracked the longest, and its state restarts from its
/// prior (â = 0, σ_gm², uncorrelated): what the filter knew of the previous satellite is
/// dropped (a marginalization, exact). Channels hold some PRN from the start (1, 2, …), so
/// every state always has a truth: the generator's residual of that PRN, tracked or not.
///
/// Measurements, per tracked satellite s (ranging.hpp for the corrections and the geometry):
///   ν_P = P_c − I − T − ρ(r_a) − b̂ − ε̂_s,           H = los_nᵀ ∂p_a/∂δx (∂p_a from PositionAtLeverArm)
///   ν_Ṗ = Ṗ_c − u·(v_s' − v_a)/(1 − κ) − d̂ − ĉ,     H = (1 − κ)⁻¹ los_nᵀ ∂v_a/∂δx
/// (the rate's dependence on the position through u, |v_rel|/ρ ≈ 4e-5 per metre, is
/// neglected, as usual). I and T are the receiver's models at the estimated antenna and the
/// satellite's elevation from it. R from the assumed budget at that elevation: white code noise
/// (σ_n/sin el) and, unless modelled by states, the multipath (σ_mp/sin el) and the
/// Gauss–Markov residual (σ_gm²), each × its decorrelation factor when inflated, times
/// r_inflation; the rate: σ_w² (+ σ_c²).
/// Each is one scalar update, in channel order; the per-satellite gate (χ²(1) at
/// satellite_gate_probability) skips an innovation outside it and records it as rejected.
/// A receiver's channel limit: with more satellites in view than channels, the highest
/// elevations are used.
///
/// Measurement types: pr_chNN [m] and prr_chNN [m/s] per channel NN = 01 … channels (NIS
/// χ²(1) each; NaN at an epoch where the channel's satellite is not tracked).

#include <array>
#include <memory>
#include <vector>

#include "gnss/constellation.hpp"
#include "gnss/gps_time.hpp"
#include "gnss/measurements.hpp"
#include "gnss/ranging.hpp"
#include "nav/navigators.hpp"

namespace navmc::nav {

/// A scalar measurement of one satellite's signal (ranging.hpp) at the GNSS antenna, lever arm
/// l_b from the estimated body, with the receiver's atmosphere model I + T of it. No clock or
/// range-error terms: those are the filter's aiding-error states (UpdateOptions::terms).
class SignalAtAntenna : public MeasurementModel {
 public:
  SignalAtAntenna(const gnss::TransmittedSignal& s, double atmosphere_m, const Vec3& lever_b)
      : s_(s), atmosphere_m_(atmosphere_m), lever_b_(lever_b) {}
  int dim() const final { return 1; }

 protected:
  gnss::TransmittedSignal s_;
  double atmosphere_m_;
  Vec3 lever_b_;
};

/// The corrected pseudorange P_c − I − T: ν = P_c − I − T − ρ(p_a), H = u_nᵀ ∂p_a/∂δx.
class PseudorangeAtAntenna final : public SignalAtAntenna {
 public:
  using SignalAtAntenna::SignalAtAntenna;
  void innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const override;
  void linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu, Eigen::Ref<Eigen::MatrixXd> H) const override;
};

/// The corrected pseudorange rate Ṗ + c dṫ_sv at that antenna (its velocity with the state's
/// corrected ω_ib_b): ν = Ṗ_c − u·(v_s' − v_a)/(1 − κ), H = (1 − κ)⁻¹ u_nᵀ ∂v_a/∂δx (the line
/// of sight's dependence on the position neglected).
class RangeRateAtAntenna final : public SignalAtAntenna {
 public:
  using SignalAtAntenna::SignalAtAntenna;
  void innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const override;
  void linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu, Eigen::Ref<Eigen::MatrixXd> H) const override;
};

struct EgiTightlyCoupledConfig {
  InsFilterConfig filter;
  Vec3 antenna_lever_arm_b = Vec3::Zero();  ///< [m] GNSS antenna from the EGI IMU, EGI body axes (assumed)
  double r_inflation = 1.0;                 ///< [-] R = inflation × the assumed budget's variance
  gnss::GnssErrorBudget assumed;            ///< what the filter assumes of the measurement errors
  gnss::ReceiverClockConfig clock;          ///< the oscillator it assumes
  bool correct_ionosphere = true;           ///< apply the Klobuchar model
  bool correct_troposphere = true;          ///< apply the Saastamoinen/Niell model
  /// white: the Gauss–Markov residuals in R; inflated: × the decorrelation factor; augmented:
  /// range-error states; schmidt: the same as consider states. The clock is always estimated.
  AidingErrorModel range_errors = AidingErrorModel::white;
  /// [-] receiver channels (1 … 32; with range states at most 14)
  int channels = 12;
  double satellite_gate_probability = 1e-5; ///< [-] per-satellite gate: χ²(1) quantile at 1 − this
  double rate_hz = 1.0;                     ///< [Hz] epochs per second (the inflated model's decorrelation)
  std::shared_ptr<const gnss::SatelliteSource> ephemeris;  ///< the receiver's satellites (broadcast)
  gnss::GpsTime epoch;                      ///< GPS time of the run's t = 0
  void validate(Ticks imu_period) const;
};

class EgiTightlyCoupled final : public InsNavigator {
 public:
  EgiTightlyCoupled(const EgiTightlyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);
  static std::vector<MeasurementTypeInfo> types(int channels);
  /// One scalar pseudorange and one rate update per tracked satellite of a GnssObservationEpoch.
  std::span<const InnovationRecord> update(const AidingMessage& message) override;
  void error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const override;

 private:
  static InsFilterConfig filter_with_states(const EgiTightlyCoupledConfig& cfg);
  /// Gives each satellite of this epoch a channel (channel_of_[i]).
  void assign_channels(int n, Ticks t);

  EgiTightlyCoupledConfig cfg_;
  gnss::KlobucharCoefficients klob_;
  int common_ = -1, range0_ = -1, mp0_ = -1;  ///< their aiding-error states (−1: none)
  double r_gm_, r_common_;         ///< [m², m²/s²] the Gauss–Markov residuals left white in R
  double r_mp_;                    ///< [m²] the zenith multipath variance left white in R (× 1/sin² el)
  double gate_;                    ///< [-] the per-satellite NIS gate
  std::vector<int> prn_of_channel_;
  std::vector<Ticks> last_tracked_;  ///< per channel: when its satellite was last tracked (−1: never)
  /// This epoch's usable satellites (reused): signal, elevation, atmosphere, channel.
  struct Satellite {
    gnss::TransmittedSignal signal;
    double elevation = 0.0;
    double atmosphere_m = 0.0;
    int channel = -1;
  };
  std::array<Satellite, kMaxGnssChannels> sats_{};
};

}  // namespace navmc::nav
