/// @file random_test.cpp
/// Tests of models/core/random.hpp: counter-based Philox4x64-10 streams, the open-interval
/// uniform map and the AS 241 normal quantile.
///
/// Statistical tests use fixed keys (seed 0x243f6a8885a308d3, the first fraction bits of π,
/// chosen before any test was run and never tuned) and bounds derived from the sampling
/// distribution of the statistic, stated next to each bound. With these keys the outcome is
/// deterministic; the bounds are set so that a correct generator would fail for roughly one
/// key in a thousand (χ², KS) or one in a million (5σ moment checks), while the defects they
/// guard against (shared or shifted counters, a wrong bit mapping, a wrong quantile
/// coefficient) move the statistic far beyond them.

#include "core/random.hpp"

#include <gtest/gtest.h>

#include <Random123/philox.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <vector>

namespace {

using navmc::normal_quantile;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;

constexpr std::uint64_t kPiSeed = 0x243f6a8885a308d3;  // π fraction bits: nothing up the sleeve
constexpr double kTwoPowMinus53 = 0x1.0p-53;

/// A statistical sample size: 10⁶ draws puts a sample correlation's standard error at 1e-3
/// and the uniform χ² expected bin count at 10⁴, while the whole suite still runs in well
/// under a second in a release build.
constexpr std::size_t kN = 1'000'000;

StreamKey pi_key(std::uint64_t run, StreamSource source, std::uint32_t instance = 0) {
  return StreamKey{kPiSeed, run, source, instance};
}

std::vector<std::uint64_t> draw_words(const StreamKey& key, std::size_t n) {
  RandomStream s(key);
  std::vector<std::uint64_t> out(n);
  for (auto& w : out) w = s.next_u64();
  return out;
}

std::vector<double> draw_normals(const StreamKey& key, std::size_t n) {
  RandomStream s(key);
  std::vector<double> out(n);
  for (auto& x : out) x = s.normal();
  return out;
}

double mean_of(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

/// Pearson sample correlation of x[i] and y[i + lag], i < n − lag.
double correlation(const std::vector<double>& x, const std::vector<double>& y,
                   std::size_t lag = 0) {
  const std::size_t n = std::min(x.size(), y.size()) - lag;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i + lag];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mx, dy = y[i + lag] - my;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  return sxy / std::sqrt(sxx * syy);
}

r123::Philox4x64::ctr_type philox(std::uint64_t c0, std::uint64_t c1, std::uint64_t c2,
                                  std::uint64_t c3, std::uint64_t k0, std::uint64_t k1) {
  const r123::Philox4x64::ctr_type c = {{c0, c1, c2, c3}};
  const r123::Philox4x64::key_type k = {{k0, k1}};
  return r123::Philox4x64()(c, k);
}

// ---------------------------------------------------------------------------------------
// Reproducibility

TEST(RandomStreamReproducibility, SameKeyGivesBitIdenticalSequences) {
  const StreamKey key = pi_key(42, StreamSource::gyro_noise, 1);
  RandomStream a(key), b(key);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64()) << "word " << i;
  for (int i = 0; i < 1000; ++i) {
    // Bit-identical, not merely close: EXPECT_EQ on doubles compares exactly.
    ASSERT_EQ(a.uniform(), b.uniform()) << "uniform " << i;
    ASSERT_EQ(a.normal(), b.normal()) << "normal " << i;
  }
}

TEST(RandomStreamReproducibility, CopiesContinueTheSameSequence) {
  const StreamKey key = pi_key(7, StreamSource::accel_noise);
  const std::vector<std::uint64_t> ref = draw_words(key, 64);
  // Copy mid-block (3 words into block 0), at a block boundary (after 8) and after a mix.
  for (std::size_t copy_at : {std::size_t{0}, std::size_t{3}, std::size_t{8}, std::size_t{13}}) {
    RandomStream original(key);
    for (std::size_t i = 0; i < copy_at; ++i) original.next_u64();
    RandomStream copy = original;  // NOLINT(performance-unnecessary-copy-initialization)
    EXPECT_EQ(copy.words_drawn(), copy_at);
    for (std::size_t i = copy_at; i < ref.size(); ++i) {
      ASSERT_EQ(copy.next_u64(), ref[i]) << "copy made after " << copy_at << ", word " << i;
      ASSERT_EQ(original.next_u64(), ref[i]) << "original after copy, word " << i;
    }
  }
  // Copy-assignment too.
  RandomStream a(key), b(pi_key(8, StreamSource::wind));
  a.next_u64();
  b = a;
  EXPECT_EQ(b.key().run, 7u);
  for (std::size_t i = 1; i < ref.size(); ++i) ASSERT_EQ(b.next_u64(), ref[i]);
}

