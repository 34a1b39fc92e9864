#pragma once
/// @file ins_ukf.hpp
/// The unscented variant of the 21-state closed-loop error-state filter (the paper's §4
/// future work): the same error model, navigation state and feedback as the extended filter
/// (ins_filter.hpp), with the covariance carried by sigma points instead of Jacobians.
///
/// Sigma points live on the error state (δx = estimate − truth, error_state.hpp). For the
/// 2n + 1 scaled points e_i of N(0, P) (unscented.hpp), the truth hypothesis of point i is
/// T_i = x̂ ⊞ (−e_i) (nav_state.hpp: the feedback of e_i), so a large attitude error is a
/// hypothesis turned by a finite rotation, not a small angle.
///  - Propagation over one covariance interval: each hypothesis runs its own strapdown on the
///    IMU increments corrected with its own sensor states, beside the estimate. At the end
///    the errors e_i' = x̂' ⊟ T_i' (navigation blocks; the sensor blocks by their Φ), their
///    weighted mean ē and P' = Σ W_c (e_i' − ē)(e_i' − ē)ᵀ + Q_d, with Q_d of the same
///    process noise as the extended filter (error_state.hpp discretize()); the estimate then
///    moves to the hypotheses' mean, x̂ ⊞ (−ē) (with the attitude reset of P).
///  - Update with a measurement model (measurement.hpp): ν_i = z ⊟ h(T_i), ν̄ = Σ W_m ν_i,
///    S = Σ W_c (ν_i − ν̄)(ν_i − ν̄)ᵀ + R, P_eν = Σ W_c e_i (ν_i − ν̄)ᵀ; since T_i is x̂ less
///    e_i, ν_i − ν̄ ≈ −H e_i, so the gain on δx is K = −P_eν S⁻¹ (= P Hᵀ S⁻¹ for a linear
///    model); δx̂ = K ν̄, P ← P − K S Kᵀ, feedback x̂ ⊞ (−δx̂) and the attitude reset.
///    The hypotheses' corrected IMU rates come from the last raw increment and their own
///    sensor states (the velocity model's lever-arm term).
/// P is symmetrized after every step; a P whose Cholesky factor fails when the sigma points
/// are drawn ends the run with DivergenceError ("covariance not positive definite when
/// drawing sigma points").

#include <vector>

#include "nav/ins_estimator.hpp"

namespace navmc::nav {

class InsUkf final : public InsEstimator {
 public:
  InsUkf(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);

  void propagate(const ImuIncrement& measured) override;
  void update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
              std::string_view type_name, InnovationRecord& out, const UpdateOptions& options) override;
  using InsEstimator::update;
  void flush_covariance() override;

  Ticks time() const override { return t_; }
  const InsState& state() const override { return x_; }
  const StateMat& P() const override { return P_; }
  Vec3 dynamics_omega_ib_b() const override { return interval_.window_omega(x_.omega_ib_b); }

  /// The weights of the scaled unscented transform for n states (unscented.hpp).
  struct Weights {
    double spread = 0.0;  ///< √(n + λ)
    double m0 = 0.0, c0 = 0.0, i = 0.0;  ///< W0m, W0c, and every other point's weight
  };
  static Weights weights(const UnscentedParams& p, int n);

 private:
  /// One sigma point: its error sample and its truth hypothesis with its own mechanization.
  struct Hypothesis {
    StateVec e = StateVec::Zero();
    InsState x;
    StrapdownState mech;
  };
  /// Draws the 2n points of N(0, P) (the zero point is the estimate itself) into hyp_.
  void draw_sigma_points(std::string_view where);
  void feedback(const StateVec& dx);

  InsFilterConfig cfg_;
  Weights w_;
  Ticks t_;
  Ticks imu_period_;
  double dt_;
  int imu_per_cov_;
  StrapdownState mech_;
  InsState x_;
  StateMat P_;
  std::vector<Hypothesis> hyp_;   ///< 2n, reused
  CovarianceInterval interval_;   ///< the current interval (its sigma points are drawn when it starts)
  ImuIncrement raw_;              ///< the last measured increments
  NisGate gate_;
};

}  // namespace navmc::nav
