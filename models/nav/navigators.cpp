#include "nav/navigators.hpp"

#include <cmath>

#include "core/error.hpp"

namespace navmc::nav {
namespace {

Mat3 covariance(const Vec3& sigma, double inflation) { return inflation * Mat3(sigma.cwiseAbs2().asDiagonal()); }

void require_inflation(double r) {
  require(std::isfinite(r) && r > 0.0, "r_inflation", r, "must be a positive factor");
}

}  // namespace

void EgiLooselyCoupledConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  require(antenna_lever_arm_b.allFinite() && antenna_lever_arm_b.norm() < 1000.0, "antenna_lever_arm_b",
          antenna_lever_arm_b.norm(), "must be finite and shorter than 1 km");
  require_inflation(r_inflation);
}

EgiLooselyCoupled::EgiLooselyCoupled(const EgiLooselyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0,
                                     Ticks imu_period)
    : cfg_(cfg), filter_((cfg.validate(imu_period), cfg.filter), initial, t0, imu_period) {}

int EgiLooselyCoupled::update(const GnssFix& fix, InnovationRecord out[2]) {
  if (!fix.valid) return 0;
  out[0] = filter_.update_position(MeasurementType::gnss_position, fix.pos, cfg_.antenna_lever_arm_b,
                                   covariance(fix.sigma_pos_n, cfg_.r_inflation));
  out[1] = filter_.update_velocity(MeasurementType::gnss_velocity, fix.v_n, cfg_.antenna_lever_arm_b,
                                   covariance(fix.sigma_vel_n, cfg_.r_inflation));
  return 2;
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
    : cfg_(cfg), filter_((cfg.validate(imu_period), cfg.filter), initial, t0, imu_period) {}

int RadarNavigator::update(const EgiOutput& egi, InnovationRecord out[3]) {
  out[0] = filter_.update_position(MeasurementType::egi_position, egi.pva.pos, cfg_.lever_arm_to_egi_s,
                                   covariance(egi.sigma_pos_n, cfg_.r_inflation));
  out[1] = filter_.update_velocity(MeasurementType::egi_velocity, egi.pva.v_eb_n, cfg_.lever_arm_to_egi_s,
                                   covariance(egi.sigma_vel_n, cfg_.r_inflation));
  if (!cfg_.use_attitude) return 2;
  out[2] = filter_.update_attitude(MeasurementType::egi_attitude, egi.pva.q_b_n, cfg_.q_egi_s,
                                   covariance(egi.sigma_att_n, cfg_.r_inflation));
  return 3;
}

}  // namespace navmc::nav
