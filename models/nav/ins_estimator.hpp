#pragma once
/// @file ins_estimator.hpp
/// What every estimator of the 21-state inertial error model offers (error_state.hpp):
/// the extended filter (ins_filter.hpp) and the unscented one (ins_ukf.hpp). Both run the
/// closed-loop error-state scheme: strapdown on IMU increments corrected with the estimated
/// sensor states, a covariance brought forward at its own rate, measurement updates whose
/// estimated error is fed back into the navigation state (x ⊞ (−δx̂), nav_state.hpp) and the
/// sensor corrections, then reset to zero.
/// Divergence (non-finite state or covariance, a covariance that is not positive definite,
/// an innovation beyond its gate) throws DivergenceError with the time and the reason.

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/random.hpp"
#include "core/time.hpp"
#include "nav/aiding_error.hpp"
#include "nav/error_state.hpp"
#include "nav/measurement.hpp"
#include "nav/nav_state.hpp"
#include "nav/strapdown.hpp"
#include "nav/unscented.hpp"

namespace navmc::nav {

/// A filter's run ended: the state or covariance stopped being meaningful.
class DivergenceError : public std::runtime_error {
 public:
  DivergenceError(Ticks t, const std::string& reason)
      : std::runtime_error("filter diverged at t = " + std::to_string(to_seconds(t)) + " s: " + reason),
        t_(t), reason_(reason) {}
  /// A divergence at an innovation the update refused (outside its gate).
  DivergenceError(Ticks t, const std::string& reason, const InnovationRecord& refused) : DivergenceError(t, reason) {
    innovations_ = std::make_shared<std::vector<InnovationRecord>>(1, refused);
    innovations_->back().rejected = true;
  }
  Ticks time() const noexcept { return t_; }
  const std::string& reason() const noexcept { return reason_; }
  /// The updates of the message the filter stopped at, in order: those applied before the
  /// refused one (added by the navigator, add_applied) and, last, the refused one; empty if
  /// it did not stop at a refused innovation.
  std::span<const InnovationRecord> innovations() const noexcept {
    return innovations_ ? std::span<const InnovationRecord>(*innovations_) : std::span<const InnovationRecord>();
  }
  /// Puts the message's updates applied before the refused one in front of it.
  void add_applied(std::span<const InnovationRecord> applied) {
    if (innovations_) innovations_->insert(innovations_->begin(), applied.begin(), applied.end());
  }

 private:
  Ticks t_;
  std::string reason_;
  std::shared_ptr<std::vector<InnovationRecord>> innovations_;  ///< shared: exceptions are copied
};

/// The estimator's algorithm.
enum class EstimatorType : std::uint8_t {
  ekf,  ///< extended: covariance by the linearized error dynamics, updates by the Jacobian H
  ukf,  ///< unscented: sigma points on the error state through the mechanization and the measurement
};
const char* to_string(EstimatorType t);

struct InsFilterConfig {
  EstimatorType type = EstimatorType::ekf;
  StrapdownConfig strapdown;
  ProcessNoise noise;                            ///< the IMU and sensor-state models the filter assumes
  double covariance_rate_hz = 10.0;              ///< [Hz] covariance propagation rate (a divisor of the IMU rate)
  Vec3 init_sigma_pos_m = Vec3::Constant(5.0);   ///< [m] initial 1σ NED
  Vec3 init_sigma_vel_mps = Vec3::Constant(0.5); ///< [m/s]
  Vec3 init_sigma_att_rad = Vec3::Constant(1e-3);///< [rad]
  /// An innovation whose NIS exceeds the χ²(m) quantile at 1 − this probability is a
  /// divergence (0 disables the gate).
  double gate_probability = 1e-9;
  UnscentedParams unscented;                     ///< the unscented filter's sigma-point spread (ukf only)
  /// States of the aiding sources' correlated errors (aiding_error.hpp; extended filter only).
  AidingErrorConfig aiding_errors;
  /// Track the cross-covariance of the navigation errors between outputs
  /// (InsEstimator::hand_over_output_errors; extended filter only): an EGI whose output aids a
  /// filter that carries its errors as states.
  bool track_output_errors = false;
  /// [s] The rates of the error dynamics (the specific force and the angular rate in F: the
  /// tilt coupling, the scale-factor columns) are the mean over this trailing window of IMU
  /// steps instead of the covariance interval's; 0: the interval's. For a unit on a vibrating
  /// station: the mechanization integrates the vibration's rates exactly, and the errors they
  /// cause through the scale factors stay bounded (s × the vibration's amplitude, 0.15 µrad for
  /// 500 ppm on 0.3 mrad), but an interval shorter than the modes' periods puts them into F,
  /// where the cross-covariance of a scale factor with the attitude then follows the vibration's
  /// angle, the same angle the EGI's measurement of the rigid body differs by: the filter reads
  /// the vibration as a scale-factor error and grows optimistic in it. A window of a whole number
  /// of the lowest mode's periods removes it (at most CovarianceInterval::kMaxWindow steps).
  double rate_window_s = 0.0;

