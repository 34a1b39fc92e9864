// IMU error model (paper eq. 18–20) and grade presets.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "core/units.hpp"

namespace navmc::imu {
namespace {

constexpr Ticks k100Hz = 10'000'000;
constexpr double kDt = 0.01;

ImuIncrement constant_motion() {
  // A constant rotation rate and specific force, as in a steady manoeuvre.
  ImuIncrement in;
  in.dtheta_ib_b = Vec3(0.3, -0.2, 0.5) * kDt;      // [rad/s]·dt
  in.dv_ib_b = Vec3(1.5, -0.7, -9.81) * kDt;        // [m/s²]·dt
  return in;
}

/// eq. 19 written out independently of the library: q = [cos ½θ, θ/|θ| sin ½θ] → DCM.
Mat3 eq19_dcm(const Vec3& theta) {
  const double a = theta.norm();
  const Vec3 u = theta / a;
  const double w = std::cos(0.5 * a), s = std::sin(0.5 * a);
  const double x = u.x() * s, y = u.y() * s, z = u.z() * s;
  Mat3 C;
  C << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return C;
}

TEST(ImuErrorModel, MisalignmentAndScaleFactorFollowEq18To20) {
  // GIVEN a triad pair with only misalignment and scale factor (no noise, no bias)
  ImuErrorConfig cfg;
  cfg.gyro.misalignment_rad = 1e-3;
  cfg.gyro.scale_factor = 500e-6;
  cfg.accel.misalignment_rad = 2e-3;
  cfg.accel.scale_factor = 300e-6;
  ImuErrorModel m(cfg, 7, 3, 1, k100Hz);
  const TurnOnErrors& t = m.turn_on();
  ASSERT_GT(t.misalignment_g_rad.norm(), 0.0);
  ASSERT_GT(t.scale_factor_a.norm(), 0.0);
  // WHEN a constant rate and specific force pass through it
  const ImuIncrement in = constant_motion();
  const ImuIncrement out = m.apply(in);
  // THEN the output is exactly C_m C_s x (eq. 18 without noise terms)
  const Vec3 want_g = eq19_dcm(t.misalignment_g_rad) *
                      (Mat3::Identity() + Mat3(t.scale_factor_g.asDiagonal())) * in.dtheta_ib_b;
  const Vec3 want_a = eq19_dcm(t.misalignment_a_rad) *
                      (Mat3::Identity() + Mat3(t.scale_factor_a.asDiagonal())) * in.dv_ib_b;
  constexpr double kRelTol = 1e-12;  // the acceptance bound; rounding is ~1e-16
  EXPECT_LT((out.dtheta_ib_b - want_g).norm(), kRelTol * in.dtheta_ib_b.norm());
  EXPECT_LT((out.dv_ib_b - want_a).norm(), kRelTol * in.dv_ib_b.norm());
  // AND the errors have the size of what was configured
  EXPECT_LT(t.misalignment_g_rad.norm(), 6e-3);
  EXPECT_LT(t.scale_factor_g.cwiseAbs().maxCoeff(), 6 * 500e-6);
}

TEST(ImuErrorModel, ZeroConfigIsTransparent) {
  ImuErrorModel m(ImuErrorConfig{}, 1, 0, 0, k100Hz);
  const ImuIncrement in = constant_motion();
  for (int k = 0; k < 10; ++k) {
    const ImuIncrement out = m.apply(in);
    EXPECT_EQ(out.dtheta_ib_b, in.dtheta_ib_b);
    EXPECT_EQ(out.dv_ib_b, in.dv_ib_b);
  }
}

TEST(ImuErrorModel, TurnOnBiasIsConstantWithinARunAndHasItsSigmaAcrossRuns) {
  // GIVEN only a bias repeatability of σ = 1 deg/h
  ImuErrorConfig cfg;
  const double sigma = 1.0 * units::kDegPerHour_radps;
  cfg.gyro.bias_repeatability = sigma;
  const ImuIncrement in = constant_motion();
  // WHEN 2000 runs are drawn
  constexpr int kRuns = 2000;
  double sum2 = 0.0;
  for (int r = 0; r < kRuns; ++r) {
    ImuErrorModel m(cfg, 11, r, 0, k100Hz);
    const Vec3 e0 = (m.apply(in).dtheta_ib_b - in.dtheta_ib_b) / kDt;
    const Vec3 e1 = (m.apply(in).dtheta_ib_b - in.dtheta_ib_b) / kDt;
    ASSERT_LT((e0 - e1).norm(), 1e-15);  // constant within the run
    ASSERT_LT((e0 - m.turn_on().bias_repeatability_g).norm(), 1e-15);
    sum2 += e0.squaredNorm();
  }
  // THEN the sample variance over 3·2000 values matches σ² within its 99.9 % band
  // (χ²/n with n = 6000 has relative σ sqrt(2/n) = 1.8 %; 3.3σ = 6 %).
  const double var = sum2 / (3.0 * kRuns);
  EXPECT_NEAR(var / (sigma * sigma), 1.0, 0.06);
}

TEST(ImuErrorModel, WhiteNoisePerSampleSigmaIsDensityTimesRootDt) {
  // GIVEN ARW 0.15 deg/sqrt(h) and VRW 0.06 m/s/sqrt(h) (STIM300 class)
  ImuErrorConfig cfg;
  cfg.gyro.noise_density = 0.15 * units::kDegPerRootHour_radprts;
  cfg.accel.noise_density = 0.06 / 60.0;
  ImuErrorModel m(cfg, 5, 0, 0, k100Hz);
  const ImuIncrement in = constant_motion();
  constexpr int kN = 200'000;
  Vec3 s2g = Vec3::Zero(), s2a = Vec3::Zero();
  for (int k = 0; k < kN; ++k) {
    const ImuIncrement out = m.apply(in);
    s2g += (out.dtheta_ib_b - in.dtheta_ib_b).cwiseAbs2();
    s2a += (out.dv_ib_b - in.dv_ib_b).cwiseAbs2();
  }
  // THEN σ per increment = N·sqrt(dt): variance within 5 standard errors (sqrt(2/N) = 0.32 %)
  const double tol = 5.0 * std::sqrt(2.0 / kN);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s2g[i] / kN / (cfg.gyro.noise_density * cfg.gyro.noise_density * kDt), 1.0, tol) << i;
    EXPECT_NEAR(s2a[i] / kN / (cfg.accel.noise_density * cfg.accel.noise_density * kDt), 1.0, tol) << i;
  }
}

