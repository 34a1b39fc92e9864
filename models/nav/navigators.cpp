#include "nav/navigators.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <limits>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "nav/estimators.hpp"

namespace navmc::nav {
namespace {

Mat3 noise_covariance(const Vec3& sigma, double inflation) { return inflation * Mat3(sigma.cwiseAbs2().asDiagonal()); }

/// √(1 − white fraction) for Gauss–Markov aiding-error states, 0 otherwise.
double correlated_share(const AidingErrorAssumption& a) {
  const bool states = a.model == AidingErrorModel::augmented || a.model == AidingErrorModel::schmidt;
  return states ? std::sqrt(1.0 - a.white_fraction) : 0.0;
}

void require_inflation(double r) {
  require(std::isfinite(r) && r > 0.0, "r_inflation", r, "must be a positive factor");
}

template <class T>
const T& message_as(const AidingMessage& m, const std::string& navigator, const char* kind) {
  const T* p = std::get_if<T>(&m);
  if (!p) throw ConfigError(navigator + ".aiding", std::to_string(m.index()), std::string("must be a ") + kind + " message");
  return *p;
}

}  // namespace

InsFilterConfig InsNavigator::with_aiding_errors(InsFilterConfig filter, const AidingErrorAssumption& a,
                                                 const std::vector<MeasurementTypeInfo>& types,
                                                 const std::vector<AidingQuantity>& quantities,
                                                 const std::string& prefix) {
  a.validate(prefix);
  filter.aiding_errors.groups.clear();
  if (a.model != AidingErrorModel::augmented && a.model != AidingErrorModel::schmidt) return filter;
  const AidingErrorUse use =
      a.model == AidingErrorModel::augmented ? AidingErrorUse::estimated : AidingErrorUse::considered;
  static const char* const kSuffix[] = {"pos_err", "vel_err", "att_err"};
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    const CorrelatedError& e = a.errors[static_cast<std::size_t>(quantities[i])];
    if (e.tau_s == 0.0) continue;  // this quantity's errors are white: no states, its R unscaled
    require(e.tau_s > 0.0, prefix + ".tau_s", e.tau_s, "must be >= 0 (0: white, no states)");
    AidingErrorGroup g;
    const std::string& type = types[i].name;
    g.block = type.substr(0, type.find('_')) + "_" + kSuffix[static_cast<int>(quantities[i])];
    g.unit = types[i].unit;
    g.type = static_cast<int>(i);
    g.quantity = quantities[i];
    // The correlated share of the assumed variance (the rest stays white in R).
    const Vec3 sigma = e.sigma * std::sqrt(1.0 - a.white_fraction);
    g.sigma = {sigma.x(), sigma.y(), sigma.z()};
    g.tau_s = e.tau_s;
    g.use = use;
    filter.aiding_errors.groups.push_back(g);
  }
  filter.aiding_errors.validate(prefix);
  return filter;
}

Eigen::Ref<const Eigen::MatrixXd> InsNavigator::covariance() const {
  if (estimator_->aiding_error_dim() == 0) return estimator_->P();
  estimator_->full_covariance(full_P_);
  return full_P_;
}

void InsNavigator::error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const {
  e.head<kNumStates>() = estimator_->error_against(truth.ins);
  if (aided_.empty()) return;
  const AidVec a = estimator_->aiding_error_estimate();
  for (const auto& [offset, quantity] : aided_) {
    e.segment<3>(kNumStates + offset) = a.segment<3>(offset) - truth.aiding_error[static_cast<std::size_t>(quantity)];
  }
}

EgiOutput Navigator::output() {
  EgiOutput o;
  // First: a navigator that tracks its output errors brings its covariance to now, so P, C and
  // the σ below describe the error of this output.
  o.has_cross = hand_over_output_errors(o.P, o.C);
  const InsState& x = solution();
  const Eigen::Ref<const Eigen::MatrixXd> P = covariance();
  const StateLayout& l = layout();
  const auto sigma = [&](const char* block) {
    const int o = l.at(block).offset;
    return Vec3(std::sqrt(P(o, o)), std::sqrt(P(o + 1, o + 1)), std::sqrt(P(o + 2, o + 2)));
  };
  o.t = time();
  o.pva = x.pva;
  o.sigma_pos_n = sigma("pos");
  o.sigma_vel_n = sigma("vel");
  o.sigma_att_n = sigma("att");
  return o;
}

