#include "nav/ins_estimator.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

const char* to_string(EstimatorType t) {
  switch (t) {
    case EstimatorType::ekf: return "ekf";
    case EstimatorType::ukf: return "ukf";
  }
  return "unknown";
}

void InsFilterConfig::validate(Ticks imu_period) const {
  strapdown.validate();
  require(std::isfinite(noise.accel_psd) && noise.accel_psd >= 0.0, "noise.accel_psd", noise.accel_psd,
          "must be finite and >= 0");
  require(std::isfinite(noise.gyro_psd) && noise.gyro_psd >= 0.0, "noise.gyro_psd", noise.gyro_psd,
          "must be finite and >= 0");
  noise.accel_bias.validate("noise.accel_bias");
  noise.gyro_bias.validate("noise.gyro_bias");
  noise.accel_scale.validate("noise.accel_scale");
  noise.gyro_scale.validate("noise.gyro_scale");
  const Ticks cov = period_from_rate_hz(covariance_rate_hz, "covariance_rate_hz");
  require(cov % imu_period == 0, "covariance_rate_hz", covariance_rate_hz, "must divide the IMU rate");
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(init_sigma_pos_m[i]) && init_sigma_pos_m[i] > 0.0, "init_sigma_pos_m", init_sigma_pos_m[i],
            "must be positive");
    require(std::isfinite(init_sigma_vel_mps[i]) && init_sigma_vel_mps[i] > 0.0, "init_sigma_vel_mps",
            init_sigma_vel_mps[i], "must be positive");
    require(std::isfinite(init_sigma_att_rad[i]) && init_sigma_att_rad[i] > 0.0, "init_sigma_att_rad",
            init_sigma_att_rad[i], "must be positive");
  }
  require(std::isfinite(gate_probability) && gate_probability >= 0.0 && gate_probability < 0.5, "gate_probability",
          gate_probability, "must be in [0, 0.5)");
  require(std::isfinite(rate_window_s) && rate_window_s >= 0.0 &&
              rate_window_s <= CovarianceInterval::kMaxWindow * to_seconds(imu_period) + 1e-12,
          "rate_window_s", rate_window_s,
          ("must be >= 0 and at most " + std::to_string(CovarianceInterval::kMaxWindow) + " IMU steps").c_str());
  if (type == EstimatorType::ukf) unscented.validate(kNumStates);
  aiding_errors.validate("aiding_errors");
  require(type == EstimatorType::ekf || !track_output_errors, "track_output_errors", to_string(type),
          "is the extended filter's (the unscented filter reports its output's sigma only)");
  require(type == EstimatorType::ekf || aiding_errors.groups.empty(), "aiding_errors", to_string(type),
          "are states of the extended filter only (the unscented filter treats the aiding errors as white)");
}

StateMat InsFilterConfig::initial_covariance() const {
  StateMat P = StateMat::Zero();
  const Vec3 sa = Vec3::Constant(noise.accel_bias.sigma), sg = Vec3::Constant(noise.gyro_bias.sigma);
  const Vec3 ka = Vec3::Constant(noise.accel_scale.sigma), kg = Vec3::Constant(noise.gyro_scale.sigma);
  P.diagonal() << init_sigma_pos_m.cwiseAbs2(), init_sigma_vel_mps.cwiseAbs2(), init_sigma_att_rad.cwiseAbs2(),
      sa.cwiseAbs2(), sg.cwiseAbs2(), ka.cwiseAbs2(), kg.cwiseAbs2();
  return P;
}

void UnscentedParams::validate(int n, const std::string& prefix) const {
  require(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0, prefix + ".alpha", alpha, "must be in (0, 1]");
  require(std::isfinite(beta) && beta >= 0.0, prefix + ".beta", beta, "must be finite and >= 0");
  require(std::isfinite(kappa) && n + kappa > 0.0, prefix + ".kappa", kappa,
          ("must be finite with n + kappa > 0 (n = " + std::to_string(n) + " states)").c_str());
}

NisGate::NisGate(double p) {
  gate_[0] = INFINITY;
  for (int m = 1; m <= kMaxMeasurementDim; ++m) {
    gate_[static_cast<std::size_t>(m)] =
        p > 0.0 ? boost::math::quantile(boost::math::complement(boost::math::chi_squared(m), p)) : INFINITY;
  }
}



void check_covariance_and_state(const StateMat& P, const InsState& x, Ticks t, std::string_view where) {
  // The diagonal suffices: a non-finite off-diagonal element reaches the diagonal at the next
  // propagation or update, and a covariance with a non-positive variance is not PD.
  for (int i = 0; i < kNumStates; ++i) {
    if (!std::isfinite(P(i, i))) throw DivergenceError(t, "non-finite covariance after " + std::string(where));
    if (!(P(i, i) > 0.0)) {
      throw DivergenceError(t, "covariance diagonal " + std::to_string(i) + " not positive after " + std::string(where));
    }
  }
  const earth::Pva& p = x.pva;
  if (!std::isfinite(p.pos.lat) || !std::isfinite(p.pos.lon) || !std::isfinite(p.pos.h) || !p.v_eb_n.allFinite() ||
      !p.q_b_n.coeffs().allFinite() || !x.b_a.allFinite() || !x.b_g.allFinite() || !x.s_a.allFinite() ||
      !x.s_g.allFinite()) {
    throw DivergenceError(t, "non-finite state after " + std::string(where));
  }
}