TEST(RandomStreamReproducibility, EachKeyFieldChangesTheFirstWords) {
  const StreamKey base = pi_key(3, StreamSource::gyro_noise, 0);
  StreamKey seed = base, run = base, source = base, instance = base;
  seed.seed ^= 1;
  run.run += 1;
  source.source = StreamSource::accel_noise;
  instance.instance = 1;
  // High bits too: a layout that truncated a field (e.g. run to 32 bits) would miss these.
  StreamKey run_hi = base, instance_hi = base, source_hi = base;
  run_hi.run |= std::uint64_t{1} << 63;
  instance_hi.instance |= 0x8000'0000u;
  source_hi.source = static_cast<StreamSource>(0x8000'0002u);

  const std::vector<std::uint64_t> w0 = draw_words(base, 8);
  for (const StreamKey& k : {seed, run, source, instance, run_hi, instance_hi, source_hi}) {
    const std::vector<std::uint64_t> w = draw_words(k, 8);
    // Every one of the first 8 words differs; a chance equality has probability 2⁻⁶⁴ each.
    for (std::size_t i = 0; i < w.size(); ++i) EXPECT_NE(w[i], w0[i]) << "word " << i;
  }
}

// ---------------------------------------------------------------------------------------
// Known answers: the generator and the counter layout

TEST(Philox4x64KnownAnswer, Random123KatVectors) {
  // Random123 kat_vectors, "philox4x64 10" lines: counter[4], key[2] -> output[4].
  struct Kat {
    std::array<std::uint64_t, 4> ctr;
    std::array<std::uint64_t, 2> key;
    std::array<std::uint64_t, 4> out;
  };
  const Kat kats[] = {
      {{0, 0, 0, 0},
       {0, 0},
       {0x16554d9eca36314c, 0xdb20fe9d672d0fdc, 0xd7e772cee186176b, 0x7e68b68aec7ba23b}},
      {{~0ull, ~0ull, ~0ull, ~0ull},
       {~0ull, ~0ull},
       {0x87b092c3013fe90b, 0x438c3c67be8d0224, 0x9cc7d7c69cd777b6, 0xa09caebf594f0ba0}},
      {{0x243f6a8885a308d3, 0x13198a2e03707344, 0xa4093822299f31d0, 0x082efa98ec4e6c89},
       {0x452821e638d01377, 0xbe5466cf34e90c6c},
       {0xa528f45403e61d95, 0x38c72dbd566e9788, 0xa5a1610e72fd18b5, 0x57bd43b5e52b7fe6}},
  };
  for (const Kat& t : kats) {
    const auto out = philox(t.ctr[0], t.ctr[1], t.ctr[2], t.ctr[3], t.key[0], t.key[1]);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(out[i], t.out[i]) << "word " << i;
  }
}

TEST(Philox4x64KnownAnswer, AllZeroKeyStreamIsTheZeroKatVector) {
  // seed = run = 0, source = 0, instance = 0 makes key and block-0 counter all zero.
  RandomStream s(StreamKey{0, 0, static_cast<StreamSource>(0), 0});
  EXPECT_EQ(s.next_u64(), 0x16554d9eca36314cu);
  EXPECT_EQ(s.next_u64(), 0xdb20fe9d672d0fdcu);
  EXPECT_EQ(s.next_u64(), 0xd7e772cee186176bu);
  EXPECT_EQ(s.next_u64(), 0x7e68b68aec7ba23bu);
}

TEST(Philox4x64KnownAnswer, StreamCounterLayoutIsPinned) {
  // Key = (seed, run); counter = (block, source << 32 | instance, 0, 0). The literals below
  // were computed once with Random123's Philox4x64-10 for this key; they are what stored
  // campaign results rely on, so any change of layout, word order or generator breaks here.
  const StreamKey key = pi_key(17, StreamSource::gyro_noise, 1);
  const std::array<std::uint64_t, 8> golden = {
      0x958de6fbf30e5d55, 0x13ac582ebdbe041f, 0x77b3376d25049740, 0xb579e7017f358223,
      0xb545950d02254980, 0x7b64d5515efe7913, 0x5357c16a2a26db27, 0x88240a26989b73d3};
  const std::vector<std::uint64_t> w = draw_words(key, 8);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(w[i], golden[i]) << "word " << i;

  // The same words from r123::Philox4x64 called directly with the documented layout.
  const std::uint64_t c1 = (std::uint64_t{2} << 32) | 1u;  // gyro_noise = 2, instance 1
  for (std::uint64_t block = 0; block < 2; ++block) {
    const auto out = philox(block, c1, 0, 0, kPiSeed, 17);
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_EQ(w[block * 4 + i], out[i]) << "block " << block << " word " << i;
  }
  // Deep into the stream: word 4·b + i is word i of counter block b.
  RandomStream s(key);
  const std::uint64_t block = 1'000;
  for (std::uint64_t i = 0; i < block * 4; ++i) s.next_u64();
  const auto out = philox(block, c1, 0, 0, kPiSeed, 17);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(s.next_u64(), out[i]);
}

TEST(RandomStream, WordsDrawnCountsAcrossBlockBoundaries) {
  RandomStream s(pi_key(0, StreamSource::vibration));
  EXPECT_EQ(s.words_drawn(), 0u);
  for (std::uint64_t n = 1; n <= 13; ++n) {  // crosses blocks 0→1→2→3
    s.next_u64();
    EXPECT_EQ(s.words_drawn(), n);
  }
  s.uniform();  // one word
  EXPECT_EQ(s.words_drawn(), 14u);
  s.uniform();
  s.uniform();  // 16: ends block 3 exactly
  EXPECT_EQ(s.words_drawn(), 16u);
  const RandomStream copy = s;
  EXPECT_EQ(copy.words_drawn(), 16u);
  s.uniform();
  EXPECT_EQ(s.words_drawn(), 17u);
  // normal() takes at least one word each (the ziggurat may take more).
  for (int i = 0; i < 4000; ++i) s.normal();
  EXPECT_GE(s.words_drawn(), 4017u);
}

// ---------------------------------------------------------------------------------------
// Uniform map

/// The map documented in random.cpp: k = top 53 bits; j = k + 1 below 2⁵², k from 2⁵² on;
/// u = j·2⁻⁵³. Exact in double, open interval, symmetric under complementing the bits.
double reference_uniform(std::uint64_t word) {
  const std::uint64_t k = word >> 11;
  const std::uint64_t j = (k < (std::uint64_t{1} << 52)) ? k + 1 : k;
  return static_cast<double>(j) * kTwoPowMinus53;
}

TEST(RandomUniform, IsTheDocumentedFunctionOfEachWord) {
  // uniform() consumes one word and maps it as above; checked on 10⁵ words of a stream,
  // which cover both halves of the map (each word lands in either with probability 1/2).
  const StreamKey key = pi_key(0, StreamSource::dispersion_sampling);
  RandomStream words(key), uniforms(key);
  for (int i = 0; i < 100'000; ++i) {
    const std::uint64_t w = words.next_u64();
    ASSERT_EQ(uniforms.uniform(), reference_uniform(w)) << "word " << i << " = " << w;
  }
}

constexpr double kPinnedNormals[] = {-1.710955844808806, -2.2169757589841366, 1.2521640168101702, -0.41266808987660275};

TEST(RandomNormal, MostDrawsUseOneWordAndTheSequenceIsPinned) {
  // The ziggurat takes one 64-bit word per attempt and accepts ~98.8 % of first attempts
  // (256 layers): over 10⁵ normals the words drawn are within 1.03 per normal.
  const StreamKey key = pi_key(0, StreamSource::gyro_noise, 1);
  RandomStream n(key);
  double sum = 0.0;
  for (int i = 0; i < 100'000; ++i) sum += n.normal();
  const double words_per_normal = static_cast<double>(n.words_drawn()) / 100'000.0;
  std::cout << "[ figures  ] ziggurat words per normal " << words_per_normal << "\n";
  EXPECT_GE(words_per_normal, 1.0);
  EXPECT_LT(words_per_normal, 1.03);
  // A pinned prefix: any change of the method, the tables or the word layout breaks it
  // (values printed by this build with %.17g; recompute only on purpose).
  RandomStream p(key);
  for (int i = 0; i < 4; ++i) std::printf("[ pinned   ] normal %d = %.17g\n", i, p.normal());
  RandomStream q(key);
  for (double want : kPinnedNormals) EXPECT_EQ(q.normal(), want);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(RandomUniform, MapIsOpenExactAndSymmetricAtTheExtremes) {
  // The words a stream can produce at the ends of the range (2⁻⁵³ chance each per draw:
  // too rare to meet in a test, so the map is checked on them directly).
  EXPECT_EQ(reference_uniform(0), kTwoPowMinus53);                      // > 0
  EXPECT_EQ(reference_uniform(~std::uint64_t{0}), 1.0 - kTwoPowMinus53);  // < 1
  EXPECT_LT(reference_uniform(~std::uint64_t{0}), 1.0);
  // The naive (k + ½)·2⁻⁵³ rounds to exactly 1.0 for the top word: the bug this map avoids.
  EXPECT_EQ((static_cast<double>(~std::uint64_t{0} >> 11) + 0.5) * kTwoPowMinus53, 1.0);
  // Around one half: k = 2⁵² − 1 and k = 2⁵² both give exactly ½.
  EXPECT_EQ(reference_uniform(((std::uint64_t{1} << 52) - 1) << 11), 0.5);
  EXPECT_EQ(reference_uniform(std::uint64_t{1} << 63), 0.5);
  // Complementing the top 53 bits gives 1 − u exactly, hence Φ⁻¹ flips sign exactly.
  RandomStream s(pi_key(1, StreamSource::dispersion_sampling));
  for (int i = 0; i < 10'000; ++i) {
    const std::uint64_t w = s.next_u64();
    const double u = reference_uniform(w), v = reference_uniform(~w);
    ASSERT_EQ(u + v, 1.0) << w;
    ASSERT_EQ(normal_quantile(v), -normal_quantile(u)) << w;
  }
}

TEST(RandomUniform, ChiSquareOver100BinsAndMoments) {
  // GIVEN 10⁶ uniforms from one fixed stream
  RandomStream s(pi_key(0, StreamSource::dispersion_sampling, 0));
  constexpr std::size_t kBins = 100;
  std::array<std::size_t, kBins> count{};
  double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = 0.0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double u = s.uniform();
    ++count[std::min(kBins - 1, static_cast<std::size_t>(u * kBins))];
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  // THEN the bin counts follow χ²(99): two-sided 0.1 % bounds (expected count 10⁴ per bin,
  // far above the ~5 needed for the χ² approximation).
  const double expected = static_cast<double>(kN) / kBins;
  double chi2 = 0.0;
  for (std::size_t c : count) chi2 += (static_cast<double>(c) - expected) *
                                      (static_cast<double>(c) - expected) / expected;
  const boost::math::chi_squared dist(kBins - 1);
  const double chi2_lo = boost::math::quantile(dist, 0.001);  // ≈ 61.1
  const double chi2_hi = boost::math::quantile(dist, 0.999);  // ≈ 148.2
  std::cout << "[ figures  ] uniform chi2(99) = " << chi2 << "  (bounds " << chi2_lo << ", "
            << chi2_hi << ")\n";
  EXPECT_GT(chi2, chi2_lo) << "too uniform: the bins are suspiciously even";
  EXPECT_LT(chi2, chi2_hi);

  // AND every draw is strictly inside (0, 1)
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);

  // AND mean and variance agree with 1/2 and 1/12 to 5 standard errors:
  // SE(mean) = √(1/12 / N); SE(variance) = √((μ₄ − σ⁴)/N) with μ₄ = 1/80, σ⁴ = 1/144.
  const double n = static_cast<double>(kN);
  const double mean = sum / n;
  const double var = (sum2 - n * mean * mean) / (n - 1.0);
  const double se_mean = std::sqrt(1.0 / 12.0 / n);
  const double se_var = std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / n);
  EXPECT_NEAR(mean, 0.5, 5.0 * se_mean);
  EXPECT_NEAR(var, 1.0 / 12.0, 5.0 * se_var);
}

// ---------------------------------------------------------------------------------------
// Normal quantile (AS 241)

/// AS 241 PPND16 claims ~1e-16 relative accuracy; evaluating its degree-7 rationals in double
/// adds a few ulps and Boost's reference a few more, so 1e-14 (≈ 45 ulps) leaves margin for
/// rounding only: a mistyped coefficient digit or a wrong region split shows up as ≥ 1e-12.
constexpr double kQuantileRelTol = 1e-14;

TEST(NormalQuantile, MatchesBoostOverTheWholeRange) {
  std::vector<double> ps;
  // 60 log-spaced p over the deep tail [1e-300, 1e-16] (all in the r > 5 region) ...
  for (int i = 0; i < 60; ++i) ps.push_back(std::pow(10.0, -300.0 + 284.0 * i / 59.0));
  // ... and 50 over [1e-16, 0.4] (all three regions), each with its mirror 1 − p.
  for (int i = 0; i < 50; ++i) {
    const double p = std::pow(10.0, -16.0 + (16.0 + std::log10(0.4)) * i / 49.0);
    ps.push_back(p);
    ps.push_back(1.0 - p);
  }
  // 49 evenly spaced p in the central region and the inner tails.
  for (int i = 1; i < 50; ++i) ps.push_back(i / 50.0);
  // Region boundaries and their neighbours: |q| = 0.425 and r = 5 (min(p, 1 − p) = e⁻²⁵).
  for (double b : {0.075, 0.925, 0.5 - 0.425, 0.5 + 0.425, std::exp(-25.0), 1.0 - std::exp(-25.0)}) {
    ps.push_back(b);
    ps.push_back(std::nextafter(b, 0.0));
    ps.push_back(std::nextafter(b, 1.0));
  }
  // Extremes: the smallest normal double and the largest double below 1 (1 − 2⁻⁵³, what
  // 1 − 1e-16 rounds to).
  ps.push_back(std::numeric_limits<double>::min());
  ps.push_back(std::nextafter(1.0, 0.0));

  const boost::math::normal phi;
  double max_rel = 0.0, p_at_max = 0.0;
  for (double p : ps) {
    const double ref = boost::math::quantile(phi, p);
    const double x = normal_quantile(p);
    if (ref == 0.0) {  // p = ½: no relative error to speak of, the answer is exactly 0
      EXPECT_EQ(x, 0.0);
      continue;
    }
    const double rel = std::fabs(x - ref) / std::fabs(ref);
    EXPECT_LT(rel, kQuantileRelTol) << "p = " << p << ": " << x << " vs Boost " << ref;
    if (rel > max_rel) {
      max_rel = rel;
      p_at_max = p;
    }
  }
  std::cout << "[ figures  ] normal_quantile vs Boost: " << ps.size()
            << " points, max relative error " << max_rel << " at p = " << p_at_max << "\n";
  RecordProperty("max_relative_error", std::to_string(max_rel));
  EXPECT_GE(ps.size(), 200u);
}

TEST(NormalQuantile, IsExactlyAntisymmetric) {
  // Φ⁻¹(1 − p) = −Φ⁻¹(p) bit for bit when 1 − p is exact, i.e. for p on the 2⁻⁵³ grid where
  // every uniform() lies: 200 log-spaced grid points from 2⁻⁵³ to ½, across all three regions.
  for (int i = 0; i < 200; ++i) {
    const double e = -53.0 + 52.0 * i / 199.0;  // log₂ p from −53 to −1
    const double p = std::ldexp(std::floor(std::ldexp(std::exp2(e), 53)), -53);
    ASSERT_EQ(1.0 - (1.0 - p), p) << "1 − p not exact for p = " << p;
    EXPECT_EQ(normal_quantile(1.0 - p), -normal_quantile(p)) << "p = " << p;
  }
  EXPECT_EQ(normal_quantile(0.5), 0.0);
}

TEST(NormalQuantile, OutsideTheOpenIntervalGivesLimitsOrNaN) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(normal_quantile(0.0), -kInf);
  EXPECT_EQ(normal_quantile(1.0), kInf);
  EXPECT_TRUE(std::isnan(normal_quantile(-0.1)));
  EXPECT_TRUE(std::isnan(normal_quantile(1.5)));
  EXPECT_TRUE(std::isnan(normal_quantile(std::numeric_limits<double>::quiet_NaN())));
}

