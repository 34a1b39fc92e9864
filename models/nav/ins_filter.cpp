#include "nav/ins_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

InsFilter::InsFilter(const InsFilterConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period)
    : cfg_(cfg), t_(t0), imu_period_(imu_period), dt_(to_seconds(imu_period)),
      gate_((require(imu_period > 0, "imu_period_ns", imu_period, "must be positive"), cfg_.validate(imu_period),
             cfg_.gate_probability)) {
  imu_per_cov_ = static_cast<int>(period_from_rate_hz(cfg_.covariance_rate_hz, "covariance_rate_hz") / imu_period);
  interval_.set_window(static_cast<int>(std::lround(cfg_.rate_window_s / dt_)));
  mech_ = make_strapdown_state(initial);
  x_.pva = mech_.pva;
  P_ = cfg_.initial_covariance();
  const AidingErrorConfig& aid = cfg_.aiding_errors;
  na_ = aid.dim();
  a_.setZero(na_);
  sigma2_.resize(na_);
  tau_s_.resize(na_);
  estimated_.resize(na_);
  int o = 0;
  for (std::size_t g = 0; g < aid.groups.size(); ++g) {
    const AidingErrorGroup& grp = aid.groups[g];
    if (grp.type >= 0) {
      if (grp.type >= static_cast<int>(group_of_type_.size())) {
        group_of_type_.resize(static_cast<std::size_t>(grp.type) + 1, -1);
      }
      group_of_type_[static_cast<std::size_t>(grp.type)] = static_cast<int>(g);
    }
    group_offset_.push_back(o);
    const bool clock = grp.dynamics == AidingErrorDynamics::clock;
    if (clock) clocks_.push_back({o, grp.clock_psd_bias, grp.clock_psd_drift});
    for (int i = 0; i < grp.size; ++i) {
      const double s = grp.sigma[static_cast<std::size_t>(i)];
      sigma2_[o + i] = s * s;
      tau_s_[o + i] = clock ? std::numeric_limits<double>::infinity() : grp.tau_s;  // a clock: no decay
      const bool est = grp.use == AidingErrorUse::estimated;
      estimated_[o + i] = est ? 1.0 : 0.0;
      any_estimated_ = any_estimated_ || est;
      any_considered_ = any_considered_ || !est;
    }
    o += grp.size;
  }
  Pxa_.setZero(kNumStates, na_);
  Paa_ = sigma2_.asDiagonal();
  track_ = cfg_.track_output_errors;
  Cx_ = P_.leftCols<kEgiHandOverErrors>();
  Ca_.setZero(na_, kEgiHandOverErrors);
}

bool InsFilter::hand_over_output_errors(EgiOutput::HandOverMat& P, EgiOutput::HandOverMat& C) {
  if (!track_) return false;
  flush_covariance();  // the error of this output, not of the last covariance epoch
  P = P_.topLeftCorner<kEgiHandOverErrors, kEgiHandOverErrors>();
  C = Cx_.topRows<kEgiHandOverErrors>();
  // The next interval starts from the errors now: Cov(e, e_now) is P's first kEgiHandOverErrors columns.
  Cx_ = P_.leftCols<kEgiHandOverErrors>();
  if (na_ > 0) Ca_ = Pxa_.topRows<kEgiHandOverErrors>().transpose();
  return true;
}

void InsFilter::transition_aiding_errors(int o, const Eigen::Ref<const Eigen::MatrixXd>& F,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  const auto k = static_cast<int>(F.rows());
  require(o >= 0 && k >= 1 && o + k <= na_ && F.cols() == k && Q.rows() == k && Q.cols() == k, "aiding_errors", o,
          "must name aiding-error states of this filter, with a square F and Q of their number");
  flush_covariance();
  // Fixed-capacity copies: the products below then need no heap (one per source message).
  const AidMat Fk = F;
  const AidVec a = Fk.lazyProduct(a_.segment(o, k));
  a_.segment(o, k) = a;
  const CrossMat Pxa = Pxa_.middleCols(o, k).lazyProduct(Fk.transpose());
  Pxa_.middleCols(o, k) = Pxa;
  const AidMat rows = Fk.lazyProduct(Paa_.middleRows(o, k));
  Paa_.middleRows(o, k) = rows;
  const AidMat cols = Paa_.middleCols(o, k).lazyProduct(Fk.transpose());
  Paa_.middleCols(o, k) = cols;
  Paa_.block(o, o, k, k) += Q;
  Paa_ = 0.5 * (Paa_ + Paa_.transpose());
  if (track_) {
    const Eigen::Matrix<double, Eigen::Dynamic, kEgiHandOverErrors, Eigen::ColMajor, kMaxAidingErrorStates, kEgiHandOverErrors> Ca =
        Fk.lazyProduct(Ca_.middleRows(o, k));
    Ca_.middleRows(o, k) = Ca;
  }
  for (int i = 0; i < k; ++i) sigma2_[o + i] = Paa_(o + i, o + i);
  check_state("aiding-error transition");
}