void refuse_innovation(Ticks t, int type, std::string_view type_name, const MeasVec& nu, const MeasMat& S,
                       double nis, double gate) {
  InnovationRecord refused;
  record_innovation(refused, t, type, nu, S, nis);
  throw DivergenceError(t,
                        std::string(type_name) + " innovation outside its gate (NIS " + std::to_string(nis) + " > " +
                            std::to_string(gate) + ")",
                        refused);
}

void InsEstimator::reset_aiding_error(int i) {
  throw ConfigError("aiding_errors", std::to_string(i), "this estimator has no aiding-error states to reset");
}

void InsEstimator::transition_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>&,
                                            const Eigen::Ref<const Eigen::MatrixXd>&) {
  throw ConfigError("aiding_errors", std::to_string(offset), "this estimator has no aiding-error states to move");
}

void InsEstimator::reset_aiding_errors(int offset, const Eigen::Ref<const Eigen::MatrixXd>&) {
  throw ConfigError("aiding_errors", std::to_string(offset), "this estimator has no aiding-error states to reset");
}

void InsEstimator::follow_reported_sigma(int i, double) {
  throw ConfigError("aiding_errors", std::to_string(i), "this estimator has no aiding-error states to follow a sigma");
}

void require_measurement_dim(int m, const Eigen::Ref<const Eigen::MatrixXd>& R, std::string_view type_name) {
  // The names are built only on failure: this runs at every update.
  if (m < 1 || m > kMaxMeasurementDim) {
    throw ConfigError(std::string(type_name) + ".dim", std::to_string(m), "must be in [1, kMaxMeasurementDim = 48]");
  }
  if (R.rows() != m || R.cols() != m) {
    throw ConfigError(std::string(type_name) + ".R", std::to_string(R.rows()) + "x" + std::to_string(R.cols()),
                      "must be dim x dim");
  }
}

void reset_attitude_covariance(const StateVec& dx, StateMat& P) {
  // Reset Jacobian of the attitude error: δψ⁺ = log(exp(−δψ̂) exp(δψ)) ≈ (I − ½[δψ̂×]) δψ − δψ̂.
  const Mat3 G = Mat3::Identity() - 0.5 * att::skew(dx.segment<3>(kIdxPsi));
  P.block<3, kNumStates>(kIdxPsi, 0) = G * P.block<3, kNumStates>(kIdxPsi, 0);
  P.block<kNumStates, 3>(0, kIdxPsi) = P.block<kNumStates, 3>(0, kIdxPsi) * G.transpose();
}

Vec3 CovarianceInterval::window_omega(const Vec3& fallback) const {
  if (window_ == 0 || filled_ == 0) return fallback;
  Vec3 w = Vec3::Zero();
  for (int i = 0; i < filled_; ++i) w += ring_w_[static_cast<std::size_t>((next_ - filled_ + i + window_) % window_)];
  return w / filled_;
}

DynamicsPoint CovarianceInterval::point(const InsState& x) const {
  DynamicsPoint p;
  p.pva = x.pva;
  p.C_b_n = x.pva.q_b_n.toRotationMatrix();
  if (window_ > 0) {  // summed afresh in step order: the same value whatever the intervals
    Vec3 f = Vec3::Zero(), w = Vec3::Zero();
    for (int i = 0; i < filled_; ++i) {
      const auto j = static_cast<std::size_t>((next_ - filled_ + i + window_) % window_);
      f += ring_f_[j];
      w += ring_w_[j];
    }
    p.f_ib_b = f / filled_;
    p.omega_ib_b = w / filled_;
  } else {
    p.f_ib_b = sum_f_ / steps_;
    p.omega_ib_b = sum_w_ / steps_;
  }
  p.s_a = x.s_a;
  p.s_g = x.s_g;
  return p;
}

void follow_corrected_state(StrapdownState& mech) {
  // The mechanization's epoch terms follow the corrected state; its history moves with them
  // so the mid-interval extrapolation sees no jump.
  const EpochTerms now = epoch_terms(mech.pva);
  mech.prev.omega_in_n += now.omega_in_n - mech.now.omega_in_n;
  mech.prev.a_gc_n += now.a_gc_n - mech.now.a_gc_n;
  mech.prev.pos_rate += now.pos_rate - mech.now.pos_rate;
  mech.now = now;
}

const char* to_string(InitialErrorDraw d) { return d == InitialErrorDraw::sign ? "sign" : "normal"; }

earth::Pva perturbed_initial_estimate(const earth::Pva& truth, const InsFilterConfig& cfg, RandomStream& s,
                                      InitialErrorDraw draw) {
  const auto deviate = [&] {
    const double z = s.normal();
    return draw == InitialErrorDraw::sign ? (z < 0.0 ? -1.0 : 1.0) : z;
  };
  earth::Pva e = truth;
  Vec3 dp, dv, dpsi;
  for (int i = 0; i < 3; ++i) dp[i] = cfg.init_sigma_pos_m[i] * deviate();
  for (int i = 0; i < 3; ++i) dv[i] = cfg.init_sigma_vel_mps[i] * deviate();
  for (int i = 0; i < 3; ++i) dpsi[i] = cfg.init_sigma_att_rad[i] * deviate();
  e.pos = earth::lla_plus_ned(truth.pos, dp);
  e.v_eb_n = truth.v_eb_n + dv;
  e.q_b_n = (att::quat_from_rotvec(dpsi) * truth.q_b_n).normalized();
  return e;
}

}  // namespace navmc::nav
