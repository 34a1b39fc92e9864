#pragma once
/// @file ins_filter.hpp
/// The closed-loop error-state extended Kalman filter of the 21-state inertial error model,
/// shared by the EGI's loosely coupled filter and the radar's integrated navigation filter:
/// strapdown on corrected IMU increments, covariance propagation at its own rate with the
/// mechanization's quantities averaged in between, Joseph-form updates of any measurement
/// model (measurement.hpp) with innovation records, feedback of the estimated errors into
/// the navigation solution and the IMU corrections, and the attitude reset Jacobian.
/// State layout and dynamics: error_state.hpp; the interface: ins_estimator.hpp.
///
/// With aiding-error states (InsFilterConfig::aiding_errors, aiding_error.hpp) the state is
/// [21 inertial errors, na aiding errors] and P is kept in blocks: P (21 × 21, propagated and
/// updated exactly as without them), P_xa (21 × na) and P_aa (na × na). The inertial block's
/// transition Φ carries P_xa, the aiding block's Φ_a (diag(φ) for Gauss–Markov states, the
/// clock's [[1, T], [0, 1]]) the rest. An update's H_a is −I on its type's group, or the
/// terms the navigator gives (UpdateOptions::terms); ν = z ⊟ h(x̂) + H_a â; the gain of
/// considered states is zero and every block follows the multiplied-out Joseph form, which
/// holds for any gain.

#include <vector>

#include "nav/ins_estimator.hpp"

namespace navmc::nav {

class InsFilter final : public InsEstimator {
 public:
  InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);

  void propagate(const ImuIncrement& measured) override;
  /// ν and H from the model at the estimate; S = HPHᵀ + R, K = PHᵀS⁻¹, Joseph form.
  void update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
              std::string_view type_name, InnovationRecord& out, const UpdateOptions& options) override;
  using InsEstimator::update;
  void reset_aiding_error(int i) override;
  void follow_reported_sigma(int i, double sigma) override;
  void transition_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>& F,
                                const Eigen::Ref<const Eigen::MatrixXd>& Q) override;
  void reset_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>& P) override;
  bool hand_over_output_errors(EgiOutput::HandOverMat& P, EgiOutput::HandOverMat& C) override;
  void flush_covariance() override;

  Ticks time() const override { return t_; }
  const InsState& state() const override { return x_; }
  const StateMat& P() const override { return P_; }
  Vec3 dynamics_omega_ib_b() const override { return interval_.window_omega(x_.omega_ib_b); }
  int aiding_error_dim() const override { return na_; }
  AidVec aiding_error_estimate() const override { return a_; }
  void full_covariance(Eigen::Ref<Eigen::MatrixXd> P) const override;

 private:
  /// The update with ν, H and R of M rows (M = Eigen::Dynamic: any size up to kMaxMeasurementDim).
  template <int M, class Nu, class Jac, class Noise>
  void update_rows(const Nu& nu, const Jac& H, const Noise& R, int type, std::string_view type_name,
                   InnovationRecord& out, const UpdateOptions& options);
  /// update() with aiding-error states.
  void update_aided(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
                    std::string_view type_name, InnovationRecord& out, const UpdateOptions& options);
  /// The same with aiding-error states: `group` is the type's group (−1: none).
  template <int M, class Nu, class Jac, class Noise>
  void update_rows_aided(const Nu& nu, const Jac& H, const Noise& R, int group, int type, std::string_view type_name,
                         InnovationRecord& out, const UpdateOptions& options);
  void check_state(std::string_view where) const;
  void apply_correction(const StateVec& dx);

  InsFilterConfig cfg_;
  Ticks t_;
  Ticks imu_period_;
  double dt_;
  int imu_per_cov_;
  StrapdownState mech_;  ///< the mechanization; its pva is x_.pva after every step
  InsState x_;
  StateMat P_;
  CovarianceInterval interval_;
  NisGate gate_;
  // Aiding-error states (na_ = 0: none, and none of these is touched).
  int na_ = 0;
  std::vector<int> group_of_type_;   ///< measurement type → its group (−1: none)
  std::vector<int> group_offset_;    ///< per group: its first state
  AidVec a_;                         ///< â
  AidVec sigma2_, tau_s_;            ///< per state: steady-state (clock: initial) σ², τ (clock: +inf)
  AidVec estimated_;                 ///< per state: 1 estimated, 0 considered (the gain's row factor)
  bool any_estimated_ = false, any_considered_ = false;
  struct ClockStates {
    int bias = 0;                    ///< its bias state (the drift follows)
    double psd_bias = 0.0, psd_drift = 0.0;
  };
  std::vector<ClockStates> clocks_;
  CrossMat Pxa_;
  AidMat Paa_;
  // Output-error tracking (track_output_errors): Cov(e_now, e_then[0:kEgiHandOverErrors]) of the inertial and the
  // aiding-error states, e_then the errors at the last hand-over.
  bool track_ = false;
  Eigen::Matrix<double, kNumStates, kEgiHandOverErrors> Cx_;
  Eigen::Matrix<double, Eigen::Dynamic, kEgiHandOverErrors, Eigen::ColMajor, kMaxAidingErrorStates, kEgiHandOverErrors> Ca_;
};

}  // namespace navmc::nav