  void validate(Ticks imu_period) const;
  /// The initial covariance: the initial σ of the navigation states, the sensor models' σ.
  StateMat initial_covariance() const;
};

/// One entry of an update's aiding-error Jacobian H_a = ∂ν/∂δa: row `row` of the measurement,
/// aiding-error state `state` (0 … na − 1). The innovation the filter uses is ν = z ⊟ h(x̂) +
/// H_a â (a state that adds to the measurement, z = h(x) + a + v, has value −1).
struct AidingTerm {
  int row = 0;
  int state = 0;
  double value = 0.0;
};

/// The most H_a entries one update takes (UpdateOptions::terms, with a type's group's three).
inline constexpr int kMaxAidingTerms = 64;

/// How one update treats the aiding-error states and its gate.
struct UpdateOptions {
  /// H_a of a measurement type without a group of its own (AidingErrorGroup::type); empty: none.
  std::span<const AidingTerm> terms;
  /// [-] NIS threshold of this update; 0: the filter's gate (InsFilterConfig::gate_probability).
  double gate = 0.0;
  /// Outside the gate: not applied and recorded as rejected (InnovationRecord::rejected), the
  /// filter going on — a receiver's per-satellite fault exclusion; false: a divergence.
  bool skip_outside_gate = false;
};

class InsEstimator {
 public:
  virtual ~InsEstimator() = default;

  /// One IMU interval: corrects the increments, integrates, propagates the covariance when due.
  virtual void propagate(const ImuIncrement& measured) = 0;
  /// One update with `model` and its noise covariance R (model.dim() square). `type` and
  /// `type_name` label the record and any divergence message.
  /// `options`: the aiding-error Jacobian of a type without a group, and the gate (UpdateOptions).
  virtual void update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
                      std::string_view type_name, InnovationRecord& out, const UpdateOptions& options) = 0;
  void update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
              std::string_view type_name, InnovationRecord& out) {
    update(model, R, type, type_name, out, UpdateOptions{});
  }
  /// Brings the covariance to the current time (done automatically before updates).
  virtual void flush_covariance() = 0;

  virtual Ticks time() const = 0;
  virtual const InsState& state() const = 0;
  /// The covariance of the 21 inertial error states.
  virtual const StateMat& P() const = 0;
  /// [rad/s] The angular rate its error dynamics use (InsFilterConfig::rate_window_s: the
  /// window's mean; else the last IMU step's), for measurement Jacobians that should see the
  /// same rate.
  virtual Vec3 dynamics_omega_ib_b() const { return state().omega_ib_b; }
  /// The aiding-error states (InsFilterConfig::aiding_errors): their number na, their
  /// estimate â, and the whole covariance of [inertial errors, aiding errors] (21 + na square).
  virtual int aiding_error_dim() const { return 0; }
  virtual AidVec aiding_error_estimate() const { return AidVec(0); }
  virtual void full_covariance(Eigen::Ref<Eigen::MatrixXd> P) const { P = this->P(); }
  /// Restarts aiding-error state i from its prior, uncorrelated with the rest: â_i = 0,
  /// variance σ_i² (a channel given to a newly tracked satellite). Throws ConfigError for an
  /// estimator without such a state.
  virtual void reset_aiding_error(int i);
  /// Gauss–Markov aiding-error state i takes the source's newly reported variance σ² (σ > 0,
  /// its steady state from now on), the error of a source that is itself an estimator (an
  /// EGI's σ from its P, a receiver's from its geometry). For a consistent source the errors
  /// of consecutive outputs have Cov(a_new, a_old) = min(P_old, P_new): a correction
  /// (P_new < P_old) is orthogonal to the new error, so a_new = (P_new/P_old) a_old + w with
  /// Var w = P_new (1 − P_new/P_old) — â_i, its row and column scaled by that factor, the
  /// variance added; a growth (P_new > P_old, drift between updates) adds P_new − P_old.
  /// No change when σ is the same (a source reporting a constant σ).
  virtual void follow_reported_sigma(int i, double sigma);
  /// Aiding-error states offset … offset + k − 1 (k = F.rows()) move as a = F a + w, Var w = Q
  /// (a source's error transition between its messages, EgiOutput::C): â, their rows and
  /// columns of P by F, Q added; their steady-state σ² become diag of the new block.
  virtual void transition_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>& F,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Q);
  /// Those states restart from the prior covariance P (k × k), â = 0, uncorrelated with the rest.
  virtual void reset_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>& P);
  /// With InsFilterConfig::track_output_errors: the covariance of the kEgiHandOverErrors errors
  /// (the whole inertial error state) and their cross-covariance with those at the previous call (the first call:
  /// at the start), Cov(e_now, e_then) — carried through every propagation (Φ) and update
  /// ((I − KH), the attitude reset G) in between; the covariance is brought to now first (an
  /// EGI tracking its output errors propagates P at its output rate too). Starts the next
  /// interval. False otherwise.
  virtual bool hand_over_output_errors(EgiOutput::HandOverMat& P, EgiOutput::HandOverMat& C) {
    (void)P;
    (void)C;
    return false;
  }

  const earth::Pva& pva() const { return state().pva; }
  /// The error of the estimate against `truth` in the error-state coordinates: x̂ ⊟ truth.
  StateVec error_against(const InsState& truth) const { return local(state(), truth); }
};