void InsFilter::reset_aiding_errors(int o, const Eigen::Ref<const Eigen::MatrixXd>& P) {
  const auto k = static_cast<int>(P.rows());
  require(o >= 0 && k >= 1 && o + k <= na_ && P.cols() == k, "aiding_errors", o,
          "must name aiding-error states of this filter, with a square P of their number");
  flush_covariance();
  a_.segment(o, k).setZero();
  Pxa_.middleCols(o, k).setZero();
  Paa_.middleRows(o, k).setZero();
  Paa_.middleCols(o, k).setZero();
  Paa_.block(o, o, k, k) = 0.5 * (P + P.transpose());
  if (track_) Ca_.middleRows(o, k).setZero();
  for (int i = 0; i < k; ++i) sigma2_[o + i] = Paa_(o + i, o + i);
  check_state("aiding-error reset");
}

void InsFilter::follow_reported_sigma(int i, double sigma) {
  if (i >= 0 && i < na_ && sigma * sigma == sigma2_[i]) return;  // the same σ (every message of a constant one)
  const bool clock = std::any_of(clocks_.begin(), clocks_.end(),
                                 [i](const ClockStates& c) { return i == c.bias || i == c.bias + 1; });
  require(i >= 0 && i < na_ && !clock, "aiding_errors", i, "is not a Gauss-Markov aiding-error state of this filter");
  require(std::isfinite(sigma) && sigma > 0.0, "aiding_errors.sigma", sigma, "must be finite and positive");
  const double p_new = sigma * sigma, p_old = sigma2_[i];
  flush_covariance();
  if (p_new < p_old) {  // corrected: a_new = f a_old + w, f = P_new / P_old
    const double f = p_new / p_old;
    a_[i] *= f;
    Pxa_.col(i) *= f;
    Paa_.row(i) *= f;
    Paa_.col(i) *= f;
    Paa_(i, i) += p_new * (1.0 - f);
    if (track_) Ca_.row(i) *= f;
  } else {  // grown: a_new = a_old + w
    Paa_(i, i) += p_new - p_old;
  }
  sigma2_[i] = p_new;
}

void InsFilter::reset_aiding_error(int i) {
  require(i >= 0 && i < na_, "aiding_errors", i, "is not an aiding-error state of this filter");
  flush_covariance();
  a_[i] = 0.0;
  Pxa_.col(i).setZero();
  Paa_.row(i).setZero();
  Paa_.col(i).setZero();
  Paa_(i, i) = sigma2_[i];
  if (track_) Ca_.row(i).setZero();
}

