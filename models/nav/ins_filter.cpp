#include "nav/ins_filter.hpp"

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/Cholesky>
#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

const char* to_string(MeasurementType t) {
  switch (t) {
    case MeasurementType::gnss_position: return "gnss_position";
    case MeasurementType::gnss_velocity: return "gnss_velocity";
    case MeasurementType::egi_position: return "egi_position";
    case MeasurementType::egi_velocity: return "egi_velocity";
    case MeasurementType::egi_attitude: return "egi_attitude";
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
}

InsFilter::InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period)
    : cfg_(cfg), t_(t0), imu_period_(imu_period), dt_(to_seconds(imu_period)) {
  require(imu_period > 0, "imu_period_ns", imu_period, "must be positive");
  cfg_.validate(imu_period);
  imu_per_cov_ = static_cast<int>(period_from_rate_hz(cfg_.covariance_rate_hz, "covariance_rate_hz") / imu_period);
  mech_ = make_strapdown_state(initial);
  P_.setZero();
  const Vec3 sa = Vec3::Constant(cfg_.noise.accel_bias.sigma), sg = Vec3::Constant(cfg_.noise.gyro_bias.sigma);
  const Vec3 ka = Vec3::Constant(cfg_.noise.accel_scale.sigma), kg = Vec3::Constant(cfg_.noise.gyro_scale.sigma);
  P_.diagonal() << cfg_.init_sigma_pos_m.cwiseAbs2(), cfg_.init_sigma_vel_mps.cwiseAbs2(),
      cfg_.init_sigma_att_rad.cwiseAbs2(), sa.cwiseAbs2(), sg.cwiseAbs2(), ka.cwiseAbs2(), kg.cwiseAbs2();
  for (int m = 1; m <= 9; ++m) {
    gate_[m] = cfg_.gate_probability > 0.0
                   ? boost::math::quantile(boost::math::complement(boost::math::chi_squared(m), cfg_.gate_probability))
                   : INFINITY;
  }
}

void InsFilter::propagate(const ImuIncrement& measured) {
  ImuIncrement c;
  c.dtheta_ib_b = (measured.dtheta_ib_b - b_g_ * dt_).cwiseQuotient(Vec3::Ones() + s_g_);
  c.dv_ib_b = (measured.dv_ib_b - b_a_ * dt_).cwiseQuotient(Vec3::Ones() + s_a_);
  strapdown_step(cfg_.strapdown, mech_, c, dt_);
  t_ += imu_period_;
  last_f_ = c.dv_ib_b / dt_;
  last_omega_ = c.dtheta_ib_b / dt_;
  sum_f_ += last_f_;
  sum_w_ += last_omega_;
  if (++pending_ >= imu_per_cov_) flush_covariance();
}

void InsFilter::flush_covariance() {
  if (pending_ == 0) return;
  DynamicsPoint x;
  x.pva = mech_.pva;
  x.C_b_n = mech_.pva.q_b_n.toRotationMatrix();
  x.f_ib_b = sum_f_ / pending_;
  x.omega_ib_b = sum_w_ / pending_;
  x.s_a = s_a_;
  x.s_g = s_g_;
  const double T = pending_ * dt_;
  propagate_covariance(error_dynamics(x, cfg_.noise), process_noise_density(x, cfg_.noise), T, P_);
  P_ = 0.5 * (P_ + P_.transpose());
  pending_ = 0;
  sum_f_.setZero();
  sum_w_.setZero();
  check_state("covariance propagation");
}

void InsFilter::check_state(const char* where) const {
  // The diagonal suffices: a non-finite off-diagonal element reaches the diagonal at the next
  // propagation or update, and a covariance with a non-positive variance is not PD.
  for (int i = 0; i < kNumStates; ++i) {
    if (!std::isfinite(P_(i, i))) throw DivergenceError(t_, std::string("non-finite covariance after ") + where);
    if (!(P_(i, i) > 0.0)) {
      throw DivergenceError(t_, std::string("covariance diagonal ") + std::to_string(i) + " not positive after " + where);
    }
  }
  const earth::Pva& p = mech_.pva;
  if (!std::isfinite(p.pos.lat) || !std::isfinite(p.pos.lon) || !std::isfinite(p.pos.h) || !p.v_eb_n.allFinite() ||
      !p.q_b_n.coeffs().allFinite() || !b_a_.allFinite() || !b_g_.allFinite() || !s_a_.allFinite() ||
      !s_g_.allFinite()) {
    throw DivergenceError(t_, std::string("non-finite state after ") + where);
  }
}

