#include "nav/ins_ukf.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/error.hpp"

namespace navmc::nav {

InsUkf::Weights InsUkf::weights(const UnscentedParams& p, int n) {
  const double nd = static_cast<double>(n);
  const double lambda = p.alpha * p.alpha * (nd + p.kappa) - nd;
  Weights w;
  w.spread = std::sqrt(nd + lambda);
  w.m0 = lambda / (nd + lambda);
  w.c0 = w.m0 + 1.0 - p.alpha * p.alpha + p.beta;
  w.i = 1.0 / (2.0 * (nd + lambda));
  return w;
}

InsUkf::InsUkf(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period)
    : cfg_(cfg), t_(t0), imu_period_(imu_period), dt_(to_seconds(imu_period)),
      gate_((require(imu_period > 0, "imu_period_ns", imu_period, "must be positive"),
             cfg_.unscented.validate(kNumStates), cfg_.validate(imu_period), cfg_.gate_probability)) {
  w_ = weights(cfg_.unscented, kNumStates);
  imu_per_cov_ = static_cast<int>(period_from_rate_hz(cfg_.covariance_rate_hz, "covariance_rate_hz") / imu_period);
  interval_.set_window(static_cast<int>(std::lround(cfg_.rate_window_s / dt_)));
  mech_ = make_strapdown_state(initial);
  x_.pva = mech_.pva;
  P_ = cfg_.initial_covariance();
  hyp_.resize(2 * kNumStates);
}

void InsUkf::draw_sigma_points(std::string_view where) {
  const Eigen::LLT<StateMat> llt(P_);
  if (llt.info() != Eigen::Success) {
    throw DivergenceError(t_, "covariance not positive definite when drawing sigma points (" + std::string(where) +
                                  ")");
  }
  const StateMat L = llt.matrixL();
  for (int j = 0; j < kNumStates; ++j) {
    for (int s = 0; s < 2; ++s) {
      Hypothesis& h = hyp_[static_cast<std::size_t>(2 * j + s)];
      h.e = (s == 0 ? w_.spread : -w_.spread) * L.col(j);
      h.x = retract(x_, -h.e);
      set_rates(corrected_increment(raw_, h.x, dt_), dt_, h.x);
      h.mech = mech_;
      h.mech.pva = h.x.pva;
      follow_corrected_state(h.mech);
    }
  }
}

void InsUkf::propagate(const ImuIncrement& measured) {
  if (interval_.steps() == 0) draw_sigma_points("propagation");
  raw_ = measured;
  mechanize(cfg_.strapdown, measured, dt_, x_, mech_);
  for (Hypothesis& h : hyp_) mechanize(cfg_.strapdown, measured, dt_, h.x, h.mech);
  t_ += imu_period_;
  interval_.add(x_);
  if (interval_.steps() >= imu_per_cov_) flush_covariance();
}

void InsUkf::flush_covariance() {
  if (interval_.steps() == 0) return;
  const DynamicsPoint p = interval_.point(x_);
  const double T = interval_.steps() * dt_;
  StateMat Phi, Qd;
  discretize(error_dynamics(p, cfg_.noise), process_noise_density(p, cfg_.noise), T, Phi, Qd);
  // The propagated errors: the navigation blocks from the hypotheses' own mechanizations,
  // the sensor blocks (held constant by each hypothesis over the interval) by their Φ.
  const Eigen::Matrix<double, 12, 1> phi_sensor = Phi.diagonal().tail<12>();
  StateVec mean = StateVec::Zero();
  for (Hypothesis& h : hyp_) {
    const StateVec e_nav = local(x_, h.x);
    h.e.head<9>() = e_nav.head<9>();
    h.e.tail<12>() = phi_sensor.cwiseProduct(h.e.tail<12>());
    mean += w_.i * h.e;
  }
  // The zero point (the estimate itself) has error 0 after the interval too.
  StateMat P = w_.c0 * mean * mean.transpose();
  for (const Hypothesis& h : hyp_) {
    const StateVec d = h.e - mean;
    P.noalias() += w_.i * d * d.transpose();
  }
  P_ = P + Qd;
  P_ = 0.5 * (P_ + P_.transpose());
  interval_.reset();
  // The estimate moves to the mean of the propagated hypotheses.
  feedback(mean);
  check_covariance_and_state(P_, x_, t_, "covariance propagation");
}

void InsUkf::update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
                    std::string_view type_name, InnovationRecord& out, const UpdateOptions& options) {
  const int m = model.dim();
  require_measurement_dim(m, R, type_name);
  if (!options.terms.empty()) {
    throw ConfigError(std::string(type_name), "aiding-error terms",
                      "the unscented filter has no aiding-error states (use the extended filter)");
  }
  flush_covariance();
  draw_sigma_points(type_name);
  // ν at the zero point (the estimate) and at every hypothesis.
  MeasVec nu0(m);
  model.innovation(x_, nu0);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeasurementDim, 2 * kNumStates> nus(
      m, static_cast<Eigen::Index>(hyp_.size()));
  MeasVec mean = w_.m0 * nu0;
  for (std::size_t i = 0; i < hyp_.size(); ++i) {
    model.innovation(hyp_[i].x, nus.col(static_cast<Eigen::Index>(i)));
    mean += w_.i * nus.col(static_cast<Eigen::Index>(i));
  }
  MeasVec d0 = nu0 - mean;
  MeasMat S = w_.c0 * d0 * d0.transpose() + R;
  Eigen::Matrix<double, kNumStates, Eigen::Dynamic, Eigen::ColMajor, kNumStates, kMaxMeasurementDim> Pen =
      Eigen::Matrix<double, kNumStates, Eigen::Dynamic, Eigen::ColMajor, kNumStates, kMaxMeasurementDim>::Zero(
          kNumStates, m);  // the zero point's error is 0
  for (std::size_t i = 0; i < hyp_.size(); ++i) {
    const MeasVec d = nus.col(static_cast<Eigen::Index>(i)) - mean;
    S.noalias() += w_.i * d * d.transpose();
    Pen.noalias() += w_.i * hyp_[i].e * d.transpose();
  }
  S = 0.5 * (S + S.transpose());
  const Eigen::LLT<MeasMat> llt(S);
  if (llt.info() != Eigen::Success || !mean.allFinite()) {
    throw DivergenceError(t_, std::string(type_name) + " innovation covariance not positive definite");
  }
  const double nis = mean.dot(llt.solve(mean));
  const double gate = options.gate > 0.0 ? options.gate : gate_[m];
  if (!(nis <= gate)) {
    if (!options.skip_outside_gate) refuse_innovation(t_, type, type_name, mean, S, nis, gate);
    record_rejected(out, t_, type, mean, S, nis);
    return;
  }
  // K = −P_eν S⁻¹ (see the file notes).
  const Eigen::Matrix<double, kNumStates, Eigen::Dynamic, Eigen::ColMajor, kNumStates, kMaxMeasurementDim> K =
      -llt.solve(Pen.transpose()).transpose();
  const StateVec dx = K * mean;
  P_ -= K * S * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  feedback(dx);
  check_covariance_and_state(P_, x_, t_, type_name);

  record_innovation(out, t_, type, mean, S, nis);
}

void InsUkf::feedback(const StateVec& dx) {
  x_ = retract(x_, -dx);  // leaves the rates
  reset_attitude_covariance(dx, P_);
  mech_.pva = x_.pva;
  follow_corrected_state(mech_);
}

}  // namespace navmc::nav