void InsFilter::full_covariance(Eigen::Ref<Eigen::MatrixXd> P) const {
  P.topLeftCorner<kNumStates, kNumStates>() = P_;
  if (na_ == 0) return;
  P.topRightCorner(kNumStates, na_) = Pxa_;
  P.bottomLeftCorner(na_, kNumStates) = Pxa_.transpose();
  P.bottomRightCorner(na_, na_) = Paa_;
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
  // Φ itself only when something besides P moves with it (the same P either way).
  StateMat Phi;
  propagate_covariance(error_dynamics(x, cfg_.noise), process_noise_density(x, cfg_.noise), T, P_,
                       na_ > 0 || track_ ? &Phi : nullptr);
  if (track_) {
    const Eigen::Matrix<double, kNumStates, kEgiHandOverErrors> PhiC = Phi.lazyProduct(Cx_);
    Cx_ = PhiC;
  }
  if (na_ > 0) {
    // The aiding errors: â ← φâ, P_xa ← Φ P_xa diag(φ), P_aa ← diag(φ) P_aa diag(φ) + σ²(1 − φ²).
    AidVec phi(na_), q(na_);
    for (int i = 0; i < na_; ++i) {
      phi[i] = std::exp(-T / tau_s_[i]);  // τ = +inf: 1
      q[i] = -sigma2_[i] * std::expm1(-2.0 * T / tau_s_[i]);
    }
    a_ = a_.cwiseProduct(phi);
    if (track_) Ca_ = phi.asDiagonal() * Ca_;
    const CrossMat PhiPxa = Phi.lazyProduct(Pxa_);
    Pxa_ = PhiPxa * phi.asDiagonal();
    Paa_ = phi.asDiagonal() * Paa_ * phi.asDiagonal();
    Paa_.diagonal() += q;
    // A clock's bias integrates its drift (φ = 1 for both above): Φ_c = I + T e_b e_dᵀ on
    // â, on P_xa's columns and on both sides of P_aa, then its Q.
    for (const ClockStates& c : clocks_) {
      const int b = c.bias, d = c.bias + 1;
      a_[b] += T * a_[d];
      if (track_) Ca_.row(b) += T * Ca_.row(d);
      Pxa_.col(b) += T * Pxa_.col(d);
      Paa_.row(b) += T * Paa_.row(d);
      Paa_.col(b) += T * Paa_.col(d);
      Paa_(b, b) += c.psd_bias * T + c.psd_drift * T * T * T / 3.0;
      Paa_(b, d) += 0.5 * c.psd_drift * T * T;
      Paa_(d, b) += 0.5 * c.psd_drift * T * T;
      Paa_(d, d) += c.psd_drift * T;
    }
    Paa_ = 0.5 * (Paa_ + Paa_.transpose());
  }
  P_ = 0.5 * (P_ + P_.transpose());
  interval_.reset();
  check_state("covariance propagation");
}

void InsFilter::check_state(std::string_view where) const {
  check_covariance_and_state(P_, x_, t_, where);
  for (int i = 0; i < na_; ++i) {
    if (!(Paa_(i, i) > 0.0) || !std::isfinite(Paa_(i, i)) || !std::isfinite(a_[i])) {
      throw DivergenceError(t_, "aiding-error state " + std::to_string(i) + " not finite or its variance not positive after " +
                                    std::string(where));
    }
  }
}

// Flattened: the 3-row update's fixed-size products and its 3 × 3 Cholesky solves inline into
// one body (left to itself, LTO outlines them once the function grows).
[[gnu::flatten]] void InsFilter::update(const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R,
                                        int type, std::string_view type_name, InnovationRecord& out,
                                        const UpdateOptions& options) {
  const int m = model.dim();
  require_measurement_dim(m, R, type_name);
  flush_covariance();
  if (na_ > 0) {
    update_aided(model, R, type, type_name, out, options);
    return;
  }
  if (!options.terms.empty()) {
    throw ConfigError(std::string(type_name), "aiding-error terms", "this filter has no aiding-error states");
  }
  if (const MeasurementModel3* m3 = model.three_rows()) {
    // Every aiding measurement so far: fixed-size storage and arithmetic throughout.
    Vec3 nu;
    Jacobian3 H;
    m3->linearize3(x_, nu, H);
    update_rows<3>(nu, H, R.topLeftCorner<3, 3>(), type, type_name, out, options);
  } else {
    MeasVec nu(m);
    MeasJacobian H(m, kNumStates);
    model.linearize(x_, nu, H);
    update_rows<Eigen::Dynamic>(nu, H, R, type, type_name, out, options);
  }
}

// Out of line: the filter without aiding-error states keeps its update as it was (inlined
// fixed-size arithmetic), the one with them pays for the blocks here.
[[gnu::noinline, gnu::flatten]] void InsFilter::update_aided(const MeasurementModel& model,
                                                             const Eigen::Ref<const Eigen::MatrixXd>& R, int type,
                                                             std::string_view type_name, InnovationRecord& out,
                                                             const UpdateOptions& options) {
  const int m = model.dim();
  const int group = type >= 0 && type < static_cast<int>(group_of_type_.size())
                        ? group_of_type_[static_cast<std::size_t>(type)]
                        : -1;
  if (options.terms.size() + (group >= 0 ? 3 : 0) > static_cast<std::size_t>(kMaxAidingTerms)) {
    throw ConfigError(std::string(type_name) + ".terms", std::to_string(options.terms.size()),
                      "more aiding-error terms than kMaxAidingTerms = " + std::to_string(kMaxAidingTerms));
  }
  for (const AidingTerm& t : options.terms) {
    if (t.row < 0 || t.row >= m || t.state < 0 || t.state >= na_ || !std::isfinite(t.value)) {
      throw ConfigError(std::string(type_name) + ".terms", std::to_string(t.row) + ", " + std::to_string(t.state),
                        "must name a row of the measurement and an aiding-error state, with a finite value");
    }
  }
  if (const MeasurementModel3* m3 = model.three_rows()) {
    Vec3 nu;
    Jacobian3 H;
    m3->linearize3(x_, nu, H);
    update_rows_aided<3>(nu, H, R.topLeftCorner<3, 3>(), group, type, type_name, out, options);
  } else {
    require(group < 0, std::string(type_name), m, "an aiding-error group needs a measurement of three rows");
    MeasVec nu(m);
    MeasJacobian H(m, kNumStates);
    model.linearize(x_, nu, H);
    update_rows_aided<Eigen::Dynamic>(nu, H, R, group, type, type_name, out, options);
  }
}