InsNavigator::InsNavigator(std::string name, std::vector<MeasurementTypeInfo> types, const InsFilterConfig& filter,
                           const earth::Pva& initial, Ticks t0, Ticks imu_period)
    : name_(std::move(name)), types_(std::move(types)),
      estimator_(make_ins_estimator(filter, initial, t0, imu_period)), layout_(ins_error_layout()),
      records_(types_.size()) {
  int offset = 0;
  for (const AidingErrorGroup& g : filter.aiding_errors.groups) {
    if (g.dynamics == AidingErrorDynamics::clock) {
      layout_.add(g.block + "_bias", 1, g.unit);
      layout_.add(g.block + "_drift", 1, g.unit + "/s");
    } else {
      layout_.add(g.block, g.size, g.unit);
    }
    if (g.type >= 0) {
      aided_.emplace_back(offset, g.quantity);
      if (g.type >= static_cast<int>(group_offset_of_type_.size())) {
        group_offset_of_type_.resize(static_cast<std::size_t>(g.type) + 1, -1);
      }
      group_offset_of_type_[static_cast<std::size_t>(g.type)] = offset;
    }
    offset += g.size;
  }
  if (offset > 0) full_P_.setZero(layout_.dim(), layout_.dim());
}

void InsNavigator::follow_reported_sigma(int type, const Vec3& sigma) {
  if (type < 0 || type >= static_cast<int>(group_offset_of_type_.size())) return;
  const int o = group_offset_of_type_[static_cast<std::size_t>(type)];
  if (o < 0) return;
  for (int i = 0; i < 3; ++i) {
    if (sigma[i] > 0.0 && std::isfinite(sigma[i])) estimator_->follow_reported_sigma(o + i, sigma[i]);
  }
}

void InsNavigator::restart_aiding_errors() {
  for (int i = 0; i < estimator_->aiding_error_dim(); ++i) estimator_->reset_aiding_error(i);
}

void InsNavigator::update_with(int type, const MeasurementModel& model, const Mat3& R) {
  try {
    estimator_->update(model, R, type, types_[static_cast<std::size_t>(type)].name,
                       records_[static_cast<std::size_t>(used_)]);
  } catch (DivergenceError& e) {
    e.add_applied(records());  // this message's updates before the refused one
    throw;
  }
  ++used_;
}

void InsNavigator::update_with(int type, const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R,
                               const UpdateOptions& options) {
  try {
    estimator_->update(model, R, type, types_[static_cast<std::size_t>(type)].name,
                       records_[static_cast<std::size_t>(used_)], options);
  } catch (DivergenceError& e) {
    e.add_applied(records());
    throw;
  }
  ++used_;
}

void EgiLooselyCoupledConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  require(antenna_lever_arm_b.allFinite() && antenna_lever_arm_b.norm() < 1000.0, "antenna_lever_arm_b",
          antenna_lever_arm_b.norm(), "must be finite and shorter than 1 km");
  require_inflation(r_inflation);
}

EgiLooselyCoupled::EgiLooselyCoupled(const EgiLooselyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0,
                                     Ticks imu_period)
    : InsNavigator("egi", types(),
                   (cfg.validate(imu_period),
                    with_aiding_errors(cfg.filter, cfg.gnss_errors, types(),
                                       {AidingQuantity::position, AidingQuantity::velocity}, "gnss_errors")),
                   initial, t0, imu_period),
      cfg_(cfg), r_pos_(cfg.r_inflation * cfg.gnss_errors.r_factor(AidingQuantity::position)),
      r_vel_(cfg.r_inflation * cfg.gnss_errors.r_factor(AidingQuantity::velocity)),
      share_(correlated_share(cfg.gnss_errors)) {}

std::vector<MeasurementTypeInfo> EgiLooselyCoupled::types() {
  return {{"gnss_position", 3, "m"}, {"gnss_velocity", 3, "m/s"}};
}