/// The NIS gate of every measurement dimension 1 … kMaxMeasurementDim (index m).
class NisGate {
 public:
  explicit NisGate(double gate_probability);
  double operator[](int m) const { return gate_[static_cast<std::size_t>(m)]; }

 private:
  std::array<double, kMaxMeasurementDim + 1> gate_{};
};

/// How the initial errors of position, velocity and attitude are drawn from their σ.
enum class InitialErrorDraw : std::uint8_t {
  normal,  ///< each component N(0, σ²)
  /// each component +σ or −σ with equal probability (a Rademacher draw): the same variance σ²
  /// as the filter's initial covariance, but a fixed magnitude, so a study of a "5° heading
  /// error" starts every run exactly 5° off, in either direction
  sign,
};
const char* to_string(InitialErrorDraw d);

/// An initial estimate: truth plus errors drawn with the configured initial σ (from
/// `stream`, nine normal deviates in either mode: the draw does not move the stream's later
/// use); the sensor states start at zero and their true values are the caller's. The
/// attitude error is the NED rotation vector δψ of error_state.hpp, Ĉ_b_n = exp([δψ×]) C_b_n.
earth::Pva perturbed_initial_estimate(const earth::Pva& truth, const InsFilterConfig& cfg, RandomStream& stream,
                                      InitialErrorDraw draw = InitialErrorDraw::normal);

}  // namespace navmc::nav