TEST(ImuErrorModel, SameSeedIsBitIdenticalAndInstancesDiffer) {
  const ImuErrorConfig cfg = grade_preset("consumer").config;
  ImuErrorModel a(cfg, 42, 9, 1, k100Hz), b(cfg, 42, 9, 1, k100Hz), c(cfg, 42, 9, 2, k100Hz);
  const ImuIncrement in = constant_motion();
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    const ImuIncrement oa = a.apply(in), ob = b.apply(in), oc = c.apply(in);
    ASSERT_EQ(oa.dtheta_ib_b, ob.dtheta_ib_b) << k;
    ASSERT_EQ(oa.dv_ib_b, ob.dv_ib_b) << k;
    differs = differs || oa.dtheta_ib_b != oc.dtheta_ib_b;
  }
  EXPECT_TRUE(differs);
}

TEST(ImuErrorModel, NoiseSourcesAreUncorrelated) {
  // GIVEN gyro and accelerometer white noise of one IMU, 10^6 samples
  ImuErrorConfig cfg;
  cfg.gyro.noise_density = 1e-4;
  cfg.accel.noise_density = 1e-3;
  ImuErrorModel m(cfg, 3, 1, 0, k100Hz);
  const ImuIncrement in = constant_motion();
  constexpr int kN = 1'000'000;
  double sg = 0, sa = 0, sgg = 0, saa = 0, sga = 0;
  for (int k = 0; k < kN; ++k) {
    const ImuIncrement o = m.apply(in);
    const double g = o.dtheta_ib_b.x() - in.dtheta_ib_b.x();
    const double a = o.dv_ib_b.x() - in.dv_ib_b.x();
    sg += g; sa += a; sgg += g * g; saa += a * a; sga += g * a;
  }
  const double cov = sga / kN - (sg / kN) * (sa / kN);
  const double rho = cov / std::sqrt((sgg / kN - sg * sg / kN / kN) * (saa / kN - sa * sa / kN / kN));
  // THEN |ρ| < 0.01 (the acceptance bound; 1σ of ρ is 1e-3 at N = 10^6)
  EXPECT_LT(std::abs(rho), 0.01);
}

