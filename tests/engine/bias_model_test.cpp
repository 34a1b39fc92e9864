// The filters' model of the IMU's in-run bias (filters.<name>.bias_model, bias_match_s;
// engine/navigator_factory.cpp): for every grade preset and both triads, the Gauss–Markov
// state has the truth's stationary variance (turn-on, flicker bank, g-sensitive part) and
// changes over the match horizon as much as the truth's flicker bank does; the process-noise
// scale multiplies its driving PSD; the random walk is the former model, PSD B².

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/units.hpp"
#include "engine/campaign.hpp"
#include "engine/navigator_factory.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"

namespace navmc::engine {
namespace {

/// 2σ²(1 − e^{−T/τ}): a first-order Gauss–Markov process's change variance over T.
double gm_change(const nav::SensorStateConfig& s, double T) { return -2.0 * s.sigma * s.sigma * std::expm1(-T / s.tau_s); }

TEST(BiasModel, GaussMarkovHasTheTruthsVarianceAndItsChangeAtTheHorizon) {
  for (const imu::GradePreset& g : imu::grade_presets()) {
    for (const double T : {1.0, 3.0, 30.0}) {
      FilterSpec f;
      f.bias_match_s = T;
      ImuSpec imu_spec;
      imu_spec.grade = g.name;
      const nav::InsFilterConfig c = filter_config(imu_spec, f, "grade");
      const imu::ImuErrorConfig& e = g.config;
      const double g_part = e.gyro_g_sensitivity * units::kStandardGravity * std::sqrt(3.0);
      const struct {
        const char* name;
        const nav::SensorStateConfig& state;
        const imu::TriadErrorConfig& truth;
        double g_part;
      } triads[] = {{"gyro", c.noise.gyro_bias, e.gyro, g_part}, {"accel", c.noise.accel_bias, e.accel, 0.0}};
      for (const auto& t : triads) {
        SCOPED_TRACE(g.name + " " + t.name + " T = " + std::to_string(T));
        ASSERT_EQ(t.state.model, nav::SensorStateModel::gauss_markov);
        const double var = t.truth.bias_repeatability * t.truth.bias_repeatability + imu::flicker_variance(t.truth) +
                           t.g_part * t.g_part;
        EXPECT_NEAR(t.state.sigma * t.state.sigma / var, 1.0, 1e-12);
        EXPECT_NEAR(gm_change(t.state, T) / imu::flicker_change_variance(t.truth, T), 1.0, 1e-9);
        // Beyond the horizon the state's change saturates at 2σ²; the bank's keeps growing
        // toward 2Σσ_i², which a turn-on part keeps below it.
        EXPECT_LT(imu::flicker_change_variance(t.truth, 1e6), gm_change(t.state, 1e6));
        if (T == 3.0) std::printf("  %-16s %-5s sigma_b %.4g, tau %.4g s\n", g.name.c_str(), t.name, t.state.sigma, t.state.tau_s);
      }
    }
  }
}

TEST(BiasModel, ProcessNoiseScaleMultipliesTheDrivingPsd) {
  ImuSpec imu_spec;
  FilterSpec f;
  const nav::InsFilterConfig one = filter_config(imu_spec, f, "grade");
  f.process_noise_scale = 4.0;
  const nav::InsFilterConfig four = filter_config(imu_spec, f, "grade");
  EXPECT_DOUBLE_EQ(four.noise.gyro_bias.sigma, one.noise.gyro_bias.sigma);
  EXPECT_NEAR(four.noise.gyro_bias.q_psd() / one.noise.gyro_bias.q_psd(), 4.0, 1e-12);
  EXPECT_NEAR(four.noise.accel_bias.q_psd() / one.noise.accel_bias.q_psd(), 4.0, 1e-12);
}

TEST(BiasModel, RandomWalkIsTheFormerModel) {
  ImuSpec imu_spec;
  FilterSpec f;
  f.bias_model = FilterSpec::BiasModel::random_walk;
  const nav::InsFilterConfig c = filter_config(imu_spec, f, "grade");
  const imu::ImuErrorConfig& e = imu::grade_preset(imu_spec.grade).config;
  EXPECT_EQ(c.noise.gyro_bias.model, nav::SensorStateModel::random_walk);
  EXPECT_DOUBLE_EQ(c.noise.gyro_bias.psd, e.gyro.bias_instability * e.gyro.bias_instability);
  EXPECT_DOUBLE_EQ(c.noise.accel_bias.psd, e.accel.bias_instability * e.accel.bias_instability);
  // Over 100 s it allows about 18 times the bank's change (why it is no longer the default).
  const double ratio = 100.0 * c.noise.gyro_bias.psd / imu::flicker_change_variance(e.gyro, 100.0);
  EXPECT_GT(ratio, 15.0);
  EXPECT_LT(ratio, 20.0);
}

TEST(BiasModel, TheKeysAreReadAndAnUnknownModelIsRefusedNamingTheKey) {
  const std::string base = "[campaign]\nname = \"b\"\nruns = 1\nseed = 1\n[filters.egi]\n";
  const Campaign c = parse_campaign(base + "bias_model = \"random_walk\"\nbias_match_s = 7.5\n", "b.toml");
  EXPECT_EQ(c.nominal.egi_filter.bias_model, FilterSpec::BiasModel::random_walk);
  EXPECT_EQ(c.nominal.egi_filter.bias_match_s, 7.5);
  EXPECT_EQ(c.nominal.radar_filter.bias_model, FilterSpec::BiasModel::gauss_markov);
  try {
    parse_campaign(base + "bias_model = \"flicker\"\n", "b.toml");
    FAIL() << "accepted an unknown bias model";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("filters.egi.bias_model"), std::string::npos) << e.what();
  }
  try {
    parse_campaign(base + "bias_match_s = 0\n", "b.toml");
    FAIL() << "accepted a zero match horizon";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("filters.egi.bias_match_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navmc::engine
