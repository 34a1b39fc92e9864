#include "nav/ins_filter.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

InsFilter::InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period)
    : cfg_(cfg), t_(t0), imu_period_(imu_period), dt_(to_seconds(imu_period)),
      gate_((require(imu_period > 0, "imu_period_ns", imu_period, "must be positive"), cfg_.validate(imu_period),
             cfg_.gate_probability)) {
  imu_per_cov_ = static_cast<int>(period_from_rate_hz(cfg_.covariance_rate_hz, "covariance_rate_hz") / imu_period);
  mech_ = make_strapdown_state(initial);
  x_.pva = mech_.pva;
  P_ = cfg_.initial_covariance();
}

void InsFilter::propagate(const ImuIncrement& measured) {
  mechanize(cfg_.strapdown, measured, dt_, x_, mech_);
  t_ += imu_period_;
  interval_.add(x_);
  if (interval_.steps() >= imu_per_cov_) flush_covariance();
}

// Flattened: the error dynamics, the noise density and the propagation inline into one loop nest
// (as when this filter was the only caller of them), saving their 21 × 21 temporaries.
[[gnu::flatten]] void InsFilter::flush_covariance() {
  if (interval_.steps() == 0) return;
  const DynamicsPoint x = interval_.point(x_);
  const double T = interval_.steps() * dt_;
  propagate_covariance(error_dynamics(x, cfg_.noise), process_noise_density(x, cfg_.noise), T, P_);
  P_ = 0.5 * (P_ + P_.transpose());
  interval_.reset();
  check_state("covariance propagation");
}

void InsFilter::check_state(std::string_view where) const {
  check_covariance_and_state(P_, x_, t_, where);
}

void InsFilter::update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
                       std::string_view type_name, InnovationRecord& out) {
  const int m = model.dim();
  require_measurement_dim(m, R, type_name);
  flush_covariance();
  if (const MeasurementModel3* m3 = model.three_rows()) {
    // Every aiding measurement so far: fixed-size storage and arithmetic throughout.
    Vec3 nu;
    Jacobian3 H;
    m3->linearize3(x_, nu, H);
    update_rows<3>(nu, H, R.topLeftCorner<3, 3>(), type, type_name, out);
  } else {
    MeasVec nu(m);
    MeasJacobian H(m, kNumStates);
    model.linearize(x_, nu, H);
    update_rows<Eigen::Dynamic>(nu, H, R, type, type_name, out);
  }
}

template <int M, class Nu, class Jac, class Noise>
void InsFilter::update_rows(const Nu& nu, const Jac& H, const Noise& R, int type, std::string_view type_name,
                            InnovationRecord& out) {
  constexpr int kMax = M == Eigen::Dynamic ? kMaxMeasurementDim : M;
  using Mat = Eigen::Matrix<double, M, M, Eigen::ColMajor, kMax, kMax>;
  using Gain = Eigen::Matrix<double, kNumStates, M, Eigen::ColMajor, kNumStates, kMax>;
  const auto m = static_cast<int>(nu.rows());
  // Coefficient-based (lazy) products: at these small fixed sizes they unroll and vectorize,
  // where Eigen's default GEMM path spends most of its time packing.
  const Gain PHt = P_.lazyProduct(H.transpose());
  const Mat S = H.lazyProduct(PHt) + R;
  const Eigen::LLT<Mat> llt(S);
  if (llt.info() != Eigen::Success || !nu.allFinite()) {
    throw DivergenceError(t_, std::string(type_name) + " innovation covariance not positive definite");
  }
  const double nis = nu.dot(llt.solve(nu));
  if (!(nis <= gate_[m])) {
    InnovationRecord refused;
    refused.t = t_;
    refused.type = type;
    refused.m = m;
    refused.nu = nu;
    refused.S = S;
    refused.nis = nis;
    throw DivergenceError(t_,
                          std::string(type_name) + " innovation outside its gate (NIS " + std::to_string(nis) + " > " +
                              std::to_string(gate_[m]) + ")",
                          refused);
  }
  const Gain K = llt.solve(PHt.transpose()).transpose();
  const StateVec dx = K * nu;
  // Joseph form P = (I − KH) P (I − KH)ᵀ + K R Kᵀ, multiplied out (exactly the same terms):
  // P − K (HP) − (HP)ᵀ Kᵀ + K S Kᵀ, S = HPHᵀ + R — O(n²m) instead of O(n³).
  const Gain KS = K.lazyProduct(S);
  const StateMat KHP = K.lazyProduct(PHt.transpose());
  P_ += KS.lazyProduct(K.transpose()) - KHP - KHP.transpose();
  apply_correction(dx);
  P_ = 0.5 * (P_ + P_.transpose());
  check_state(type_name);

  out.t = t_;
  out.type = type;
  out.m = m;
  out.nu = nu;
  out.S = S;
  out.nis = nis;
}

void InsFilter::apply_correction(const StateVec& dx) {
  // Feedback: remove the estimated errors (δx = estimate − truth): x ← x ⊞ (−δx̂).
  x_ = retract(x_, -dx);
  reset_attitude_covariance(dx, P_);
  mech_.pva = x_.pva;
  follow_corrected_state(mech_);
}

}  // namespace navmc::nav
