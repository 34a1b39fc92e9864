// The paper's §2.6 case study: the radar's integrated navigation on a tactical IMU in the
// nose, aided by a statistical EGI (Table 1) through the lever arm, over the 100 s weave.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "aircraft/kinematic_trajectory.hpp"
#include "core/attitude.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "imu/inverse_ins.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/ins_filter.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"

namespace navmc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr Ticks kImuPeriod = 10'000'000;  // 100 Hz

/// The filter's assumption for a triad's bias: constant turn-on part plus the flicker
/// generator's total variance (one Gauss–Markov process per decade, σ_i² = B² ln10/π) and
/// the g-sensitive part at 1 g, as the initial σ; in-run change as a random walk of PSD B²
/// (conservative: over 100 s it allows 10·B).
nav::SensorStateConfig bias_assumption(const imu::TriadErrorConfig& c, double g_part) {
  nav::SensorStateConfig s;
  s.model = nav::SensorStateModel::random_walk;
  const double decades = std::floor(std::log10(100.0 * c.flicker_tau_max_s / c.flicker_tau_min_s) + 1e-9) + 1.0;
  const double flicker_var = decades * c.bias_instability * c.bias_instability * std::log(10.0) / std::numbers::pi;
  s.sigma = std::sqrt(c.bias_repeatability * c.bias_repeatability + flicker_var + g_part * g_part);
  s.psd = c.bias_instability * c.bias_instability;
  return s;
}

TEST(PaperCase, RadarNavigationWithinThreeSigmaAndBetterThanTheEgi) {
  // GIVEN the §2.6 flight (Seoul, 10,000 ft, gentle climb, left/right weave, north, 100 s)
  const auto body = aircraft::KinematicTrajectory(aircraft::paper_weave_north()).sample(kImuPeriod);
  // AND the radar's tactical MEMS IMU 6.2 m ahead of and 0.4 m below the EGI, mounted turned
  // 3° in pitch and 1° in yaw (the filter knows the mount; the IMU's own triad
  // misalignment is left out because neither filter has states for it)
  nav::SensorMount radar;
  radar.lever_arm_b = Vec3(6.2, 0.0, 0.4);
  radar.q_s_b = att::quat_from_euler({0.0, 3.0 * kDeg, 1.0 * kDeg});
  std::vector<earth::Pva> truth;
  for (const auto& s : body) truth.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, radar));
  const auto inc = imu::inverse_ins({}, truth, 0.01);
  imu::ImuErrorConfig imu_cfg = imu::grade_preset("tactical_mems").config;
  imu_cfg.gyro.misalignment_rad = imu_cfg.accel.misalignment_rad = 0.0;
  constexpr std::uint64_t kSeed = 20210223;
  imu::ImuErrorModel imu_model(imu_cfg, kSeed, 0, 1, kImuPeriod);
  // AND the statistical EGI of Table 1 (white errors) at 50 Hz
  nav::StatisticalEgiConfig egi_cfg;  // Table 1 σ, τ = 0, 50 Hz
  nav::StatisticalEgi egi(egi_cfg, kSeed, 0);
  const int egi_every = static_cast<int>(egi.period() / kImuPeriod);
  // AND the radar filter tuned from the IMU's data-sheet figures
  nav::InsFilterConfig f_cfg;
  f_cfg.noise.gyro_psd = imu_cfg.gyro.noise_density * imu_cfg.gyro.noise_density;
  f_cfg.noise.accel_psd = imu_cfg.accel.noise_density * imu_cfg.accel.noise_density;
  f_cfg.noise.gyro_bias = bias_assumption(imu_cfg.gyro, imu_cfg.gyro_g_sensitivity * 9.80665 * std::sqrt(3.0));
  f_cfg.noise.accel_bias = bias_assumption(imu_cfg.accel, 0.0);
  f_cfg.noise.gyro_scale.sigma = imu_cfg.gyro.scale_factor;
  f_cfg.noise.accel_scale.sigma = imu_cfg.accel.scale_factor;
  f_cfg.init_sigma_pos_m = Vec3(2.0, 2.0, 3.0);
  f_cfg.init_sigma_vel_mps = Vec3(0.1, 0.1, 0.1);
  f_cfg.init_sigma_att_rad = Vec3(1e-3, 1e-3, 2e-3);
  nav::RadarNavigatorConfig nav_cfg;
  nav_cfg.filter = f_cfg;
  nav_cfg.lever_arm_to_egi_s = radar.q_s_b.conjugate() * (-radar.lever_arm_b);
  nav_cfg.q_egi_s = radar.q_s_b.conjugate();
  RandomStream init({kSeed, 0, StreamSource::filter_init, 1});
  nav::RadarNavigator rn(nav_cfg, nav::perturbed_initial_estimate(truth.front(), f_cfg, init), 0, kImuPeriod);
  const nav::InsFilter& f = rn.filter();

  // WHEN it flies, recording errors and σ at every EGI epoch
  int epochs = 0;
  std::array<int, nav::kNumStates> inside{};
  double sum2_radar = 0.0, sum2_egi = 0.0;
  for (std::size_t k = 0; k < inc.size(); ++k) {
    rn.propagate(imu_model.apply(inc[k]));
    if ((k + 1) % egi_every != 0) continue;
    const nav::EgiOutput o = egi.measure(f.time(), body[k + 1].pva);
    nav::InnovationRecord rec[3];
    rn.update(o, rec);
    nav::FilterTruth t;
    t.pva = truth[k + 1];
    t.accel_bias = imu_model.accel_bias();
    t.gyro_bias = imu_model.gyro_bias();
    t.accel_scale = imu_model.turn_on().scale_factor_a;
    t.gyro_scale = imu_model.turn_on().scale_factor_g;
    const nav::StateVec e = f.error_against(t);
    for (int i = 0; i < nav::kNumStates; ++i) inside[i] += std::abs(e[i]) <= 3.0 * std::sqrt(f.P()(i, i)) ? 1 : 0;
    ++epochs;
    sum2_radar += e.head<3>().squaredNorm();
    sum2_egi += nav::position_error_n(o.pva.pos, body[k + 1].pva.pos).squaredNorm();
  }
  // THEN every state's error is inside ±3σ at ≥ 99 % of the epochs
  const char* names[7] = {"pos", "vel", "att", "b_a", "b_g", "s_a", "s_g"};
  for (int i = 0; i < nav::kNumStates; ++i) {
    const double frac = static_cast<double>(inside[i]) / epochs;
    if (i % 3 == 0) std::printf("  %-3s inside ±3σ:", names[i / 3]);
    std::printf(" %.1f %%", 100.0 * frac);
    if (i % 3 == 2) std::printf("\n");
    EXPECT_GE(frac, 0.99) << "state " << i;
  }
  // AND the radar filter's position RMS is below the EGI's (the paper: 0.685 m vs 2.171 m)
  const double rms_radar = std::sqrt(sum2_radar / epochs), rms_egi = std::sqrt(sum2_egi / epochs);
  std::printf("paper case: radar filter position RMS %.3f m, EGI output position RMS %.3f m (EGI at %.0f Hz, %d epochs)\n",
              rms_radar, rms_egi, egi_cfg.rate_hz, epochs);
  EXPECT_LT(rms_radar, rms_egi);
}

}  // namespace
}  // namespace navmc