void EgiLooselyCoupled::predict(const AidingMessage& message) {
  const GnssFix& fix = message_as<GnssFix>(message, name(), "GNSS fix");
  if (!fix.valid || !begin_prediction()) return;
  if (share_ > 0.0) {  // the correlated errors' σ follow the receiver's reported σ
    // Another set of satellites is another least-squares combination of their range errors:
    // the fix error jumps, so its states restart from their prior (conservative: the
    // satellites both sets share keep part of it).
    if (satellites_ != 0 && fix.satellites != satellites_) restart_aiding_errors();
    follow_reported_sigma(gnss_position, share_ * fix.sigma_pos_n);
    follow_reported_sigma(gnss_velocity, share_ * fix.sigma_vel_n);
  }
  satellites_ = fix.satellites;
}

std::span<const InnovationRecord> EgiLooselyCoupled::update(const AidingMessage& message) {
  const GnssFix& fix = message_as<GnssFix>(message, name(), "GNSS fix");
  begin_message();
  if (!fix.valid) return records();
  predict(message);
  update_with(gnss_position, PositionAtLeverArm(cfg_.antenna_lever_arm_b, fix.pos),
              noise_covariance(fix.sigma_pos_n, r_pos_));
  update_with(gnss_velocity, VelocityAtLeverArm(cfg_.antenna_lever_arm_b, fix.v_n),
              noise_covariance(fix.sigma_vel_n, r_vel_));
  return records();
}

bool StationModes::gust() const {
  if (!(sigma_w_mps > 0.0)) return false;
  for (int i = 0; i < count; ++i) {
    if (modes[static_cast<std::size_t>(i)].gust_gain != 0.0) return true;
  }
  return false;
}

void StationModes::validate() const {
  require(count >= 0 && count <= kMaxModes, "modes.count", count, "must be in [0, 4]");
  for (int i = 0; i < count; ++i) {
    const StationMode& m = modes[static_cast<std::size_t>(i)];
    const std::string f = "modes[" + std::to_string(i) + "].";
    require(std::isfinite(m.omega_rps) && m.omega_rps > 0.0, f + "omega_rps", m.omega_rps, "must be finite and > 0");
    require(std::isfinite(m.zeta) && m.zeta > 0.0 && m.zeta < 1.0, f + "zeta", m.zeta, "must be in (0, 1)");
    require(m.displacement_s.allFinite() && m.displacement_s.norm() < 1.0, f + "displacement_s",
            m.displacement_s.norm(), "must be finite and below 1 m per unit of the modal coordinate");
    require(m.rotation_s.allFinite() && m.rotation_s.norm() < 0.1, f + "rotation_s", m.rotation_s.norm(),
            "must be finite and below 0.1 rad per unit of the modal coordinate");
    require(std::isfinite(m.gust_gain), f + "gust_gain", m.gust_gain, "must be finite");
  }
  require(std::isfinite(sigma_w_mps) && sigma_w_mps >= 0.0, "modes.sigma_w_mps", sigma_w_mps,
          "must be finite and >= 0 (0: no gust states)");
  if (sigma_w_mps > 0.0) {
    require(std::isfinite(length_w_m) && length_w_m > 0.0, "modes.length_w_m", length_w_m, "must be finite and > 0");
  }
}

void RadarNavigatorConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  modes.validate();
  if (modes.count > 0) {
    for (const Mat3& c : vibration_cov_s) {
      require(c.isZero(0.0), "vibration_cov_s", c.norm(), "must be zero with mode states (they model the same motion)");
    }
  }
  require(lever_arm_to_egi_s.allFinite() && lever_arm_to_egi_s.norm() < 1000.0, "lever_arm_to_egi_s",
          lever_arm_to_egi_s.norm(), "must be finite and shorter than 1 km");
  require(std::abs(q_egi_s.norm() - 1.0) < 1e-9, "q_egi_s", q_egi_s.norm(), "must be a unit quaternion");
  require_inflation(r_inflation);
  require(use_position || (egi_errors.model != AidingErrorModel::augmented && egi_errors.model != AidingErrorModel::schmidt),
          "use_position", 0, "must be true with EGI-error states (aiding_errors augmented or schmidt follow the EGI's "
                             "position error among its output errors)");
  for (const Mat3& c : vibration_cov_s) {
    require(c.allFinite() && c.isApprox(c.transpose()) && c.diagonal().minCoeff() >= 0.0, "vibration_cov_s",
            c.norm(), "must be a finite symmetric covariance");
  }
}