namespace navmc::nav {

// Pieces both estimators share (ins_estimator.cpp).

/// Throws DivergenceError (at t, "... after `where`") for a non-finite or non-positive
/// variance or a non-finite state.
void check_covariance_and_state(const StateMat& P, const InsState& x, Ticks t, std::string_view where);
/// One update's record: time, type, the innovation ν (its rows are m), its covariance S and its NIS.
template <class Nu, class Cov>
void record_innovation(InnovationRecord& out, Ticks t, int type, const Nu& nu, const Cov& S, double nis) {
  out.t = t;
  out.type = type;
  out.m = static_cast<int>(nu.rows());
  out.nu = nu;
  out.S = S;
  out.nis = nis;
  out.rejected = false;
}
/// The record of an update refused by its gate and skipped (UpdateOptions::skip_outside_gate).
template <class Nu, class Cov>
void record_rejected(InnovationRecord& out, Ticks t, int type, const Nu& nu, const Cov& S, double nis) {
  record_innovation(out, t, type, nu, S, nis);
  out.rejected = true;
}
/// Throws the DivergenceError of an innovation outside its gate (NIS above `gate`), carrying
/// its record; every estimator's gate ends this way.
[[noreturn]] void refuse_innovation(Ticks t, int type, std::string_view type_name, const MeasVec& nu, const MeasMat& S,
                                    double nis, double gate);
/// Throws ConfigError for a measurement of m rows outside [1, kMaxMeasurementDim] or an R not m × m.
void require_measurement_dim(int m, const Eigen::Ref<const Eigen::MatrixXd>& R, std::string_view type_name);
/// The attitude reset after feeding back δx̂: P ← G P Gᵀ on the attitude rows and columns,
/// G = I − ½[δψ̂×] (the error after the reset is log(exp(−δψ̂) exp(δψ))).
void reset_attitude_covariance(const StateVec& dx, StateMat& P);
/// One IMU interval of a state and its mechanization: the measured increments corrected with
/// the state's sensor estimates, (Δ − b·dt)/(1 + s) per axis (corrected_increment), then the
/// strapdown step; x.pva follows the mechanization and x.f_ib_b, x.omega_ib_b are the
/// corrected rates (set_rates).
inline ImuIncrement corrected_increment(const ImuIncrement& measured, const InsState& x, double dt) {
  ImuIncrement c;
  c.dtheta_ib_b = (measured.dtheta_ib_b - x.b_g * dt).cwiseQuotient(Vec3::Ones() + x.s_g);
  c.dv_ib_b = (measured.dv_ib_b - x.b_a * dt).cwiseQuotient(Vec3::Ones() + x.s_a);
  return c;
}
/// The corrected rates of one interval's corrected increments into x.f_ib_b, x.omega_ib_b.
inline void set_rates(const ImuIncrement& c, double dt, InsState& x) {
  x.f_ib_b = c.dv_ib_b / dt;
  x.omega_ib_b = c.dtheta_ib_b / dt;
}
inline void mechanize(const StrapdownConfig& cfg, const ImuIncrement& measured, double dt, InsState& x,
                      StrapdownState& mech) {
  const ImuIncrement c = corrected_increment(measured, x, dt);
  strapdown_step(cfg, mech, c, dt);
  x.pva = mech.pva;
  set_rates(c, dt, x);
}

/// The mechanization's quantities over one covariance interval, averaged for its dynamics
/// (or over a trailing window of IMU steps: InsFilterConfig::rate_window_s).
class CovarianceInterval {
 public:
  static constexpr int kMaxWindow = 1024;
  /// The rates of point() are the mean of the last `steps` IMU steps (≤ kMaxWindow; 0: the
  /// interval's mean). Call before the first add().
  void set_window(int steps) { window_ = steps; }
  /// After each IMU step of the estimate x.
  void add(const InsState& x) {
    sum_f_ += x.f_ib_b;
    sum_w_ += x.omega_ib_b;
    ++steps_;
    if (window_ > 0) {
      ring_f_[static_cast<std::size_t>(next_)] = x.f_ib_b;
      ring_w_[static_cast<std::size_t>(next_)] = x.omega_ib_b;
      next_ = (next_ + 1) % window_;
      filled_ = std::min(filled_ + 1, window_);
    }
  }
  int steps() const { return steps_; }
  /// The window's mean angular rate (set_window()), or `fallback` without a window.
  Vec3 window_omega(const Vec3& fallback) const;
  /// The dynamics point at the interval's end: the estimate x with the interval-mean rates.
  DynamicsPoint point(const InsState& x) const;
  void reset() {
    steps_ = 0;
    sum_f_.setZero();
    sum_w_.setZero();
  }

 private:
  int steps_ = 0;
  Vec3 sum_f_ = Vec3::Zero(), sum_w_ = Vec3::Zero();
  int window_ = 0, next_ = 0, filled_ = 0;
  std::array<Vec3, kMaxWindow> ring_f_, ring_w_;  ///< the window's last steps (window_ > 0)
};

/// After the mechanization's PVA was corrected: its epoch terms follow, and its history moves
/// with them so the mid-interval extrapolation sees no jump.
void follow_corrected_state(StrapdownState& mech);

}  // namespace navmc::nav
