#include "engine/paper_case.hpp"

#include "engine/navigator_factory.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "core/attitude.hpp"
#include "core/random.hpp"
#include "engine/pipeline.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "imu/inverse_ins.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"
#include "core/units.hpp"

namespace navmc::engine {
namespace {
constexpr Ticks kImuPeriod = 10'000'000;  // 100 Hz

}  // namespace

PaperCaseResult run_paper_case(const PaperCaseOptions& o) {
  const auto body = aircraft::KinematicTrajectory(aircraft::paper_weave_north()).sample(kImuPeriod);
  // The radar IMU 6.2 m ahead of and 0.4 m below the EGI reference point, mounted turned 3°
  // in pitch and 1° in yaw (known to the filter). Its own triad misalignment is left out:
  // neither filter has states for it.
  nav::SensorMount radar;
  radar.lever_arm_b = Vec3(6.2, 0.0, 0.4);
  radar.q_s_b = att::quat_from_euler({0.0, 3.0 * units::kDeg_rad, 1.0 * units::kDeg_rad});
  std::vector<earth::Pva> truth;
  truth.reserve(body.size());
  for (const auto& s : body) truth.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, radar));
  const auto inc = imu::inverse_ins({}, truth, to_seconds(kImuPeriod));
  const ImuSpec radar_imu{"tactical_mems", false};
  imu::ImuErrorModel imu_model(imu_errors(radar_imu, "grade"), o.seed, 0, 1, kImuPeriod);

  nav::StatisticalEgiConfig egi_cfg;  // Table 1 σ, white errors
  egi_cfg.rate_hz = o.egi_rate_hz;
  nav::StatisticalEgi egi(egi_cfg, o.seed, 0);
  const auto egi_every = static_cast<std::size_t>(egi.period() / kImuPeriod);

  nav::RadarNavigatorConfig nc;
  // The campaign pipeline's filter model of the IMU, with the paper case's tuning (the
  // FilterSpec defaults: 2/2/3 m, 0.1 m/s, 1/1/2 mrad initial σ, covariance at 10 Hz).
  nc.filter = filter_config(radar_imu, FilterSpec{}, "grade");
  const nav::InsFilterConfig& fc = nc.filter;
  nc.lever_arm_to_egi_s = radar.q_s_b.conjugate() * (-radar.lever_arm_b);
  nc.q_egi_s = radar.q_s_b.conjugate();
  RandomStream init({o.seed, 0, StreamSource::filter_init, 1});
  nav::RadarNavigator rn(nc, nav::perturbed_initial_estimate(truth.front(), fc, init), 0, kImuPeriod);
  const nav::InsEstimator& f = rn.estimator();

  PaperCaseResult r;
  std::array<int, nav::kNumStates> inside{};
  double sum2_radar = 0.0, sum2_egi = 0.0;
  for (std::size_t k = 0; k < inc.size(); ++k) {
    rn.propagate(imu_model.apply(inc[k]));
    if ((k + 1) % egi_every != 0) continue;
    const nav::EgiOutput out = egi.measure(f.time(), body[k + 1].pva);
    rn.update(out);
    nav::NavigatorTruth t;
    t.pva = truth[k + 1];
    t.b_a = imu_model.accel_bias();
    t.b_g = imu_model.gyro_bias();
    t.s_a = imu_model.turn_on().scale_factor_a;
    t.s_g = imu_model.turn_on().scale_factor_g;
    r.final_error = f.error_against(t);
    r.final_sigma = f.P().diagonal().cwiseSqrt();
    for (int i = 0; i < nav::kNumStates; ++i) inside[i] += std::abs(r.final_error[i]) <= 3.0 * r.final_sigma[i] ? 1 : 0;
    ++r.epochs;
    sum2_radar += r.final_error.head<3>().squaredNorm();
    sum2_egi += nav::position_error_n(out.pva.pos, body[k + 1].pva.pos).squaredNorm();
  }
  for (int i = 0; i < nav::kNumStates; ++i) r.inside_3sigma[i] = static_cast<double>(inside[i]) / r.epochs;
  r.rms_radar_pos_m = std::sqrt(sum2_radar / r.epochs);
  r.rms_egi_pos_m = std::sqrt(sum2_egi / r.epochs);
  return r;
}

}  // namespace navmc::engine