RadarNavigator::RadarNavigator(const RadarNavigatorConfig& cfg, const earth::Pva& initial, Ticks t0,
                               Ticks imu_period)
    : InsNavigator("radar", types(),
                   (cfg.validate(imu_period),
                    with_station(with_egi_sensors(with_aiding_errors(cfg.filter, cfg.egi_errors, types(),
                                                                    quantities(cfg.use_attitude), "egi_errors"),
                                                 cfg),
                                 cfg.modes)),
                   initial, t0, imu_period),
      cfg_(cfg), r_pos_(cfg.r_inflation * cfg.egi_errors.r_factor(AidingQuantity::position)),
      r_vel_(cfg.r_inflation * cfg.egi_errors.r_factor(AidingQuantity::velocity)),
      r_att_(cfg.r_inflation * cfg.egi_errors.r_factor(AidingQuantity::attitude)),
      share_(correlated_share(cfg.egi_errors)),
      vibration_(!cfg.vibration_cov_s[0].isZero(0.0) || !cfg.vibration_cov_s[1].isZero(0.0) ||
                 !cfg.vibration_cov_s[2].isZero(0.0)) {
  // The hand-over errors the EGI-error states follow (EgiOutput::P's order: δp, δv, δψ, then the sensors').
  for (int i = 0; i < (cfg.use_attitude ? 9 : 6); ++i) followed_[static_cast<std::size_t>(n_followed_++)] = i;
  if (cfg.egi_sensor_states) {
    sensors0_ = n_followed_;
    for (int i = 9; i < kEgiHandOverErrors; ++i) followed_[static_cast<std::size_t>(n_followed_++)] = i;
  }
  if (cfg.modes.count == 0) return;
  station_n_ = 2 * cfg.modes.count + (cfg.modes.gust() ? 2 : 0);
  station0_ = estimator().aiding_error_dim() - station_n_;  // the last groups
  gust0_ = cfg.modes.gust() ? station0_ : -1;
  modes0_ = station0_ + (cfg.modes.gust() ? 2 : 0);
  station_t_ = t0;
  imu_dt_s_ = to_seconds(imu_period);
}

InsFilterConfig RadarNavigator::with_egi_sensors(InsFilterConfig filter, const RadarNavigatorConfig& cfg) {
  if (!cfg.egi_sensor_states) return filter;
  const AidingErrorModel m = cfg.egi_errors.model;
  require(m == AidingErrorModel::augmented || m == AidingErrorModel::schmidt, "egi_errors.model", to_string(m),
          "must be augmented or schmidt for the EGI's sensor-error states");
  const int followed = cfg.use_attitude ? 9 : 6;
  require(filter.aiding_errors.dim() == followed, "egi_errors.tau_s", filter.aiding_errors.dim(),
          "must give every EGI output error Gauss–Markov states (tau_s > 0) for the EGI's sensor-error states");
  const AidingErrorUse use = filter.aiding_errors.groups.front().use;
  const auto group = [&](const char* block, const char* unit) {
    AidingErrorGroup g;
    g.block = block;
    g.unit = unit;
    g.type = -1;  // measured by nothing: they move the EGI's output errors through the transition
    g.size = 3;
    g.sigma.assign(3, 1.0);  // replaced by the EGI's reported covariance at its first output
    // A constant between covariance epochs: follow_egi_errors() moves them with the EGI's outputs.
    g.tau_s = std::numeric_limits<double>::infinity();
    g.use = use;
    filter.aiding_errors.groups.push_back(g);
  };
  group("egi_ba_err", "m/s2");
  group("egi_bg_err", "rad/s");
  group("egi_sa_err", "1");
  group("egi_sg_err", "1");
  filter.aiding_errors.validate("egi_errors");
  return filter;
}

