#include "nav/navigators.hpp"

#include <cmath>

#include "core/error.hpp"
#include "nav/estimators.hpp"

namespace navmc::nav {
namespace {

Mat3 noise_covariance(const Vec3& sigma, double inflation) { return inflation * Mat3(sigma.cwiseAbs2().asDiagonal()); }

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

EgiOutput Navigator::output() const {
  const InsState& x = solution();
  const Eigen::Ref<const Eigen::MatrixXd> P = covariance();
  const StateLayout& l = layout();
  const auto sigma = [&](const char* block) {
    const int o = l.at(block).offset;
    return Vec3(std::sqrt(P(o, o)), std::sqrt(P(o + 1, o + 1)), std::sqrt(P(o + 2, o + 2)));
  };
  EgiOutput o;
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
      estimator_(make_ins_estimator(filter, initial, t0, imu_period)), records_(types_.size()) {}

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

void EgiLooselyCoupledConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  require(antenna_lever_arm_b.allFinite() && antenna_lever_arm_b.norm() < 1000.0, "antenna_lever_arm_b",
          antenna_lever_arm_b.norm(), "must be finite and shorter than 1 km");
  require_inflation(r_inflation);
}

EgiLooselyCoupled::EgiLooselyCoupled(const EgiLooselyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0,
                                     Ticks imu_period)
    : InsNavigator("egi", {{"gnss_position", 3, "m"}, {"gnss_velocity", 3, "m/s"}},
                   (cfg.validate(imu_period), cfg.filter), initial, t0, imu_period),
      cfg_(cfg) {}

std::span<const InnovationRecord> EgiLooselyCoupled::update(const AidingMessage& message) {
  const GnssFix& fix = message_as<GnssFix>(message, name(), "GNSS fix");
  begin_message();
  if (!fix.valid) return records();
  update_with(gnss_position, PositionAtLeverArm(cfg_.antenna_lever_arm_b, fix.pos),
              noise_covariance(fix.sigma_pos_n, cfg_.r_inflation));
  update_with(gnss_velocity, VelocityAtLeverArm(cfg_.antenna_lever_arm_b, fix.v_n),
              noise_covariance(fix.sigma_vel_n, cfg_.r_inflation));
  return records();
}

void RadarNavigatorConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  require(lever_arm_to_egi_s.allFinite() && lever_arm_to_egi_s.norm() < 1000.0, "lever_arm_to_egi_s",
          lever_arm_to_egi_s.norm(), "must be finite and shorter than 1 km");
  require(std::abs(q_egi_s.norm() - 1.0) < 1e-9, "q_egi_s", q_egi_s.norm(), "must be a unit quaternion");
  require_inflation(r_inflation);
}

RadarNavigator::RadarNavigator(const RadarNavigatorConfig& cfg, const earth::Pva& initial, Ticks t0,
                               Ticks imu_period)
    : InsNavigator("radar", {{"egi_position", 3, "m"}, {"egi_velocity", 3, "m/s"}, {"egi_attitude", 3, "rad"}},
                   (cfg.validate(imu_period), cfg.filter), initial, t0, imu_period),
      cfg_(cfg) {}

std::span<const InnovationRecord> RadarNavigator::update(const AidingMessage& message) {
  const EgiOutput& egi = message_as<EgiOutput>(message, name(), "EGI output");
  begin_message();
  update_with(egi_position, PositionAtLeverArm(cfg_.lever_arm_to_egi_s, egi.pva.pos),
              noise_covariance(egi.sigma_pos_n, cfg_.r_inflation));
  update_with(egi_velocity, VelocityAtLeverArm(cfg_.lever_arm_to_egi_s, egi.pva.v_eb_n),
              noise_covariance(egi.sigma_vel_n, cfg_.r_inflation));
  if (cfg_.use_attitude) {
    update_with(egi_attitude, AttitudeOfMountedUnit(cfg_.q_egi_s, egi.pva.q_b_n),
                noise_covariance(egi.sigma_att_n, cfg_.r_inflation));
  }
  return records();
}

}  // namespace navmc::nav