TEST(ImuErrorModel, QuantizationKeepsTheResidual) {
  // A 2e-3 rad/s LSB at 100 Hz: each output is a whole number of LSBs, and the sum of the
  // outputs never drifts from the sum of the inputs by more than one LSB.
  ImuErrorConfig cfg;
  cfg.gyro.quantization = 2e-3;
  ImuErrorModel m(cfg, 1, 0, 0, k100Hz);
  const double lsb = 2e-3 * kDt;
  const ImuIncrement in = constant_motion();
  Vec3 sum_in = Vec3::Zero(), sum_out = Vec3::Zero();
  for (int k = 0; k < 10'000; ++k) {
    const ImuIncrement o = m.apply(in);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(o.dtheta_ib_b[i] / lsb, std::round(o.dtheta_ib_b[i] / lsb), 1e-6);
    }
    sum_in += in.dtheta_ib_b;
    sum_out += o.dtheta_ib_b;
  }
  EXPECT_LE((sum_out - sum_in).cwiseAbs().maxCoeff(), 0.5 * lsb + 1e-15);
}

TEST(ImuErrorModel, GSensitiveBiasFollowsSpecificForce) {
  ImuErrorConfig cfg;
  cfg.gyro_g_sensitivity = 1e-5;
  ImuErrorModel m(cfg, 2, 0, 0, k100Hz);
  const ImuIncrement in = constant_motion();
  const ImuIncrement o = m.apply(in);
  const Vec3 want = m.turn_on().G * (in.dv_ib_b / kDt) * kDt;
  EXPECT_LT((o.dtheta_ib_b - in.dtheta_ib_b - want).norm(), 1e-18);
  EXPECT_GT(m.turn_on().G.norm(), 0.0);
}

TEST(FlickerGenerator, AnalyticAllanFloorIsFlatAcrossTheBand) {
  // The generator's components (a GM process per decade, σ_i² = B² ln10/π) have the
  // analytic Allan variance σ²(τ) = Σ 2σ_i²T_i/τ [1 − T_i/(2τ)(3 − 4e^{−τ/T_i} + e^{−2τ/T_i})];
  // over [τ_min, τ_max] it must stay within ±2.5 % of the IEEE floor 0.664·B.
  const double B = 1.0;
  RandomStream s({1, 0, StreamSource::gyro_bias_instability, 0});
  const FlickerGenerator f(B, 1.0, 1e4, kDt, s);
  ASSERT_EQ(f.components(), 7);
  double lo = 1e9, hi = 0.0;
  for (double lt = 0.0; lt <= 4.0; lt += 0.01) {
    const double tau = std::pow(10.0, lt);
    double av = 0.0;
    for (int i = 0; i < f.components(); ++i) {
      const double T = f.correlation_time_s(i), s2 = f.component_sigma(i) * f.component_sigma(i), x = tau / T;
      av += 2.0 * s2 * T / tau * (1.0 - T / (2.0 * tau) * (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)));
    }
    const double ratio = std::sqrt(av) / (std::sqrt(2.0 * std::log(2.0) / std::numbers::pi) * B);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
  }
  std::printf("flicker analytic ADEV / (0.664 B) over [1, 1e4] s: %.4f .. %.4f\n", lo, hi);
  EXPECT_GT(lo, 0.975);
  EXPECT_LT(hi, 1.025);
}

TEST(FlickerGenerator, ItsLawIsTheOneTheFiltersAreGiven) {
  // flicker_variance and flicker_change_variance (what the filters' bias model is built from,
  // engine/navigator_factory.cpp) against the generator itself: 4000 independent axes started
  // stationary, the variance of b(0) and of b(T) − b(0) for T = 1, 10, 100 s. Each estimate is
  // a mean of 4000 χ²(1) draws, relative σ √(2/4000) = 2.2 %: the tolerance is 5 σ.
  TriadErrorConfig c;
  c.bias_instability = 1.0;
  c.flicker_tau_min_s = 1.0;
  c.flicker_tau_max_s = 1e4;
  ASSERT_EQ(flicker_components(c), 7);
  EXPECT_NEAR(flicker_variance(c), 7.0 * std::log(10.0) / std::numbers::pi, 1e-12);
  constexpr int kAxes = 4000;
  const std::vector<double> lags{1.0, 10.0, 100.0};
  std::vector<double> change(lags.size(), 0.0);
  double var0 = 0.0;
  for (int a = 0; a < kAxes; ++a) {
    RandomStream s({7, static_cast<std::uint64_t>(a), StreamSource::gyro_bias_instability, 0});
    FlickerGenerator f(c.bias_instability, c.flicker_tau_min_s, c.flicker_tau_max_s, kDt, s);
    const double b0 = f.next(s);
    var0 += b0 * b0 / kAxes;
    std::size_t j = 0;
    for (int k = 1; j < lags.size(); ++k) {
      const double b = f.next(s);
      if (std::abs(k * kDt - lags[j]) < 0.5 * kDt) change[j++] += (b - b0) * (b - b0) / kAxes;
    }
  }
  const double tol = 5.0 * std::sqrt(2.0 / kAxes);
  std::printf("flicker law, generated / analytic: variance %.4f", var0 / flicker_variance(c));
  EXPECT_NEAR(var0 / flicker_variance(c), 1.0, tol);
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const double d = flicker_change_variance(c, lags[j]);
    std::printf(", D(%g s) %.4f", lags[j], change[j] / d);
    EXPECT_NEAR(change[j] / d, 1.0, tol) << lags[j];
  }
  std::printf("\n");
  // AND the structure function grows as the 1/f law's logarithm: about 2σ_i² a decade of T
  const double per_decade = 2.0 * std::log(10.0) / std::numbers::pi;
  EXPECT_NEAR((flicker_change_variance(c, 100.0) - flicker_change_variance(c, 10.0)) / per_decade, 1.0, 0.2);
}