InsFilterConfig RadarNavigator::with_station(InsFilterConfig filter, const StationModes& modes) {
  if (modes.count == 0) return filter;
  const auto group = [&](const char* block, int size) {
    AidingErrorGroup g;
    g.block = block;
    g.unit = "1";
    g.type = -1;  // H_a given with each update
    g.size = size;
    g.sigma.assign(static_cast<std::size_t>(size), 1.0);  // replaced by the stationary law at the first message
    // A constant between covariance epochs: advance_station() moves them.
    g.tau_s = std::numeric_limits<double>::infinity();
    g.use = AidingErrorUse::estimated;
    filter.aiding_errors.groups.push_back(g);
  };
  if (modes.gust()) group("radar_gust", 2);
  group("radar_modes", 2 * modes.count);
  filter.aiding_errors.validate("modes");
  return filter;
}

void station_model(const StationModes& sm, double tau_s, Eigen::MatrixXd& A, Eigen::MatrixXd& W) {
  const int gust = sm.gust() ? 2 : 0, n = gust + 2 * sm.count;
  A.setZero(n, n);
  W.setZero(n, n);
  if (gust > 0) {  // the forming filter (dryden.hpp, Eq. 5), normalised
    A(0, 0) = -1.0 / tau_s;
    A(1, 0) = 1.0 / tau_s;
    A(1, 1) = -1.0 / tau_s;
    W(0, 0) = 2.0 / tau_s;
  }
  for (int i = 0; i < sm.count; ++i) {
    const StationMode& m = sm.modes[static_cast<std::size_t>(i)];
    const int e = gust + 2 * i, r = e + 1;
    const double w = m.omega_rps;
    A(e, r) = w;
    A(r, e) = -w;
    A(r, r) = -2.0 * m.zeta * w;
    W(r, r) = 4.0 * m.zeta * w;  // 4ζω³ on η̈, over ω² on ν
    if (gust > 0 && m.gust_gain != 0.0) {  // + G w_g / ω on ν̇
      const double k = m.gust_gain * sm.sigma_w_mps / w;
      A(r, 0) = k * std::sqrt(1.5);
      A(r, 1) = k * (1.0 - std::sqrt(3.0)) / std::sqrt(2.0);
    }
  }
}

void discretize_van_loan(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W, double T, Eigen::MatrixXd& Phi,
                         Eigen::MatrixXd& Q) {
  const auto n = A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * T;
  M.topRightCorner(n, n) = W * T;
  M.bottomRightCorner(n, n) = A.transpose() * T;
  const Eigen::MatrixXd E = M.exp();
  Phi = E.bottomRightCorner(n, n).transpose();
  const Eigen::MatrixXd q = Phi * E.topRightCorner(n, n);
  Q = 0.5 * (q + q.transpose());
}

Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W) {
  const auto n = A.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < n; ++k) {
        K(i + k * n, j + k * n) += A(i, j);  // (I ⊗ A) vec P
        K(k + i * n, k + j * n) += A(i, j);  // (A ⊗ I) vec P
      }
    }
  }
  const Eigen::VectorXd p = K.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(W.data(), n * n));
  const Eigen::MatrixXd P = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (P + P.transpose());
}

void RadarNavigator::tune_station(double T, double tau_s) {  // only when T or τ moved
  Eigen::MatrixXd A, W, F, Q;
  station_model(cfg_.modes, tau_s, A, W);
  discretize_van_loan(A, W, T, F, Q);
  station_F_ = F;
  station_Q_ = Q;
  const Eigen::MatrixXd rows =
      (Eigen::MatrixXd::Identity(station_n_, station_n_) - (-A * imu_dt_s_).exp()) / imu_dt_s_;
  station_mean_rate_.resize(cfg_.modes.count, station_n_);
  for (int i = 0; i < cfg_.modes.count; ++i) station_mean_rate_.row(i) = rows.row(modes0_ - station0_ + 2 * i);
  tuned_T_ = T;
  tuned_tau_ = tau_s;
}

namespace {
/// The relative change of τ that retunes the station's transition (a 1 % error in the gust's
/// correlation time, 27 ms of 2.7 s; the 6-DOF's airspeed moves by a few m/s in turbulence, so
/// a tighter tolerance would rebuild the matrices, on the heap, hundreds of times a run).
constexpr double kStationRetune = 1e-2;
}  // namespace

double RadarNavigator::station_tau_s() const {
  if (gust0_ < 0) return 1.0;  // unused
  const double V = std::max(solution().pva.v_eb_n.norm(), 1.0);  // the Dryden model's airspeed floor
  return cfg_.modes.length_w_m / V;
}