template <int M, class Nu, class Jac, class Noise>
void InsFilter::update_rows_aided(const Nu& nu_in, const Jac& H, const Noise& R, int group, int type,
                                  std::string_view type_name, InnovationRecord& out, const UpdateOptions& options) {
  constexpr int kMax = M == Eigen::Dynamic ? kMaxMeasurementDim : M;
  using Mat = Eigen::Matrix<double, M, M, Eigen::ColMajor, kMax, kMax>;
  using Vec = Eigen::Matrix<double, M, 1, Eigen::ColMajor, kMax, 1>;
  using Gain = Eigen::Matrix<double, kNumStates, M, Eigen::ColMajor, kNumStates, kMax>;
  using AidGain = Eigen::Matrix<double, Eigen::Dynamic, M, Eigen::ColMajor, kMaxAidingErrorStates, kMax>;
  const auto m = static_cast<int>(nu_in.rows());
  // H_a, sparse: −I at the type's group, then the navigator's terms (at most a few per row).
  struct Entry {  // uninitialized storage: only the nh used are written
    int row, state;
    double value;
  };
  std::array<Entry, kMaxAidingTerms> Ha;
  std::size_t nh = 0;
  if (group >= 0) {
    const int o = group_offset_[static_cast<std::size_t>(group)];
    for (int r = 0; r < 3; ++r) Ha[nh++] = {r, o + r, -1.0};
  }
  for (const AidingTerm& t : options.terms) Ha[nh++] = {t.row, t.state, t.value};
  // ν + H_a â and the blocks of P Hᵀ with H = [H_x, H_a], S = H_x (P Hᵀ)_x + R + H_a (P Hᵀ)_a.
  Vec nu = nu_in;
  Gain PHt = P_.lazyProduct(H.transpose());
  AidGain PHt_a = Pxa_.transpose().lazyProduct(H.transpose());
  for (std::size_t k = 0; k < nh; ++k) {
    const Entry& t = Ha[k];
    nu(t.row) += t.value * a_[t.state];
    PHt.col(t.row) += t.value * Pxa_.col(t.state);
    PHt_a.col(t.row) += t.value * Paa_.col(t.state);
  }
  Mat S = H.lazyProduct(PHt) + R;
  for (std::size_t k = 0; k < nh; ++k) {
    const Entry& t = Ha[k];
    S.row(t.row) += t.value * PHt_a.row(t.state);
  }
  S = 0.5 * (S + S.transpose());
  const Eigen::LLT<Mat> llt(S);
  if (llt.info() != Eigen::Success || !nu.allFinite()) {
    throw DivergenceError(t_, std::string(type_name) + " innovation covariance not positive definite");
  }
  const double nis = nu.dot(llt.solve(nu));
  const double gate = options.gate > 0.0 ? options.gate : gate_[m];
  if (!(nis <= gate)) {
    if (!options.skip_outside_gate) refuse_innovation(t_, type, type_name, nu, S, nis, gate);
    record_rejected(out, t_, type, nu, S, nis);
    return;
  }
  const Gain K = llt.solve(PHt.transpose()).transpose();
  AidGain Ka = AidGain::Zero(na_, m);  // considered: no gain
  if (any_estimated_) {
    Ka = llt.solve(PHt_a.transpose()).transpose();
    if (any_considered_) Ka = estimated_.asDiagonal() * Ka;
  }
  if (track_) {  // e⁺ = e − K(H e − v): Cov(e⁺, e_then) = C − K (H C)
    Eigen::Matrix<double, M, kEgiHandOverErrors, Eigen::ColMajor, kMax, kEgiHandOverErrors> HC = H.lazyProduct(Cx_);
    for (std::size_t k = 0; k < nh; ++k) HC.row(Ha[k].row) += Ha[k].value * Ca_.row(Ha[k].state);
    Cx_ -= K.lazyProduct(HC);
    Ca_ -= Ka.lazyProduct(HC);
  }
  // Joseph form multiplied out, by blocks (HP = [PHtᵀ, PHt_aᵀ]; valid for any gain):
  // P⁺ = P − K(HP) − (HP)ᵀKᵀ + K S Kᵀ.
  const Gain KS = K.lazyProduct(S);
  const AidGain KaS = Ka.lazyProduct(S);
  const StateMat KHP = K.lazyProduct(PHt.transpose());
  P_ += KS.lazyProduct(K.transpose()) - KHP - KHP.transpose();
  Pxa_ += KS.lazyProduct(Ka.transpose()) - K.lazyProduct(PHt_a.transpose()) - PHt.lazyProduct(Ka.transpose());
  const AidMat KaHPa = Ka.lazyProduct(PHt_a.transpose());
  Paa_ += KaS.lazyProduct(Ka.transpose()) - KaHPa - KaHPa.transpose();
  Paa_ = 0.5 * (Paa_ + Paa_.transpose());
  a_ -= Ka * nu;
  const StateVec dx = K * nu;
  apply_correction(dx);
  P_ = 0.5 * (P_ + P_.transpose());
  check_state(type_name);

  record_innovation(out, t_, type, nu, S, nis);
}