// ---------------------------------------------------------------------------------------
// Normal variates

TEST(RandomNormal, MomentsTailMassAndKolmogorovSmirnov) {
  // GIVEN 10⁶ normals from one fixed stream
  std::vector<double> x = draw_normals(pi_key(0, StreamSource::gyro_noise, 0), kN);
  const double n = static_cast<double>(kN);

  // THEN mean, variance, skewness and excess kurtosis are within 5 standard errors of
  // 0, 1, 0, 0. Large-sample SEs for normal data: √(1/N), √(2/N), √(6/N), √(24/N).
  const double mean = mean_of(x);
  double m2 = 0.0, m3 = 0.0, m4 = 0.0;
  std::size_t beyond_3sigma = 0;
  for (double v : x) {
    const double d = v - mean, d2 = d * d;
    m2 += d2;
    m3 += d2 * d;
    m4 += d2 * d2;
    if (std::fabs(v) > 3.0) ++beyond_3sigma;
  }
  m2 /= n;
  m3 /= n;
  m4 /= n;
  const double var = m2 * n / (n - 1.0);
  const double skew = m3 / std::pow(m2, 1.5);
  const double exkurt = m4 / (m2 * m2) - 3.0;
  std::cout << "[ figures  ] normal mean " << mean << ", var " << var << ", skew " << skew
            << ", excess kurtosis " << exkurt << "\n";
  EXPECT_NEAR(mean, 0.0, 5.0 * std::sqrt(1.0 / n));
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(skew, 0.0, 5.0 * std::sqrt(6.0 / n));
  EXPECT_NEAR(exkurt, 0.0, 5.0 * std::sqrt(24.0 / n));

  // AND the mass beyond ±3 (where KS is insensitive) is binomial(N, 2Φ(−3)) to 5σ.
  const boost::math::normal phi;
  const double p3 = 2.0 * boost::math::cdf(phi, -3.0);  // 0.0026998
  EXPECT_NEAR(static_cast<double>(beyond_3sigma), n * p3, 5.0 * std::sqrt(n * p3 * (1.0 - p3)));

  // AND the Kolmogorov–Smirnov distance to Φ is below the asymptotic α = 0.001 critical
  // value K/√N, K = √(−½ ln(α/2)) ≈ 1.9495 (finite-N corrections are O(1/√N) smaller).
  std::sort(x.begin(), x.end());
  double d_ks = 0.0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double f = boost::math::cdf(phi, x[i]);
    d_ks = std::max({d_ks, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
  }
  const double d_crit = std::sqrt(-0.5 * std::log(0.001 / 2.0)) / std::sqrt(n);
  std::cout << "[ figures  ] normal KS D = " << d_ks << " (sqrt(N)·D = " << d_ks * std::sqrt(n)
            << ", critical " << d_crit << ")\n";
  EXPECT_LT(d_ks, d_crit);
}

// ---------------------------------------------------------------------------------------
// Independence

/// Under independence a sample correlation of N pairs has standard error 1/√N = 1e-3 for
/// N = 10⁶, so |ρ| < 0.01 is a 10σ bound (the acceptance criterion of the issue): it does not
/// fail by chance, and catches streams that share or reuse counter blocks (ρ ≈ 1).
constexpr double kMaxAbsCorrelation = 0.01;

TEST(RandomIndependence, StreamsDifferingInOneKeyFieldAreUncorrelated) {
  const StreamKey base = pi_key(0, StreamSource::gyro_noise, 0);
  StreamKey other_source = base, other_instance = base, other_run = base, other_seed = base;
  other_source.source = StreamSource::accel_noise;
  other_instance.instance = 1;
  other_run.run = 1;
  other_seed.seed = kPiSeed + 1;

  const std::vector<double> x = draw_normals(base, kN);
  struct Case {
    const char* name;
    StreamKey key;
  };
  for (const Case& c : {Case{"source gyro_noise vs accel_noise", other_source},
                        Case{"instance 0 vs 1", other_instance}, Case{"run 0 vs 1", other_run},
                        Case{"seed vs seed + 1", other_seed}}) {
    const double rho = correlation(x, draw_normals(c.key, kN));
    std::cout << "[ figures  ] correlation, " << c.name << ": " << rho << "\n";
    EXPECT_LT(std::fabs(rho), kMaxAbsCorrelation) << c.name;
  }
  const double rho1 = correlation(x, x, 1);
  std::cout << "[ figures  ] lag-1 autocorrelation: " << rho1 << "\n";
  EXPECT_LT(std::fabs(rho1), kMaxAbsCorrelation);
}

}  // namespace