void RadarNavigator::advance_station() {
  const double tau = station_tau_s();
  if (!station_started_) {  // from the stationary law
    Eigen::MatrixXd A, W;
    station_model(cfg_.modes, tau, A, W);
    mutable_estimator().reset_aiding_errors(station0_, stationary_covariance(A, W));
    station_started_ = true;
  }
  const double T = to_seconds(time() - station_t_);
  station_t_ = time();
  // The updates need the mean-rate rows even at t0 (T = 0; then Φ and Q are for one IMU interval, unused).
  if (tuned_tau_ < 0.0 || (T > 0.0 && T != tuned_T_) || std::abs(tau - tuned_tau_) > kStationRetune * tuned_tau_) {
    tune_station(T > 0.0 ? T : imu_dt_s_, tau);
  }
  if (T > 0.0) mutable_estimator().transition_aiding_errors(station0_, station_F_, station_Q_);
}

void RadarNavigator::error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const {
  InsNavigator::error_against(truth, e);
  if (sensors0_ < 0 && station0_ < 0) return;
  const AidVec a = estimator().aiding_error_estimate();
  if (sensors0_ >= 0) {
    for (int j = 0; j < kEgiHandOverErrors - 9; ++j) {
      e(kNumStates + sensors0_ + j) =
          a[sensors0_ + j] - truth.aiding_sensor_error[static_cast<std::size_t>(j / 3)][j % 3];
    }
  }
  if (station0_ < 0) return;
  if (gust0_ >= 0) {
    for (int j = 0; j < 2; ++j) e(kNumStates + gust0_ + j) = a[gust0_ + j] - truth.gust_state[static_cast<std::size_t>(j)];
  }
  for (int j = 0; j < 2 * cfg_.modes.count; ++j) {
    e(kNumStates + modes0_ + j) = a[modes0_ + j] - truth.modal[static_cast<std::size_t>(j)];
  }
}

void RadarNavigator::follow_egi_errors(const EgiOutput& egi) {
  // The groups: position, velocity (, attitude) (, the EGI's sensor errors), in that order.
  const int k = n_followed_;
  HandOver P(k, k), C(k, k);
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      const auto r = static_cast<std::size_t>(i), c = static_cast<std::size_t>(j);
      P(i, j) = egi.P(followed_[r], followed_[c]);
      C(i, j) = egi.C(followed_[r], followed_[c]);
    }
  }
  if (!have_prev_) {
    mutable_estimator().reset_aiding_errors(0, P);
  } else {
    const Eigen::LLT<HandOver> llt(prev_P_);
    if (llt.info() != Eigen::Success) {
      throw DivergenceError(time(), "the EGI's reported covariance is not positive definite");
    }
    const HandOver F = llt.solve(C.transpose()).transpose();
    HandOver Q = P - F * C.transpose();
    Q = 0.5 * (Q + Q.transpose());
    mutable_estimator().transition_aiding_errors(0, F, Q);
  }
  prev_P_ = P;
  have_prev_ = true;
}

std::vector<MeasurementTypeInfo> RadarNavigator::types() {
  return {{"egi_position", 3, "m"}, {"egi_velocity", 3, "m/s"}, {"egi_attitude", 3, "rad"}};
}

std::vector<AidingQuantity> RadarNavigator::quantities(bool use_attitude) {
  if (use_attitude) return {AidingQuantity::position, AidingQuantity::velocity, AidingQuantity::attitude};
  return {AidingQuantity::position, AidingQuantity::velocity};
}

void RadarNavigator::predict(const AidingMessage& message) {
  const EgiOutput& egi = message_as<EgiOutput>(message, name(), "EGI output");
  if (!begin_prediction()) return;
  if (share_ > 0.0 && egi.has_cross) {
    follow_egi_errors(egi);
  } else if (share_ > 0.0) {  // the correlated errors' σ follow the EGI's reported σ
    follow_reported_sigma(egi_position, share_ * egi.sigma_pos_n);
    follow_reported_sigma(egi_velocity, share_ * egi.sigma_vel_n);
    if (cfg_.use_attitude) follow_reported_sigma(egi_attitude, share_ * egi.sigma_att_n);
  }
  if (station0_ >= 0) advance_station();
}

