/// @file dispersion_test.cpp
/// Tests of engine/dispersion.hpp: the inverse CDF of every dispersion kind, the Monte
/// Carlo / Latin hypercube / grid samplers, and validation messages.
///
/// Closed forms come from Boost.Math. Statistical checks use fixed seeds (kPiSeed, the
/// first fraction bits of π, chosen before any test ran and never tuned) and 5-standard-error
/// bounds: a correct sampler fails one of them for about one seed in 10⁶ (two-sided normal
/// tail at 5σ ≈ 5.7e-7), while a wrong stream, a wrong quantile or unnormalized weights move
/// the statistic by tens of standard errors.

#include "engine/dispersion.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/random.hpp"
#include "test_support.hpp"

namespace {

using namespace navmc::engine;
using navmc::ConfigError;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;
using navmc::test::expect_config_error;

constexpr std::uint64_t kPiSeed = 0x243f6a8885a308d3;  // π fraction bits: nothing up the sleeve

/// Relative tolerance against Boost for quantiles: AS 241 and erfc are accurate to a few
/// ulp; 1e-13 leaves room for the scaling by σ and μ but not for a lost tail (the naive
/// Φ⁻¹(Φ(a) + u (Φ(b) − Φ(a))) on [4σ, 6σ] is off by ~1e-8 relative).
constexpr double kQuantileRelTol = 1e-13;

boost::math::normal_distribution<double> std_normal;

Dispersion scalar(std::string target, Distribution dist) {
  Dispersion d;
  d.target = std::move(target);
  d.dist = std::move(dist);
  return d;
}

/// A campaign-like set: scalar normal, weighted choice, per-axis vector normal,
/// broadcast vector uniform, lognormal, epoch range.
std::vector<Dispersion> mixed_dispersions() {
  std::vector<Dispersion> ds;
  ds.push_back(scalar("scenario.wind.speed_mps", Normal{3.0, 0.5}));
  ds.push_back(scalar("sensors.radar_imu.grade",
                      Choice{{"tactical_mems", "tactical_rlg", "navigation"}, {0.5, 0.3, 0.2}}));
  ds.push_back(Dispersion::normal_vector("truth.sensors.radar_imu.lever_arm_m", {6.2, 0.0, 0.4},
                                         {0.01, 0.01, 0.01}));
  Dispersion broadcast = scalar("scenario.wind.gust_scale", Uniform{0.5, 1.5});
  broadcast.components = 3;
  broadcast.per_axis = false;
  ds.push_back(broadcast);
  ds.push_back(scalar("sensors.radar_imu.scale_factor", LogNormal{0.0, 0.25}));
  ds.push_back(scalar("sensors.gnss.epoch",
                      UniformTime{1'593'043'200'000'000'000, 1'593'129'600'000'000'000}));
  return ds;
}

// ---- quantiles -----------------------------------------------------------------------

TEST(DispersionQuantile, UniformIsLinear) {
  const Uniform d{2.0, 5.0};
  EXPECT_DOUBLE_EQ(d.quantile(0.25), 2.75);
  EXPECT_DOUBLE_EQ(d.quantile(0.5), 3.5);
}

TEST(DispersionQuantile, NormalMatchesBoost) {
  const Normal d{1.0, 2.0};
  for (double u : {1e-12, 0.025, 0.5, 0.9, 1.0 - 1e-9}) {
    const double expected = 1.0 + 2.0 * boost::math::quantile(std_normal, u);
    EXPECT_NEAR(d.quantile(u), expected, kQuantileRelTol * std::abs(expected) + 1e-15) << u;
  }
  EXPECT_EQ((Normal{4.0, 0.0}.quantile(0.3)), 4.0);  // σ = 0 is a constant
}

TEST(DispersionQuantile, TruncatedNormalFarUpperTail) {
  // [4σ, 6σ] and [10σ, 12σ]: Φ(a) rounds to 1 − 3e-5 and to exactly 1, so only the
  // complementary (upper-tail) computation can be right here.
  for (auto [a, b] : {std::pair{4.0, 6.0}, std::pair{10.0, 12.0}}) {
    const double qa = boost::math::cdf(boost::math::complement(std_normal, a));
    const double qb = boost::math::cdf(boost::math::complement(std_normal, b));
    for (double u : {1e-6, 0.001, 0.5, 0.999}) {
      const double expected =
          boost::math::quantile(boost::math::complement(std_normal, qa - u * (qa - qb)));
      // Shifted and scaled: mean 10, σ 2 puts the same standard interval at [10 + 2a, 10 + 2b].
      const TruncatedNormal d{10.0, 2.0, 10.0 + 2.0 * a, 10.0 + 2.0 * b};
      EXPECT_NEAR(d.quantile(u), 10.0 + 2.0 * expected, kQuantileRelTol * (10.0 + 2.0 * b))
          << a << " " << u;
      const TruncatedNormal s{0.0, 1.0, a, b};
      EXPECT_NEAR(s.quantile(u), expected, kQuantileRelTol * expected) << a << " " << u;
      EXPECT_GE(s.quantile(u), a);
      EXPECT_LE(s.quantile(u), b);
      // The mirrored lower-tail interval [−b, −a] by symmetry.
      const TruncatedNormal m{0.0, 1.0, -b, -a};
      EXPECT_NEAR(m.quantile(1.0 - u), -expected, kQuantileRelTol * expected) << a << " " << u;
    }
  }
}

TEST(DispersionQuantile, TruncatedNormalOneSidedIsHalfNormal) {
  // N(0,1) on [0, ∞): median Φ⁻¹(0.75).
  const TruncatedNormal d{0.0, 1.0, 0.0, std::numeric_limits<double>::infinity()};
  EXPECT_NEAR(d.quantile(0.5), boost::math::quantile(std_normal, 0.75), 1e-14);
  // Straddling the mean: symmetric interval, median is the mean.
  EXPECT_NEAR((TruncatedNormal{5.0, 1.0, 3.0, 7.0}.quantile(0.5)), 5.0, 1e-14);
}

TEST(DispersionQuantile, LogNormalIsExpOfUnderlyingNormal) {
  const LogNormal d{0.5, 0.3};
  const boost::math::lognormal_distribution<double> ref(0.5, 0.3);
  for (double u : {1e-9, 0.1, 0.5, 0.95}) {
    const double expected = boost::math::quantile(ref, u);
    EXPECT_NEAR(d.quantile(u), expected, kQuantileRelTol * expected) << u;
  }
  EXPECT_NEAR(d.quantile(0.5), std::exp(0.5), 1e-15);  // median exp(mu)
}

TEST(DispersionQuantile, ChoiceBoundariesFollowNormalizedWeights) {
  // Weights 1:2:1 → cumulative 0.25, 0.75, 1 (exact in binary).
  const Choice c{{"a", "b", "c"}, {1.0, 2.0, 1.0}};
  EXPECT_EQ(c.quantile(std::nextafter(0.25, 0.0)), 0u);
  EXPECT_EQ(c.quantile(0.25), 1u);
  EXPECT_EQ(c.quantile(std::nextafter(0.75, 0.0)), 1u);
  EXPECT_EQ(c.quantile(0.75), 2u);
  EXPECT_EQ(c.quantile(std::nextafter(1.0, 0.0)), 2u);
  // A zero-weight option is never chosen, even at its (empty) interval.
  const Choice z{{"a", "never", "c"}, {1.0, 0.0, 1.0}};
  EXPECT_EQ(z.quantile(std::nextafter(0.5, 0.0)), 0u);
  EXPECT_EQ(z.quantile(0.5), 2u);
  const Choice last_zero{{"a", "never"}, {1.0, 0.0}};
  EXPECT_EQ(last_zero.quantile(std::nextafter(1.0, 0.0)), 0u);
}

TEST(DispersionQuantile, UniformTimeIsIntegerAndInRange) {
  constexpr std::int64_t kT0 = 1'593'043'200'000'000'000;  // 2020-06-25T00:00:00Z [ns]
  constexpr std::int64_t kDay = 86'400'000'000'000;
  const UniformTime d{kT0, kT0 + kDay};
  EXPECT_EQ(d.quantile(0.5), kT0 + kDay / 2);
  EXPECT_EQ(d.quantile(0.25), kT0 + kDay / 4);
  EXPECT_GE(d.quantile(std::numeric_limits<double>::denorm_min()), kT0);
  EXPECT_LT(d.quantile(std::nextafter(1.0, 0.0)), kT0 + kDay);
  // A 3 ns range: floor(u·3) picks 5, 6 or 7, never 8.
  const UniformTime s{5, 8};
  EXPECT_EQ(s.quantile(0.3), 5);
  EXPECT_EQ(s.quantile(0.34), 6);
  EXPECT_EQ(s.quantile(std::nextafter(1.0, 0.0)), 7);
}

TEST(DispersionQuantile, GridValuesAreDiscreteUniform) {
  const GridValues g{{1.0, 2.0, 3.0}};
  EXPECT_EQ(g.quantile(0.3), 1.0);
  EXPECT_EQ(g.quantile(0.5), 2.0);
  EXPECT_EQ(g.quantile(std::nextafter(1.0, 0.0)), 3.0);
}

TEST(DispersionQuantile, DistributionRejectsProbabilityOutsideOpenInterval) {
  const Distribution d = Normal{0.0, 1.0};
  expect_config_error([&] { d.quantile(0.0); });
  expect_config_error([&] { d.quantile(1.0); });
  EXPECT_DOUBLE_EQ(Distribution(Choice{{"a", "b"}, {1.0, 1.0}}).quantile(0.75), 1.0);
}

// ---- Monte Carlo -----------------------------------------------------------------------

void expect_same(const std::vector<SampledValue>& a, const std::vector<SampledValue>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].target, b[i].target);
    EXPECT_EQ(a[i].values, b[i].values) << a[i].target;  // bit-identical doubles
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].time_ns, b[i].time_ns);
  }
}

