// The static-IMU Allan experiment (`navmc imu allan`) against every grade preset: the noise
// the model generates must have the spectra its configuration names, as read by the
// IEEE Std 952 method (overlapping Allan deviation and slope fits).
//
// Fixed seeds (1 for every case, not tuned). What a record can resolve: the white-noise
// slope meets the bias-instability floor at the corner τ_c = (N / (0.664 B))²; the floor is
// read off the flat part of the curve beyond it, where the number of independent clusters
// T/τ sets the scatter. A 2 h record resolves B to ±25 % when τ_c ≤ T/50 (≥ 50 clusters at
// the corner). Two gyro triads have corners far beyond that — navigation grade (HG9900:
// 0.002 °/√h over a 0.0035 °/h floor, τ_c ≈ 1180 s) and tactical MEMS (STIM300: τ_c ≈ 320 s)
// — so no estimator can read their floor from 2 h of data (measured spread ±60 % and ±35 %
// over seeds). Their floors are checked on records of 300 τ_c at 10 Hz instead.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "analysis/allan.hpp"
#include "engine/imu_allan.hpp"
#include "imu/grades.hpp"

namespace navmc {
namespace {

constexpr double kNoiseTol = 0.10;  // acceptance: ARW/VRW within ±10 %
constexpr double kBiasTol = 0.25;   // acceptance: bias instability within ±25 %

double corner_s(const imu::TriadErrorConfig& c) {
  const double r = c.noise_density / (analysis::kFlickerFloorFactor * c.bias_instability);
  return r * r;
}

void expect_triad(const std::string& what, const imu::TriadErrorConfig& c, const std::array<engine::AxisAllan, 3>& axes,
                  bool check_bias) {
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(what + " axis " + std::to_string(i));
    const analysis::AllanFit& f = axes[i].fit;
    EXPECT_NEAR(f.N / c.noise_density, 1.0, kNoiseTol) << "N " << f.N << " configured " << c.noise_density;
    if (check_bias) {
      EXPECT_NEAR(f.B / c.bias_instability, 1.0, kBiasTol) << "B " << f.B << " configured " << c.bias_instability;
    }
  }
}

class EveryPreset : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryPreset, TwoHourStaticRecordAt100HzGivesTheConfiguredCoefficients) {
  // GIVEN the preset's IMU, motionless for 2 h at 100 Hz
  const imu::GradePreset& p = imu::grade_preset(GetParam());
  engine::StaticAllanOptions o;
  o.hours = 2.0;
  o.rate_hz = 100.0;
  o.seed = 1;
  // WHEN its errors go through the Allan analysis
  const engine::StaticAllanResult r = engine::static_imu_allan(p.config, o);
  // THEN ARW/VRW are within ±10 % on every axis, and B within ±25 % wherever 2 h resolves
  // the floor (see the file notes)
  const double T = o.hours * 3600.0;
  const bool gyro_resolved = corner_s(p.config.gyro) <= T / 50.0;
  const bool accel_resolved = corner_s(p.config.accel) <= T / 50.0;
  EXPECT_TRUE(accel_resolved);
  expect_triad("gyro", p.config.gyro, r.gyro, gyro_resolved);
  expect_triad("accel", p.config.accel, r.accel, accel_resolved);
  const std::string name = p.name;
  // The corner rule leaves out exactly the two gyro triads named in the file notes.
  EXPECT_EQ(gyro_resolved, name != "navigation" && name != "tactical_mems") << name;
}

INSTANTIATE_TEST_SUITE_P(GradePresets, EveryPreset,
                         ::testing::Values("navigation", "tactical_rlg", "tactical_mems", "industrial_mems",
                                           "consumer"));

class SlowGyroFloor : public ::testing::TestWithParam<const char*> {};

TEST_P(SlowGyroFloor, RecordOf300CornerTimesResolvesTheFloor) {
  // GIVEN a gyro triad whose floor 2 h cannot resolve, on a record of 300 τ_c at 10 Hz
  const imu::GradePreset& p = imu::grade_preset(GetParam());
  engine::StaticAllanOptions o;
  o.rate_hz = 10.0;
  o.hours = std::ceil(300.0 * corner_s(p.config.gyro) / 3600.0);
  o.seed = 1;
  const engine::StaticAllanResult r = engine::static_imu_allan(p.config, o);
  // THEN its bias instability is within ±25 % and its ARW within ±10 % on every axis
  expect_triad("gyro", p.config.gyro, r.gyro, true);
  std::printf("%s gyro floor on %.0f h at 10 Hz: B/B_cfg = %.3f %.3f %.3f\n", p.name.c_str(), o.hours,
              r.gyro[0].fit.B / p.config.gyro.bias_instability, r.gyro[1].fit.B / p.config.gyro.bias_instability,
              r.gyro[2].fit.B / p.config.gyro.bias_instability);
}

INSTANTIATE_TEST_SUITE_P(GradePresets, SlowGyroFloor, ::testing::Values("navigation", "tactical_mems"));

TEST(StaticImuAllan, RateRandomWalkHasItsSlopeAndCoefficient) {
  // GIVEN a gyro triad with white noise and a rate random walk crossing at τ = 3 s, so two
  // decades of the 2 h curve (≥ 10 independent clusters) follow the +½ slope
  imu::ImuErrorConfig cfg;
  cfg.gyro.noise_density = 1e-4;                            // [rad/√s]
  cfg.gyro.rate_random_walk = 1e-4 * std::sqrt(3.0) / 3.0;  // N/√τ = K√(τ/3) at τ = 3 s
  engine::StaticAllanOptions o;
  o.hours = 2.0;
  const engine::StaticAllanResult r = engine::static_imu_allan(cfg, o);
  // THEN the +½ slope is found and K is read within ±10 % (and N within ±10 %) per axis
  for (int i = 0; i < 3; ++i) {
    const analysis::AllanFit& f = r.gyro[i].fit;
    ASSERT_TRUE(f.K_region.found) << i;
    EXPECT_NEAR(f.K / cfg.gyro.rate_random_walk, 1.0, 0.10) << i;
    EXPECT_NEAR(f.N / cfg.gyro.noise_density, 1.0, kNoiseTol) << i;
  }
}

TEST(StaticImuAllan, SameSeedIsBitIdentical) {
  const imu::GradePreset& p = imu::grade_preset("consumer");
  engine::StaticAllanOptions o;
  o.hours = 0.05;
  const engine::StaticAllanResult a = engine::static_imu_allan(p.config, o);
  const engine::StaticAllanResult b = engine::static_imu_allan(p.config, o);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.gyro[i].curve.adev, b.gyro[i].curve.adev);
    EXPECT_EQ(a.accel[i].curve.adev, b.accel[i].curve.adev);
  }
  o.seed = 2;
  const engine::StaticAllanResult c = engine::static_imu_allan(p.config, o);
  EXPECT_NE(a.gyro[0].curve.adev, c.gyro[0].curve.adev);
}

}  // namespace
}  // namespace navmc