std::span<const InnovationRecord> RadarNavigator::update(const AidingMessage& message) {
  const EgiOutput& egi = message_as<EgiOutput>(message, name(), "EGI output");
  begin_message();
  predict(message);
  // The station's vibration, white in NED at this epoch's attitude (zero when not modelled).
  const Mat3 C = vibration_ ? solution().pva.q_b_n.toRotationMatrix() : Mat3::Identity();
  const auto vib = [&](int k) -> Mat3 {
    if (!vibration_) return Mat3::Zero();
    return C * cfg_.vibration_cov_s[static_cast<std::size_t>(k)] * C.transpose();
  };
  // The mode states' H_a (StationModes), with C at each update.
  const bool station_states = station0_ >= 0;
  std::array<AidingTerm, 3 * StationModes::kMaxStates> terms;
  std::array<Vec3, StationModes::kMaxStates> h;  // H_a's column of each station state
  UpdateOptions options;
  const auto station_terms = [&](AidingQuantity kind) -> const UpdateOptions& {
    const Quat& q = solution().pva.q_b_n;
    for (int j = 0; j < station_n_; ++j) h[static_cast<std::size_t>(j)].setZero();
    const int o = modes0_ - station0_;
    for (int m = 0; m < cfg_.modes.count; ++m) {
      const StationMode& sm = cfg_.modes.modes[static_cast<std::size_t>(m)];
      const auto eta = static_cast<std::size_t>(o + 2 * m), nu = eta + 1;
      if (kind == AidingQuantity::position) h[eta] += q * sm.displacement_s;
      if (kind == AidingQuantity::attitude) h[eta] += q * sm.rotation_s;
      if (kind == AidingQuantity::velocity) {  // the translation's rate now, the rotation's over the last interval
        const Vec3 Rl_s = sm.rotation_s.cross(cfg_.lever_arm_to_egi_s);
        const Vec3 Rl = q * Rl_s;
        h[nu] += sm.omega_rps * (q * (sm.displacement_s - Rl_s));
        if (!Rl_s.isZero(0.0)) {
          for (int j = 0; j < station_n_; ++j) h[static_cast<std::size_t>(j)] += station_mean_rate_(m, j) * Rl;
        }
      }
    }
    std::size_t n = 0;
    for (int j = 0; j < station_n_; ++j) {
      const Vec3& v = h[static_cast<std::size_t>(j)];
      if (v.isZero(0.0)) continue;
      for (int i = 0; i < 3; ++i) terms[n++] = {i, station0_ + j, v[i]};
    }
    options.terms = std::span<const AidingTerm>(terms.data(), n);
    return options;
  };
  const auto update = [&](int type, const MeasurementModel& model, const Mat3& R, AidingQuantity kind) {
    if (station_states) {
      update_with(type, model, R, station_terms(kind));
    } else {
      update_with(type, model, R);
    }
  };
  if (cfg_.use_position) {
    update(egi_position, PositionAtLeverArm(cfg_.lever_arm_to_egi_s, egi.pva.pos),
           noise_covariance(egi.sigma_pos_n, r_pos_) + vib(0), AidingQuantity::position);
  }
  Mat3 R_vel = noise_covariance(egi.sigma_vel_n, r_vel_) + vib(1);
  if (cfg_.rate_noise_var > 0.0) {  // the gyro noise in ω × l
    const Mat3 Cl = solution().pva.q_b_n.toRotationMatrix() * att::skew(cfg_.lever_arm_to_egi_s);
    R_vel += cfg_.rate_noise_var * Cl * Cl.transpose();
  }
  // The Jacobian at the error dynamics' rate (measurement.hpp; without a rate window, the last step's).
  update(egi_velocity, VelocityAtLeverArm(cfg_.lever_arm_to_egi_s, egi.pva.v_eb_n, estimator().dynamics_omega_ib_b()),
         R_vel, AidingQuantity::velocity);
  if (cfg_.use_attitude) {
    update(egi_attitude, AttitudeOfMountedUnit(cfg_.q_egi_s, egi.pva.q_b_n),
           noise_covariance(egi.sigma_att_n, r_att_) + vib(2), AidingQuantity::attitude);
  }
  return records();
}

}  // namespace navmc::nav