template <int M>
InnovationRecord InsFilter::update(MeasurementType type, const Eigen::Matrix<double, M, 1>& nu,
                                   const Eigen::Matrix<double, M, kNumStates>& H, const Eigen::Matrix<double, M, M>& R) {
  static_assert(M >= 1 && M <= 9);
  flush_covariance();
  // Coefficient-based (lazy) products: at these small fixed sizes they unroll and vectorize,
  // where Eigen's default GEMM path spends most of its time packing.
  const Eigen::Matrix<double, kNumStates, M> PHt = P_.lazyProduct(H.transpose());
  const Eigen::Matrix<double, M, M> S = H.lazyProduct(PHt) + R;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success || !nu.allFinite()) {
    throw DivergenceError(t_, std::string(to_string(type)) + " innovation covariance not positive definite");
  }
  const double nis = nu.dot(llt.solve(nu));
  if (!(nis <= gate_[M])) {
    throw DivergenceError(t_, std::string(to_string(type)) + " innovation outside its gate (NIS " +
                                  std::to_string(nis) + " > " + std::to_string(gate_[M]) + ")");
  }
  const Eigen::Matrix<double, kNumStates, M> K = llt.solve(PHt.transpose()).transpose();
  const StateVec dx = K * nu;
  // Joseph form P = (I − KH) P (I − KH)ᵀ + K R Kᵀ, multiplied out (exactly the same terms):
  // P − K (HP) − (HP)ᵀ Kᵀ + K S Kᵀ, S = HPHᵀ + R — O(n²m) instead of O(n³).
  const Eigen::Matrix<double, kNumStates, M> KS = K.lazyProduct(S);
  const Eigen::Matrix<double, kNumStates, kNumStates> KHP = K.lazyProduct(PHt.transpose());
  P_ += KS.lazyProduct(K.transpose()) - KHP - KHP.transpose();
  apply_correction(dx);
  P_ = 0.5 * (P_ + P_.transpose());
  check_state(to_string(type));

  InnovationRecord rec;
  rec.t = t_;
  rec.type = type;
  rec.m = M;
  rec.nu.head<M>() = nu;
  rec.S.topLeftCorner<M, M>() = S;
  rec.nis = nis;
  return rec;
}

void InsFilter::apply_correction(const StateVec& dx) {
  // Feedback: subtract the estimated errors (δx = estimate − truth).
  earth::Pva& p = mech_.pva;
  p.pos = earth::lla_plus_ned(p.pos, -dx.segment<3>(kIdxP));
  p.v_eb_n -= dx.segment<3>(kIdxV);
  const Vec3 dpsi = dx.segment<3>(kIdxPsi);
  p.q_b_n = (att::quat_from_rotvec(-dpsi) * p.q_b_n).normalized();
  b_a_ -= dx.segment<3>(kIdxBa);
  b_g_ -= dx.segment<3>(kIdxBg);
  s_a_ -= dx.segment<3>(kIdxSa);
  s_g_ -= dx.segment<3>(kIdxSg);
  // Reset Jacobian of the attitude error: δψ⁺ = log(exp(−δψ̂) exp(δψ)) ≈ (I − ½[δψ̂×]) δψ − δψ̂.
  const Mat3 G = Mat3::Identity() - 0.5 * att::skew(dpsi);
  P_.block<3, kNumStates>(kIdxPsi, 0) = G * P_.block<3, kNumStates>(kIdxPsi, 0);
  P_.block<kNumStates, 3>(0, kIdxPsi) = P_.block<kNumStates, 3>(0, kIdxPsi) * G.transpose();
  // The mechanization's epoch terms follow the corrected state; its history moves with them
  // so the mid-interval extrapolation sees no jump.
  const EpochTerms now = epoch_terms(p);
  mech_.prev.omega_in_n += now.omega_in_n - mech_.now.omega_in_n;
  mech_.prev.a_gc_n += now.a_gc_n - mech_.now.a_gc_n;
  mech_.prev.pos_rate += now.pos_rate - mech_.now.pos_rate;
  mech_.now = now;
}

earth::Lla lever_arm_position(const earth::Pva& p, const Vec3& lever_b) {
  const Vec3 r_e = earth::ecef_from_lla(p.pos) + earth::C_n_e(p.pos.lat, p.pos.lon) * (p.q_b_n * lever_b);
  return earth::lla_from_ecef(r_e);
}

Vec3 lever_arm_velocity(const earth::Pva& p, const Vec3& omega_ib_b, const Vec3& lever_b) {
  const Mat3 C = p.q_b_n.toRotationMatrix();
  const Vec3 w_eb = omega_ib_b - C.transpose() * earth::omega_ie_n(p.pos.lat);
  return p.v_eb_n + C * w_eb.cross(lever_b);
}

