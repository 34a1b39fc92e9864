#pragma once
/// @file ins_filter.hpp
/// The closed-loop error-state extended Kalman filter of the 21-state inertial error model,
/// shared by the EGI's loosely coupled filter and the radar's integrated navigation filter:
/// strapdown on corrected IMU increments, covariance propagation at its own rate with the
/// mechanization's quantities averaged in between, Joseph-form updates of any measurement
/// model (measurement.hpp) with innovation records, feedback of the estimated errors into
/// the navigation solution and the IMU corrections, and the attitude reset Jacobian.
/// State layout and dynamics: error_state.hpp; the interface: ins_estimator.hpp.

#include "nav/ins_estimator.hpp"

namespace navmc::nav {

class InsFilter final : public InsEstimator {
 public:
  InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);

  void propagate(const ImuIncrement& measured) override;
  /// ν and H from the model at the estimate; S = HPHᵀ + R, K = PHᵀS⁻¹, Joseph form.
  void update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
              std::string_view type_name, InnovationRecord& out) override;
  void flush_covariance() override;

  Ticks time() const override { return t_; }
  const InsState& state() const override { return x_; }
  const StateMat& P() const override { return P_; }

 private:
  /// The update with ν, H and R of M rows (M = Eigen::Dynamic: any size up to kMaxMeasurementDim).
  template <int M, class Nu, class Jac, class Noise>
  void update_rows(const Nu& nu, const Jac& H, const Noise& R, int type, std::string_view type_name,
                   InnovationRecord& out);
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
};

}  // namespace navmc::nav