TEST(FlickerGenerator, ItsFastComponentsAreTheLawASplitModelTakesForNoise) {
  // current_below(c), the share of the components of τ_i < c (what a split bias model takes
  // for white noise, engine/navigator_factory.cpp), against the law the filters are given:
  // 4000 stationary axes, c = 30 s (components of τ 0.1, 1 and 10 s below it). The fast part's
  // variance is Σ_{τ_i < c} σ_i², the slow rest's (the state's truth) Σ_{τ_i ≥ c} σ_i², and the
  // rest's change over 10 and 100 s is flicker_change_variance(c, T, c); tolerance 5 σ as above.
  // (Not over 1 s: the slow components are interpolated linearly between update points 1.3 s
  // and more apart, which smooths them below the exact law at lags shorter than that.)
  TriadErrorConfig c;
  c.bias_instability = 1.0;
  c.flicker_tau_min_s = 1.0;
  c.flicker_tau_max_s = 1e4;
  constexpr double kCut = 30.0;
  const double var_i = std::log(10.0) / std::numbers::pi;
  ASSERT_NEAR(flicker_variance(c, kCut), 4.0 * var_i, 1e-12);  // τ 100 s .. 1e5 s
  ASSERT_NEAR(flicker_white_psd(c, kCut), 2.0 * var_i * (0.1 + 1.0 + 10.0), 1e-12);
  EXPECT_EQ(flicker_variance(c, 0.0), flicker_variance(c));
  EXPECT_EQ(flicker_change_variance(c, 10.0, 0.0), flicker_change_variance(c, 10.0));
  constexpr int kAxes = 4000;
  const std::vector<double> lags{10.0, 100.0};
  std::vector<double> change(lags.size(), 0.0);
  double var_fast = 0.0, var_slow = 0.0, worst_all = 0.0;
  for (int a = 0; a < kAxes; ++a) {
    RandomStream s({8, static_cast<std::uint64_t>(a), StreamSource::gyro_bias_instability, 0});
    FlickerGenerator f(c.bias_instability, c.flicker_tau_min_s, c.flicker_tau_max_s, kDt, s);
    EXPECT_EQ(f.current_below(kCut), 0.0);  // before the first sample
    const double b0 = f.next(s);
    const double fast0 = f.current_below(kCut), slow0 = b0 - fast0;
    var_fast += fast0 * fast0 / kAxes;
    var_slow += slow0 * slow0 / kAxes;
    std::size_t j = 0;
    for (int k = 1; j < lags.size(); ++k) {
      const double b = f.next(s);
      // Every component below an infinite cut: the whole value, at every sample (across the
      // components' update points, where the bookkeeping changes segment).
      if (a < 20) worst_all = std::max(worst_all, std::abs(f.current_below(1e300) - b));
      if (std::abs(k * kDt - lags[j]) < 0.5 * kDt) {
        const double slow = b - f.current_below(kCut);
        change[j++] += (slow - slow0) * (slow - slow0) / kAxes;
      }
    }
  }
  const double tol = 5.0 * std::sqrt(2.0 / kAxes);
  std::printf("split at %g s, generated / analytic: fast variance %.4f, slow %.4f", kCut,
              var_fast / (3.0 * var_i), var_slow / flicker_variance(c, kCut));
  EXPECT_LT(worst_all, 1e-10);  // the incremental sums' rounding, resynchronized every 1024 samples
  EXPECT_NEAR(var_fast / (3.0 * var_i), 1.0, tol);
  EXPECT_NEAR(var_slow / flicker_variance(c, kCut), 1.0, tol);
  for (std::size_t j = 0; j < lags.size(); ++j) {
    const double d = flicker_change_variance(c, lags[j], kCut);
    std::printf(", slow D(%g s) %.4f", lags[j], change[j] / d);
    EXPECT_NEAR(change[j] / d, 1.0, tol) << lags[j];
  }
  std::printf("\n");
  // AND over 1 s the slow part changes by under 1 % of what the whole bank does
  EXPECT_LT(flicker_change_variance(c, 1.0, kCut), 0.01 * flicker_change_variance(c, 1.0));
}

