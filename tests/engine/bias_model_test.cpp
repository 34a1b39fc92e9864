// The filters' model of the IMU's in-run bias (filters.<name>.bias_model, bias_match_s;
// engine/navigator_factory.cpp): for every grade preset and both triads, the Gauss–Markov
// state has the truth's stationary variance (turn-on, flicker bank, g-sensitive part) and
// changes over the match horizon as much as the truth's flicker bank does; the process-noise
// scale multiplies its driving PSD; the split model takes the bank's fast components for white
// noise and matches the rest; the random walk is the former model, PSD B².

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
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

/// The filter configuration `f` gives for grade `g`.
nav::InsFilterConfig config_for(const imu::GradePreset& g, const FilterSpec& f) {
  ImuSpec imu_spec;
  imu_spec.grade = g.name;
  return filter_config(imu_spec, f, "grade");
}

/// [rad/s] The σ of the g-sensitive gyro bias at 1 g on every axis (its share of σ_b).
double g_part_of(const imu::ImuErrorConfig& e) { return e.gyro_g_sensitivity * units::kStandardGravity * std::sqrt(3.0); }

TEST(BiasModel, GaussMarkovHasTheTruthsVarianceAndItsChangeAtTheHorizon) {
  for (const imu::GradePreset& g : imu::grade_presets()) {
    for (const double T : {1.0, 3.0, 30.0}) {
      FilterSpec f;
      f.bias_match_s = T;
      const nav::InsFilterConfig c = config_for(g, f);
      const imu::ImuErrorConfig& e = g.config;
      const double g_part = g_part_of(e);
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

TEST(BiasModel, SplitTakesTheFastComponentsForWhiteNoiseAndMatchesTheRest) {
  // GIVEN the split model, the accelerometers cut at 10 s and matched at 10 s, the gyros at
  // 30 s and 100 s (their own keys)
  for (const imu::GradePreset& g : imu::grade_presets()) {
    FilterSpec f;
    f.bias_model = FilterSpec::BiasModel::split;
    f.bias_white_below_s = 10.0;
    f.bias_match_s = 10.0;
    f.gyro_bias_white_below_s = 30.0;
    f.gyro_bias_match_s = 100.0;
    f.process_noise_scale = 2.0;
    const nav::InsFilterConfig c = config_for(g, f);
    const imu::ImuErrorConfig& e = g.config;
    const double g_part = g_part_of(e);
    const struct {
      const char* name;
      const nav::SensorStateConfig& state;
      double psd;
      const imu::TriadErrorConfig& truth;
      double g_part, cut, T;
    } triads[] = {{"gyro", c.noise.gyro_bias, c.noise.gyro_psd, e.gyro, g_part, 30.0, 100.0},
                  {"accel", c.noise.accel_bias, c.noise.accel_psd, e.accel, 0.0, 10.0, 10.0}};
    for (const auto& t : triads) {
      SCOPED_TRACE(g.name + " " + t.name);
      // The bank's components from the documented law (imu/error_model.hpp): τ_i = τ_min/10 ·
      // 10^i, σ_i² = B² ln10/π, split at the cut.
      double fast_psd = 0.0, slow_var = 0.0, slow_change = 0.0;
      const double var_i = t.truth.bias_instability * t.truth.bias_instability * std::log(10.0) / std::numbers::pi;
      for (int i = 0; i < imu::flicker_components(t.truth); ++i) {
        const double tau = t.truth.flicker_tau_min_s / 10.0 * std::pow(10.0, i);
        if (tau < t.cut) {
          fast_psd += 2.0 * var_i * tau;
        } else {
          slow_var += var_i;
          slow_change += 2.0 * var_i * (1.0 - std::exp(-t.T / tau));
        }
      }
      // THEN the white noise is the ARW² (VRW²) plus the fast components' low-frequency PSD,
      // scaled by the process-noise scale
      EXPECT_NEAR(t.psd / (2.0 * (t.truth.noise_density * t.truth.noise_density + fast_psd)), 1.0, 1e-12);
      // AND the state has the turn-on, g-sensitive and slow components' variance, and changes
      // over its horizon as the slow components do (τ/k for the scale k)
      ASSERT_EQ(t.state.model, nav::SensorStateModel::gauss_markov);
      const double var = t.truth.bias_repeatability * t.truth.bias_repeatability + slow_var + t.g_part * t.g_part;
      EXPECT_NEAR(t.state.sigma * t.state.sigma / var, 1.0, 1e-12);
      nav::SensorStateConfig unscaled = t.state;
      unscaled.tau_s *= f.process_noise_scale;
      EXPECT_NEAR(gm_change(unscaled, t.T) / slow_change, 1.0, 1e-9);
    }
  }
  // AND its truth is the bias less the components below the cut, per triad; the other models
  // estimate the whole bias
  FilterSpec f;
  f.gyro_bias_white_below_s = 30.0;
  EXPECT_EQ(f.bias_truth_cut_s(FilterSpec::Triad::gyro), 0.0);
  f.bias_model = FilterSpec::BiasModel::split;
  EXPECT_EQ(f.bias_truth_cut_s(FilterSpec::Triad::gyro), 30.0);
  EXPECT_EQ(f.bias_truth_cut_s(FilterSpec::Triad::accel), f.bias_white_below_s);
  f.gyro_bias_white_below_s = 0.0;
  EXPECT_EQ(f.bias_truth_cut_s(FilterSpec::Triad::gyro), f.bias_white_below_s);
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
  const Campaign split = parse_campaign(base +
                                            "bias_model = \"split\"\nbias_white_below_s = 20\ngyro_bias_white_below_s = "
                                            "40\ngyro_bias_match_s = 200\n",
                                        "b.toml");
  EXPECT_EQ(split.nominal.egi_filter.bias_model, FilterSpec::BiasModel::split);
  EXPECT_EQ(split.nominal.egi_filter.bias_white_below_s, 20.0);
  EXPECT_EQ(split.nominal.egi_filter.gyro_bias_white_below_s, 40.0);
  EXPECT_EQ(split.nominal.egi_filter.match_s(FilterSpec::Triad::gyro), 200.0);
  EXPECT_EQ(split.nominal.egi_filter.match_s(FilterSpec::Triad::accel), 3.0);
  EXPECT_EQ(c.nominal.radar_filter.bias_model, FilterSpec::BiasModel::gauss_markov);
  try {
    parse_campaign(base + "bias_model = \"flicker\"\n", "b.toml");
    FAIL() << "accepted an unknown bias model";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("filters.egi.bias_model"), std::string::npos) << e.what();
  }
  try {
    parse_campaign(base + "bias_white_below_s = -1\n", "b.toml");
    FAIL() << "accepted a negative cut";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("filters.egi.bias_white_below_s"), std::string::npos) << e.what();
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