template <int M, class Nu, class Jac, class Noise>
void InsFilter::update_rows(const Nu& nu, const Jac& H, const Noise& R, int type, std::string_view type_name,
                            InnovationRecord& out, const UpdateOptions& options) {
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
  const double gate = options.gate > 0.0 ? options.gate : gate_[m];
  if (!(nis <= gate)) {
    if (!options.skip_outside_gate) refuse_innovation(t_, type, type_name, nu, S, nis, gate);
    record_rejected(out, t_, type, nu, S, nis);
    return;
  }
  const Gain K = llt.solve(PHt.transpose()).transpose();
  const StateVec dx = K * nu;
  if (track_) {  // Cov(e⁺, e_then) = C − K (H C)
    const Eigen::Matrix<double, M, kEgiHandOverErrors, Eigen::ColMajor, kMax, kEgiHandOverErrors> HC = H.lazyProduct(Cx_);
    Cx_ -= K.lazyProduct(HC);
  }
  // Joseph form P = (I − KH) P (I − KH)ᵀ + K R Kᵀ, multiplied out (exactly the same terms):
  // P − K (HP) − (HP)ᵀ Kᵀ + K S Kᵀ, S = HPHᵀ + R — O(n²m) instead of O(n³).
  const Gain KS = K.lazyProduct(S);
  const StateMat KHP = K.lazyProduct(PHt.transpose());
  P_ += KS.lazyProduct(K.transpose()) - KHP - KHP.transpose();
  apply_correction(dx);
  P_ = 0.5 * (P_ + P_.transpose());
  check_state(type_name);

  record_innovation(out, t_, type, nu, S, nis);
}

void InsFilter::apply_correction(const StateVec& dx) {
  // Feedback: remove the estimated errors (δx = estimate − truth): x ← x ⊞ (−δx̂).
  x_ = retract(x_, -dx);
  reset_attitude_covariance(dx, P_);
  if (na_ > 0 || track_) {
    // The attitude reset acts on the attitude rows of the cross-covariances too.
    const Mat3 G = Mat3::Identity() - 0.5 * att::skew(dx.segment<3>(kIdxPsi));
    if (na_ > 0) {
      const CrossMat rows = Pxa_;
      Pxa_.middleRows<3>(kIdxPsi) = G * rows.middleRows<3>(kIdxPsi);
    }
    if (track_) {
      const Eigen::Matrix<double, 3, kEgiHandOverErrors> rows = Cx_.middleRows<3>(kIdxPsi);
      Cx_.middleRows<3>(kIdxPsi) = G * rows;
    }
  }
  mech_.pva = x_.pva;
  follow_corrected_state(mech_);
}

}  // namespace navmc::nav