TEST(MonteCarlo, RunDependsOnlyOnSeedRunAndDispersion) {
  const auto ds = mixed_dispersions();
  const DispersionSampler batch(ds, SamplingMethod::monte_carlo, kPiSeed, 100);
  for (std::uint64_t r : {0u, 37u, 99u}) {
    const auto in_batch = batch.sample(r);
    expect_same(in_batch, sample_run(ds, SamplingMethod::monte_carlo, kPiSeed, r, 100));
    expect_same(in_batch, sample_run(ds, SamplingMethod::monte_carlo, kPiSeed, r, 100'000));
  }
  // A different seed gives a different sample.
  EXPECT_NE(batch.sample(37)[0].values,
            sample_run(ds, SamplingMethod::monte_carlo, kPiSeed + 1, 37, 100)[0].values);
}

TEST(MonteCarlo, UniformsComeFromTheDocumentedStream) {
  const auto ds = mixed_dispersions();
  const DispersionSampler s(ds, SamplingMethod::monte_carlo, kPiSeed, 50);
  const auto u = s.unit_samples(17);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    RandomStream ref(StreamKey{kPiSeed, 17, StreamSource::dispersion_sampling,
                               static_cast<std::uint32_t>(i)});
    ASSERT_EQ(u[i].size(), static_cast<std::size_t>(ds[i].dimensions()));
    for (double ui : u[i]) EXPECT_EQ(ui, ref.uniform()) << i;
  }
}

TEST(MonteCarlo, VectorSemanticsPerAxisAndBroadcast) {
  const auto v = sample_run(mixed_dispersions(), SamplingMethod::monte_carlo, kPiSeed, 3, 10);
  const auto& lever = v[2].values;  // per-axis Normal{6.2,0.01}, {0,0.01}, {0.4,0.01}
  ASSERT_EQ(lever.size(), 3u);
  EXPECT_NEAR(lever[0], 6.2, 0.06);  // 6σ: per-component means are applied
  EXPECT_NEAR(lever[1], 0.0, 0.06);
  EXPECT_NEAR(lever[2], 0.4, 0.06);
  EXPECT_NE(lever[0] - 6.2, lever[1]);  // independent draws
  const auto& gust = v[3].values;  // broadcast: one draw for all components
  ASSERT_EQ(gust.size(), 3u);
  EXPECT_EQ(gust[0], gust[1]);
  EXPECT_EQ(gust[0], gust[2]);
  EXPECT_FALSE(v[1].label.empty());
  EXPECT_EQ(v[5].values[0], static_cast<double>(v[5].time_ns));
}

TEST(MonteCarlo, MomentsAndCategoryFrequenciesWithinFiveStandardErrors) {
  constexpr std::uint64_t kRuns = 10'000;
  const auto ds = mixed_dispersions();
  const DispersionSampler s(ds, SamplingMethod::monte_carlo, kPiSeed, kRuns);
  double sum = 0.0, sum2 = 0.0;
  std::map<std::string, double> counts;
  for (std::uint64_t r = 0; r < kRuns; ++r) {
    const auto v = s.sample(r);
    sum += v[0].values[0];
    sum2 += v[0].values[0] * v[0].values[0];
    counts[v[1].label] += 1.0;
  }
  const double n = static_cast<double>(kRuns);
  const double mean = sum / n;
  const double var = (sum2 - n * mean * mean) / (n - 1.0);
  // Normal{3, 0.5}: SE(mean) = σ/√N = 0.005; SE(s²) = σ² √(2/(N−1)) ≈ 3.5e-3.
  EXPECT_NEAR(mean, 3.0, 5.0 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(var, 0.25, 5.0 * 0.25 * std::sqrt(2.0 / (n - 1.0)));
  // Choice 0.5 / 0.3 / 0.2: counts are binomial, SE = √(N p (1 − p)).
  const std::map<std::string, double> p{{"tactical_mems", 0.5}, {"tactical_rlg", 0.3},
                                        {"navigation", 0.2}};
  for (const auto& [name, pk] : p) {
    EXPECT_NEAR(counts[name], n * pk, 5.0 * std::sqrt(n * pk * (1.0 - pk))) << name;
  }
}

// ---- Latin hypercube -------------------------------------------------------------------

TEST(LatinHypercube, EachDimensionHasOneSamplePerStratum) {
  constexpr std::uint64_t kRuns = 1000;
  const auto ds = mixed_dispersions();
  const DispersionSampler s(ds, SamplingMethod::latin_hypercube, kPiSeed, kRuns);
  // counts[i][c][k] = samples of dispersion i, dimension c, in stratum [k/R, (k+1)/R).
  std::vector<std::vector<std::vector<int>>> counts(ds.size());
  for (std::size_t i = 0; i < ds.size(); ++i) {
    counts[i].assign(static_cast<std::size_t>(ds[i].dimensions()), std::vector<int>(kRuns, 0));
  }
  for (std::uint64_t r = 0; r < kRuns; ++r) {
    const auto u = s.unit_samples(r);
    for (std::size_t i = 0; i < ds.size(); ++i) {
      for (std::size_t c = 0; c < u[i].size(); ++c) {
        ASSERT_GT(u[i][c], 0.0);
        ASSERT_LT(u[i][c], 1.0);
        const auto k = static_cast<std::size_t>(std::floor(u[i][c] * kRuns));
        ASSERT_LT(k, kRuns);
        // Exact stratum membership, not only floor(): k/R ≤ u < (k+1)/R.
        EXPECT_GE(u[i][c], static_cast<double>(k) / kRuns);
        EXPECT_LT(u[i][c], static_cast<double>(k + 1) / kRuns);
        ++counts[i][c][k];
      }
    }
  }
  for (std::size_t i = 0; i < ds.size(); ++i) {
    for (std::size_t c = 0; c < counts[i].size(); ++c) {
      for (std::uint64_t k = 0; k < kRuns; ++k) {
        ASSERT_EQ(counts[i][c][k], 1) << "dispersion " << i << " dim " << c << " stratum " << k;
      }
    }
  }
}

TEST(LatinHypercube, StratifiesTheValuesThroughTheQuantile) {
  // Uniform{0,1} maps u to itself, so the values are stratified too; with R = 4 runs each
  // quarter of [0, 1] holds exactly one value.
  const std::vector<Dispersion> ds{scalar("x", Uniform{0.0, 1.0})};
  std::vector<int> quarter(4, 0);
  for (std::uint64_t r = 0; r < 4; ++r) {
    const double x = sample_run(ds, SamplingMethod::latin_hypercube, kPiSeed, r, 4)[0].values[0];
    ++quarter[static_cast<std::size_t>(std::floor(x * 4.0))];
  }
  EXPECT_EQ(quarter, (std::vector<int>{1, 1, 1, 1}));
}

TEST(LatinHypercube, ReproducibleAndJitterIsTheRunsOwnDraw) {
  constexpr std::uint64_t kRuns = 64;
  const auto ds = mixed_dispersions();
  const DispersionSampler a(ds, SamplingMethod::latin_hypercube, kPiSeed, kRuns);
  const DispersionSampler b(ds, SamplingMethod::latin_hypercube, kPiSeed, kRuns);
  const DispersionSampler mc(ds, SamplingMethod::monte_carlo, kPiSeed, kRuns);
  const DispersionSampler other(ds, SamplingMethod::latin_hypercube, kPiSeed + 1, kRuns);
  int moved = 0;
  for (std::uint64_t r = 0; r < kRuns; ++r) {
    expect_same(a.sample(r), b.sample(r));
    expect_same(a.sample(r), sample_run(ds, SamplingMethod::latin_hypercube, kPiSeed, r, kRuns));
    const auto ul = a.unit_samples(r);
    const auto um = mc.unit_samples(r);
    // u = (perm[r] + j)/R with j the Monte Carlo uniform of the same run and stream;
    // recovering j costs up to ~R ulp of u.
    const double lhs = ul[0][0] * kRuns;
    EXPECT_NEAR(lhs - std::floor(lhs), um[0][0], 64.0 * kRuns * 0x1.0p-53);
    if (other.unit_samples(r)[0][0] != ul[0][0]) ++moved;
  }
  EXPECT_GT(moved, 0);  // another seed, another permutation
}

// ---- grid --------------------------------------------------------------------------------

TEST(Grid, EnumeratesEveryCombinationRepeatsTimesFirstDispersionFastest) {
  const std::vector<Dispersion> ds{
      scalar("filters.radar.tuning", Choice{{"a", "b", "c"}, {1.0, 1.0, 1.0}}),
      scalar("filters.radar.covariance_rate_hz", GridValues{{10.0, 20.0}})};
  constexpr int kRepeats = 3;
  constexpr std::uint64_t kRuns = 3 * 2 * kRepeats;
  const DispersionSampler s(ds, SamplingMethod::grid, kPiSeed, kRuns, kRepeats);
  EXPECT_EQ(s.grid_combinations(), 6u);
  std::map<std::pair<std::string, double>, int> seen;
  for (std::uint64_t r = 0; r < kRuns; ++r) {
    const auto v = s.sample(r);
    ++seen[{v[0].label, v[1].values[0]}];
  }
  ASSERT_EQ(seen.size(), 6u);
  for (const auto& [combo, n] : seen) EXPECT_EQ(n, kRepeats) << combo.first << " " << combo.second;
  // Runs 0–2 repeat combination 0; combination 1 advances the first dispersion.
  EXPECT_EQ(s.sample(2)[0].label, "a");
  EXPECT_EQ(s.sample(3)[0].label, "b");
  EXPECT_EQ(s.sample(3)[1].values[0], 10.0);
  EXPECT_EQ(s.sample(9)[0].label, "a");
  EXPECT_EQ(s.sample(9)[1].values[0], 20.0);
}

TEST(Grid, WrongRunCountNamesRuns) {
  const std::vector<Dispersion> ds{scalar("x", GridValues{{1.0, 2.0}}),
                                   scalar("y", Choice{{"p", "q", "r"}, {1.0, 1.0, 1.0}})};
  const auto e = expect_config_error([&] { DispersionSampler(ds, SamplingMethod::grid, 1, 7, 1); });
  EXPECT_EQ(e.field(), "runs");
  EXPECT_EQ(e.value(), "7");
  EXPECT_NE(e.rule().find("6 combinations"), std::string::npos) << e.what();
  expect_config_error([&] { DispersionSampler(ds, SamplingMethod::grid, 1, 6, 2); });
  EXPECT_NO_THROW(DispersionSampler(ds, SamplingMethod::grid, 1, 12, 2));
}

TEST(Grid, RejectsContinuousDistributions) {
  const std::vector<Dispersion> ds{scalar("scenario.wind.speed_mps", Uniform{0.0, 15.0})};
  const auto e = expect_config_error([&] { DispersionSampler(ds, SamplingMethod::grid, 1, 1); });
  EXPECT_EQ(e.field(), "dispersions.\"scenario.wind.speed_mps\"");
  EXPECT_EQ(e.value(), "uniform");
}

// ---- validation ----------------------------------------------------------------------------

TEST(DispersionValidate, BadParametersNameFieldAndValue) {
  struct Case {
    Dispersion d;
    std::string field;
    std::string value;
  };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Case> cases{
      {scalar("sensors.radar_imu.grade", Choice{{"tactical_mems", "tactical_rlg"}, {0.7, -0.3}}),
       "dispersions.\"sensors.radar_imu.grade\".weights[1]", navmc::to_error_string(-0.3)},
      {scalar("g", Choice{{"a", "b"}, {0.0, 0.0}}), "dispersions.\"g\".weights", "0"},
      {scalar("g", Choice{{"a", "b"}, {1.0}}), "dispersions.\"g\".weights", "1"},
      {scalar("g", Choice{{}, {}}), "dispersions.\"g\".choice", "[]"},
      {scalar("w", Normal{1.0, -2.0}), "dispersions.\"w\".normal.sigma", "-2"},
      {scalar("w", Normal{std::nan(""), 1.0}), "dispersions.\"w\".normal.mean", "nan"},
      {scalar("w", Uniform{15.0, 0.0}), "dispersions.\"w\".uniform[1]", "0"},
      {scalar("w", Uniform{0.0, inf}), "dispersions.\"w\".uniform[1]", "inf"},
      {scalar("w", LogNormal{0.0, -0.5}), "dispersions.\"w\".lognormal.sigma", "-0.5"},
      {scalar("w", TruncatedNormal{0.0, 1.0, 2.0, 1.0}), "dispersions.\"w\".truncated_normal.hi",
       "1"},
      // [40σ, 41σ]: Q(40) ≈ 4e-350 underflows, no mass to sample from.
      {scalar("w", TruncatedNormal{0.0, 1.0, 40.0, 41.0}), "dispersions.\"w\".truncated_normal",
       "[40, 41]"},
      {scalar("e", UniformTime{10, 10}), "dispersions.\"e\".uniform_time[1]", "10"},
      {scalar("k", GridValues{{}}), "dispersions.\"k\".grid", "[]"},
      {Dispersion::normal_vector("lever", {1.0, 2.0, 3.0}, {0.1, -0.2, 0.3}),
       "dispersions.\"lever\".normal.sigma[1]", "-0.20000000000000001"},
  };
  Dispersion vec_choice = scalar("c", Choice{{"a"}, {1.0}});
  vec_choice.components = 3;
  cases.push_back({vec_choice, "dispersions.\"c\".components", "3"});
  for (const auto& c : cases) {
    const auto e = expect_config_error([&] { c.d.validate(); });
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_EQ(e.value(), c.value) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.value), std::string::npos);
    // The sampler validates too.
    expect_config_error([&] { DispersionSampler({c.d}, SamplingMethod::monte_carlo, 1, 1); });
  }
}

TEST(DispersionValidate, GoodDispersionsPassAndRunIndexIsChecked) {
  for (const auto& d : mixed_dispersions()) EXPECT_NO_THROW(d.validate()) << d.target;
  const DispersionSampler s(mixed_dispersions(), SamplingMethod::monte_carlo, 1, 5);
  EXPECT_EQ(expect_config_error([&] { s.sample(5); }).field(), "run");
  EXPECT_EQ(expect_config_error([&] { DispersionSampler({}, SamplingMethod::monte_carlo, 1, 0); })
                .field(),
            "runs");
}

}  // namespace