Linearized3 position_measurement(const earth::Pva& est, const Vec3& lever_b, const earth::Lla& z) {
  Linearized3 m;
  const Mat3 C = est.q_b_n.toRotationMatrix();
  m.nu = earth::ned_offset(lever_arm_position(est, lever_b), z);
  m.H.block<3, 3>(0, kIdxP) = -Mat3::Identity();
  m.H.block<3, 3>(0, kIdxPsi) = att::skew(C * lever_b);
  return m;
}

Linearized3 velocity_measurement(const earth::Pva& est, const Vec3& omega_ib_b, const Vec3& lever_b, const Vec3& z_n) {
  Linearized3 m;
  const Mat3 C = est.q_b_n.toRotationMatrix();
  const Vec3 w_eb = omega_ib_b - C.transpose() * earth::omega_ie_n(est.pos.lat);
  m.nu = z_n - lever_arm_velocity(est, omega_ib_b, lever_b);
  m.H.block<3, 3>(0, kIdxV) = -Mat3::Identity();
  m.H.block<3, 3>(0, kIdxPsi) = att::skew(C * w_eb.cross(lever_b));
  const Mat3 ClX = C * att::skew(lever_b);
  m.H.block<3, 3>(0, kIdxBg) = -ClX;
  m.H.block<3, 3>(0, kIdxSg) = -ClX * omega_ib_b.asDiagonal();
  return m;
}

Linearized3 attitude_measurement(const earth::Pva& est, const Quat& q_m_b, const Quat& z_q_m_n) {
  Linearized3 m;
  m.nu = att::rotvec_from_quat(z_q_m_n * (est.q_b_n * q_m_b).conjugate());
  m.H.block<3, 3>(0, kIdxPsi) = -Mat3::Identity();
  return m;
}

InnovationRecord InsFilter::update_position(MeasurementType type, const earth::Lla& z, const Vec3& lever_b,
                                            const Mat3& R) {
  const Linearized3 m = position_measurement(mech_.pva, lever_b, z);
  return update<3>(type, m.nu, m.H, R);
}

InnovationRecord InsFilter::update_velocity(MeasurementType type, const Vec3& z_n, const Vec3& lever_b, const Mat3& R) {
  const Linearized3 m = velocity_measurement(mech_.pva, last_omega_, lever_b, z_n);
  return update<3>(type, m.nu, m.H, R);
}

InnovationRecord InsFilter::update_attitude(MeasurementType type, const Quat& z_q_m_n, const Quat& q_m_b, const Mat3& R) {
  const Linearized3 m = attitude_measurement(mech_.pva, q_m_b, z_q_m_n);
  return update<3>(type, m.nu, m.H, R);
}

StateVec InsFilter::error_against(const FilterTruth& t) const {
  StateVec e;
  e.segment<3>(kIdxP) = position_error_n(mech_.pva.pos, t.pva.pos);
  e.segment<3>(kIdxV) = mech_.pva.v_eb_n - t.pva.v_eb_n;
  e.segment<3>(kIdxPsi) = attitude_error_n(mech_.pva.q_b_n, t.pva.q_b_n);
  e.segment<3>(kIdxBa) = b_a_ - t.accel_bias;
  e.segment<3>(kIdxBg) = b_g_ - t.gyro_bias;
  e.segment<3>(kIdxSa) = s_a_ - t.accel_scale;
  e.segment<3>(kIdxSg) = s_g_ - t.gyro_scale;
  return e;
}

earth::Pva perturbed_initial_estimate(const earth::Pva& truth, const InsFilterConfig& cfg, RandomStream& s) {
  earth::Pva e = truth;
  Vec3 dp, dv, dpsi;
  for (int i = 0; i < 3; ++i) dp[i] = cfg.init_sigma_pos_m[i] * s.normal();
  for (int i = 0; i < 3; ++i) dv[i] = cfg.init_sigma_vel_mps[i] * s.normal();
  for (int i = 0; i < 3; ++i) dpsi[i] = cfg.init_sigma_att_rad[i] * s.normal();
  e.pos = earth::lla_plus_ned(truth.pos, dp);
  e.v_eb_n = truth.v_eb_n + dv;
  e.q_b_n = (att::quat_from_rotvec(dpsi) * truth.q_b_n).normalized();
  return e;
}

template InnovationRecord InsFilter::update<3>(MeasurementType, const Eigen::Matrix<double, 3, 1>&,
                                               const Eigen::Matrix<double, 3, kNumStates>&,
                                               const Eigen::Matrix<double, 3, 3>&);
}  // namespace navmc::nav