TEST(FlickerGenerator, ComponentsAreUpdatedSparsely) {
  RandomStream s({1, 0, StreamSource::gyro_bias_instability, 0});
  const FlickerGenerator f(1.0, 1.0, 1e4, kDt, s);
  double updates_per_sample = 0.0;
  for (int i = 0; i < f.components(); ++i) {
    // Every component is updated at least 50 times per correlation time, or every sample.
    if (f.update_interval(i) > 1) {
      EXPECT_LE(f.update_interval(i) * kDt, f.correlation_time_s(i) / 50.0 + 1e-12);
    }
    // ... and not needlessly often: twice the interval would break the rule.
    EXPECT_GT(2 * f.update_interval(i) * kDt, f.correlation_time_s(i) / 50.0);
    updates_per_sample += 1.0 / f.update_interval(i);
  }
  EXPECT_LT(updates_per_sample, 2.0);
}

TEST(ImuErrorConfig, BadValuesNameTheFieldAndValue) {
  struct Case {
    const char* field;
    void (*set)(ImuErrorConfig&);
    const char* value;
  };
  const Case cases[] = {
      {"gyro.noise_density", [](ImuErrorConfig& c) { c.gyro.noise_density = -1.0; }, "-1"},
      {"accel.bias_instability", [](ImuErrorConfig& c) { c.accel.bias_instability = NAN; }, "nan"},
      {"gyro.flicker_tau_min_s", [](ImuErrorConfig& c) { c.gyro.flicker_tau_min_s = 0.05; }, "0.05"},
      {"accel.flicker_tau_max_s", [](ImuErrorConfig& c) { c.accel.flicker_tau_max_s = 0.5; }, "0.5"},
      {"gyro.scale_factor", [](ImuErrorConfig& c) { c.gyro.scale_factor = -1e-3; }, "-0.001"},
      {"gyro_g_sensitivity", [](ImuErrorConfig& c) { c.gyro_g_sensitivity = -2.0; }, "-2"},
  };
  for (const Case& k : cases) {
    ImuErrorConfig cfg;
    k.set(cfg);
    try {
      ImuErrorModel m(cfg, 0, 0, 0, k100Hz);
      ADD_FAILURE() << k.field << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), k.field);
      EXPECT_NE(std::string(e.what()).find(k.value), std::string::npos) << e.what();
    }
  }
}

TEST(GradePresets, AllFiveExistAndUnknownNamesAreRejected) {
  for (const char* name : {"navigation", "tactical_rlg", "tactical_mems", "industrial_mems", "consumer"}) {
    const GradePreset& p = grade_preset(name);
    EXPECT_EQ(p.name, name);
    EXPECT_GT(p.config.gyro.noise_density, 0.0);
    EXPECT_GT(p.config.accel.bias_instability, 0.0);
    EXPECT_NO_THROW(p.config.validate(kDt));
    for (const PresetTerm& t : p.terms) EXPECT_FALSE(t.source.empty()) << name << " " << t.key;
  }
  try {
    (void)grade_preset("tactical_memz", "sensors.radar_imu.grade");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "sensors.radar_imu.grade");
    EXPECT_NE(std::string(e.what()).find("tactical_memz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tactical_mems"), std::string::npos);  // lists the valid names
  }
}

TEST(GradePresets, BiasInstabilityIsTheDatasheetMinimumOver0664) {
  const GradePreset& p = grade_preset("tactical_rlg");
  const double B_dph = p.config.gyro.bias_instability / units::kDegPerHour_radps;
  EXPECT_NEAR(0.664 * B_dph, 1.0, 1e-12);  // HG1700: 1 deg/h in-run stability
}

}  // namespace
}  // namespace navmc::imu
