/// @file exact_sum_test.cpp
/// Tests of analysis/exact_sum.hpp (the exact 384-bit fixed-point sum) and of the merge of
/// the campaign accumulators built on it (analysis/consistency.hpp).
///
/// The reference is Boost.Multiprecision's cpp_int: t(x) = trunc(x · 2¹⁹²) is computed from
/// std::frexp (not from the IEEE bit fields ExactSum decodes), summed exactly, and rounded
/// with cpp_int arithmetic only. Random data come from navmc::RandomStream, seed 384 (the
/// accumulator's width), chosen before any test was run and never changed; each test has its
/// own stream instance. There are no statistical bounds here: every comparison is exact.

#include "analysis/exact_sum.hpp"

#include <gtest/gtest.h>

#include <boost/multiprecision/cpp_int.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <vector>

#include "analysis/consistency.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "test_support.hpp"

namespace {

using boost::multiprecision::cpp_int;
using navmc::ConfigError;
using navmc::RandomStream;
using navmc::StreamKey;
using navmc::StreamSource;
using navmc::test::expect_config_error;
using namespace navmc::analysis;

constexpr std::uint64_t kSeed = 384;
constexpr int kFrac = ExactSum::kFractionBits;  // 192
constexpr double kInf = std::numeric_limits<double>::infinity();
using Words = std::array<std::uint64_t, ExactSum::kValueWords>;

RandomStream stream(std::uint32_t instance) {
  return RandomStream(StreamKey{kSeed, 0, StreamSource::filter_init, instance});
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

/// Finite x as m · 2^q with m a non-negative integer < 2⁵³ (from frexp: subnormals included).
void decompose(double x, cpp_int& m, int& q) {
  int e = 0;
  const double f = std::frexp(std::abs(x), &e);  // |x| = f · 2^e, f ∈ [0.5, 1)
  m = cpp_int(static_cast<std::uint64_t>(std::ldexp(f, 53)));  // exact: ≤ 53 significant bits
  q = e - 53;
}

/// t(x) = trunc(x · 2¹⁹²): the magnitude truncated toward zero, then the sign.
cpp_int truncated(double x) {
  if (x == 0.0) return 0;
  cpp_int m;
  int q = 0;
  decompose(x, m, q);
  const int shift = q + kFrac;
  cpp_int t = shift >= 0 ? cpp_int(m << shift) : cpp_int(m >> -shift);
  return x < 0.0 ? cpp_int(-t) : t;
}

/// x · 2^k as an integer; fails the test if it is not one.
cpp_int scaled(double x, int k) {
  if (x == 0.0) return 0;
  cpp_int m;
  int q = 0;
  decompose(x, m, q);
  const int shift = q + k;
  cpp_int v;
  if (shift >= 0) {
    v = m << shift;
  } else {
    v = m >> -shift;
    EXPECT_EQ(cpp_int(v << -shift), m) << x << " · 2^" << k << " is not an integer";
  }
  return x < 0.0 ? cpp_int(-v) : v;
}

/// The 384-bit two's-complement words of an integer (w₀ first).
Words words_of(const cpp_int& s) {
  const cpp_int u = s < 0 ? cpp_int(s + (cpp_int(1) << 384)) : s;
  const cpp_int mask = (cpp_int(1) << 64) - 1;
  Words w{};
  for (std::size_t j = 0; j < w.size(); ++j) w[j] = static_cast<std::uint64_t>(cpp_int((u >> (64 * j)) & mask));
  return w;
}

/// The double nearest S · 2⁻¹⁹², ties to even, by cpp_int arithmetic (an implementation
/// independent of ExactSum::value(): msb, a shift, a comparison of the remainder with half).
double round_to_double(const cpp_int& S) {
  if (S == 0) return 0.0;
  const bool negative = S < 0;
  const cpp_int a = negative ? cpp_int(-S) : S;
  const int top = static_cast<int>(boost::multiprecision::msb(a));
  cpp_int keep = a;
  int exp = -kFrac;
  if (top > 52) {
    const int drop = top - 52;
    keep = a >> drop;
    const cpp_int rem = a - (keep << drop);
    const cpp_int half = cpp_int(1) << (drop - 1);
    if (rem > half || (rem == half && (keep & 1) != 0)) keep += 1;
    exp += drop;
  }
  // keep ≤ 2⁵³ (2⁵³ after a carry is still exact as a double)
  const double v = std::ldexp(static_cast<double>(static_cast<std::uint64_t>(keep)), exp);
  return negative ? -v : v;
}

/// v is the double nearest S · 2⁻¹⁹² with ties to even: |S − v·2¹⁹²| is at most the
/// distance to either neighbour of v (at most half an ulp on S's side, which also holds
/// at powers of two where the ulp changes), and on a tie v's significand is even. All in
/// integers scaled by 2²⁵⁶ (a double ≥ 2⁻¹⁹² and its neighbours are multiples of 2⁻²⁴⁴).
::testing::AssertionResult correctly_rounded(const cpp_int& S, double v) {
  if (S == 0) {
    if (v == 0.0 && !std::signbit(v)) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "zero sum gave " << v;
  }
  if (!std::isfinite(v)) return ::testing::AssertionFailure() << "non-finite " << v;
  const cpp_int exact = S << 64;
  const cpp_int d = abs(cpp_int(exact - scaled(v, kFrac + 64)));
  const cpp_int d_up = abs(cpp_int(exact - scaled(std::nextafter(v, kInf), kFrac + 64)));
  const cpp_int d_down = abs(cpp_int(exact - scaled(std::nextafter(v, -kInf), kFrac + 64)));
  if (d > d_up || d > d_down) {
    return ::testing::AssertionFailure() << v << " is not the nearest double to the exact sum " << S << "·2^-192";
  }
  if ((d == d_up || d == d_down) && (bits(v) & 1U) != 0) {
    return ::testing::AssertionFailure() << v << " is a tie rounded to an odd significand";
  }
  return ::testing::AssertionSuccess();
}

/// Finite doubles over a wide range, both signs: normal magnitudes 2⁻¹³³ … 2⁹⁹ (1e-40 …
/// 1e30), some straddling the 2⁻¹⁹² grid (2⁻²⁰⁵ … 2⁻¹⁸⁰, partly truncated), some below it
/// (2⁻³⁰⁰ … 2⁻¹⁹³, truncated to zero), subnormals, and signed zeros.
std::vector<double> wide_range_values(RandomStream& rs, int n) {
  const auto pick = [&](int lo, int hi) { return lo + static_cast<int>(rs.next_u64() % static_cast<std::uint64_t>(hi - lo + 1)); };
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const std::uint64_t u = rs.next_u64();
    const double sign = (u >> 63) != 0 ? -1.0 : 1.0;
    const double f = 1.0 + std::ldexp(static_cast<double>(u & ((std::uint64_t{1} << 52) - 1)), -52);  // [1, 2)
    const int kind = static_cast<int>(rs.next_u64() % 20);
    double x = 0.0;
    if (kind < 15) {
      x = std::ldexp(f, pick(-133, 99));
    } else if (kind < 17) {
      x = std::ldexp(f, pick(-205, -180));
    } else if (kind < 18) {
      x = std::ldexp(f, pick(-300, -193));
    } else if (kind < 19) {
      x = std::bit_cast<double>(u & ((std::uint64_t{1} << 52) - 1));  // subnormal (or +0)
    } else {
      x = 0.0;
    }
    v.push_back(sign * x);
  }
  return v;
}

ExactSum sum_of(const std::vector<double>& v) {
  ExactSum s;
  for (double x : v) s.add(x);
  return s;
}

// ---------------------------------------------------------------------------------------
// Against the big-integer reference

TEST(ExactSum, WordsAndValueMatchTheBigIntegerReferenceOverAWideRange) {
  // GIVEN 6000 doubles of every magnitude class (see wide_range_values), summed as they
  // are and negated (so that both signs of every partial sum are covered)
  RandomStream rs = stream(1);
  const std::vector<double> v = wide_range_values(rs, 6000);
  int subnormal = 0, below_grid = 0, negative_sums = 0;
  for (const double sign : {1.0, -1.0}) {
    ExactSum s;
    cpp_int ref = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const double x = sign * v[i];
      s.add(x);
      ref += truncated(x);
      if (x != 0.0 && std::abs(x) < std::numeric_limits<double>::min()) ++subnormal;
      if (x != 0.0 && std::abs(x) < std::ldexp(1.0, -kFrac)) ++below_grid;
      if (ref < 0) ++negative_sums;
      // THEN after every add the words are the exact Σ t(x_i) in two's complement
      ASSERT_EQ(s.words(), words_of(ref)) << "after add " << i << " of " << x;
      // AND value() is its correctly rounded double, equal to the independent rounding
      ASSERT_TRUE(correctly_rounded(ref, s.value())) << "after add " << i;
      ASSERT_EQ(bits(s.value()), bits(round_to_double(ref))) << "after add " << i;
    }
    EXPECT_FALSE(s.out_of_range());
  }
  // AND the data did exercise the classes
  std::printf("reference: 2 x %zu values, %d subnormal, %d below 2^-192, %d negative partial sums\n", v.size(),
              subnormal, below_grid, negative_sums);
  EXPECT_GT(subnormal, 200);
  EXPECT_GT(below_grid, 600);
  EXPECT_GT(negative_sums, 3000);
}

TEST(ExactSum, AddendsAreTruncatedTowardZeroOnThe2ToMinus192Grid) {
  const double grid = std::ldexp(1.0, -kFrac);
  // GIVEN one grid step: W = 1
  ExactSum one;
  one.add(grid);
  EXPECT_EQ(one.words(), words_of(1));
  EXPECT_EQ(one.value(), grid);
  // AND 1.5 steps truncate to 1, and −1.5 steps to −1 (toward zero, not toward −∞)
  ExactSum pos, neg;
  pos.add(1.5 * grid);
  neg.add(-1.5 * grid);
  EXPECT_EQ(pos.words(), words_of(1));
  EXPECT_EQ(neg.words(), words_of(-1));
  EXPECT_EQ(neg.value(), -grid);
  // AND half a step (either sign) and the smallest subnormal contribute nothing
  ExactSum none;
  none.add(0.5 * grid);
  none.add(-0.5 * grid);
  none.add(std::numeric_limits<double>::denorm_min());
  none.add(-0.0);
  EXPECT_EQ(none.words(), Words{});
  EXPECT_EQ(bits(none.value()), bits(0.0));
  // AND each addend is truncated on its own: two halves do not make a step
  ExactSum halves;
  halves.add(0.5 * grid);
  halves.add(0.5 * grid);
  EXPECT_EQ(halves.words(), Words{});
}

TEST(ExactSum, ValueRoundsTiesToEvenUsesTheStickyBitsAndCarries) {
  const double two53 = std::ldexp(1.0, 53);
  struct Case {
    std::vector<double> addends;
    double expected;
  };
  const std::vector<Case> cases = {
      {{two53, 1.0}, two53},                                       // tie → even (down)
      {{two53, 3.0}, two53 + 4.0},                                 // tie → even (up)
      {{two53, 1.0, std::ldexp(1.0, -150)}, two53 + 2.0},          // above the tie by a bit far below
      {{-two53, -1.0}, -two53},                                    // the negative tie
      {{-two53, -1.0, -std::ldexp(1.0, -190)}, -two53 - 2.0},      // the sticky bit of a negative sum
      {{2.0 * two53, -1.0}, 2.0 * two53},                          // 2⁵⁴ − 1: 54 ones carry to 2⁵⁴
      {{1.0, std::ldexp(1.0, -53)}, 1.0},                          // 1 + half ulp: tie → 1
      {{1.0, std::ldexp(1.0, -53), std::ldexp(1.0, -191)}, 1.0 + std::ldexp(1.0, -52)},
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    ExactSum s;
    cpp_int ref = 0;
    for (double x : cases[c].addends) {
      s.add(x);
      ref += truncated(x);
    }
    EXPECT_EQ(bits(s.value()), bits(cases[c].expected)) << "case " << c << ": " << s.value();
    EXPECT_TRUE(correctly_rounded(ref, s.value())) << "case " << c;
  }
}

TEST(ExactSum, CarriesAndBorrowsRunThroughEveryWord) {
  const double grid = std::ldexp(1.0, -kFrac);
  // GIVEN −2⁻¹⁹²: W = −1, every word all ones
  ExactSum s;
  s.add(-grid);
  EXPECT_EQ(s.words(), words_of(-1));
  EXPECT_EQ(s.words()[5], ~std::uint64_t{0});
  // WHEN +2⁻¹⁹² is added THEN the carry clears all six words
  s.add(grid);
  EXPECT_EQ(s.words(), Words{});
  // AND a borrow runs from w₀ into the top word and back
  ExactSum b;
  b.add(std::ldexp(1.0, 120));  // bit 312 (word 4)
  b.add(-grid);
  cpp_int ref = truncated(std::ldexp(1.0, 120)) - 1;
  EXPECT_EQ(b.words(), words_of(ref));
  b.add(-std::ldexp(1.0, 127));  // the sum turns negative
  ref -= truncated(std::ldexp(1.0, 127));
  EXPECT_EQ(b.words(), words_of(ref));
  EXPECT_TRUE(correctly_rounded(ref, b.value()));
}

// ---------------------------------------------------------------------------------------
// Order independence

TEST(ExactSum, ShufflesGiveIdenticalWordsAndValue) {
  RandomStream rs = stream(2);
  std::vector<double> v = wide_range_values(rs, 3000);
  const ExactSum forward = sum_of(v);
  std::reverse(v.begin(), v.end());
  EXPECT_EQ(sum_of(v).words(), forward.words());
  for (int k = 0; k < 10; ++k) {
    for (std::size_t i = v.size() - 1; i > 0; --i) std::swap(v[i], v[rs.next_u64() % (i + 1)]);  // Fisher–Yates
    const ExactSum s = sum_of(v);
    ASSERT_EQ(s.words(), forward.words()) << "shuffle " << k;
    ASSERT_EQ(bits(s.value()), bits(forward.value())) << "shuffle " << k;
  }
  // AND the data is order-sensitive in plain double arithmetic (the test can tell)
  double a = 0.0, b = 0.0;
  for (double x : v) a += x;
  std::sort(v.begin(), v.end());
  for (double x : v) b += x;
  EXPECT_NE(bits(a), bits(b));
}

TEST(ExactSum, AnyPartitionMergedInAnyOrderEqualsSequentialAdds) {
  RandomStream rs = stream(3);
  const std::vector<double> v = wide_range_values(rs, 3000);
  const ExactSum sequential = sum_of(v);
  for (const std::size_t parts : {2U, 3U, 5U, 17U}) {
    for (int trial = 0; trial < 5; ++trial) {
      // GIVEN each value sent to a random part
      std::vector<ExactSum> p(parts);
      for (double x : v) p[rs.next_u64() % parts].add(x);
      // WHEN the parts are merged in a random order, as a left fold
      std::vector<std::size_t> order(parts);
      std::iota(order.begin(), order.end(), std::size_t{0});
      for (std::size_t i = parts - 1; i > 0; --i) std::swap(order[i], order[rs.next_u64() % (i + 1)]);
      ExactSum fold = p[order[0]];
      for (std::size_t i = 1; i < parts; ++i) fold.merge(p[order[i]]);
      // AND as a pairwise tree
      std::vector<ExactSum> level = p;
      while (level.size() > 1) {
        std::vector<ExactSum> next;
        for (std::size_t i = 0; i + 1 < level.size(); i += 2) {
          next.push_back(level[i + 1]);
          next.back().merge(level[i]);
        }
        if (level.size() % 2 == 1) next.push_back(level.back());
        level = std::move(next);
      }
      // THEN both equal the sequential sum, word for word
      ASSERT_EQ(fold.words(), sequential.words()) << parts << " parts, trial " << trial;
      ASSERT_EQ(level.front().words(), sequential.words()) << parts << " parts, trial " << trial;
      ASSERT_EQ(bits(fold.value()), bits(sequential.value()));
    }
  }
  // AND a sum merged with itself doubles
  ExactSum twice = sequential;
  twice.merge(twice);
  ExactSum two_copies = sequential;
  two_copies.merge(sequential);
  EXPECT_EQ(twice.words(), two_copies.words());
  EXPECT_EQ(twice.words(), words_of(2 * [&] {
              cpp_int r = 0;
              for (double x : v) r += truncated(x);
              return r;
            }()));
}

// ---------------------------------------------------------------------------------------
// Cancellation, range, empty sums

TEST(ExactSum, CatastrophicCancellationIsExact) {
  // GIVEN 1e16 + 1 − 1e16 (plain doubles: 1e16 + 1 rounds to 1e16, giving 0)
  ExactSum s;
  s.add(1e16);
  s.add(1.0);
  s.add(-1e16);
  EXPECT_EQ(s.value(), 1.0);
  EXPECT_EQ(s.words(), words_of(truncated(1.0)));
  // AND 2¹²⁷ − 2¹²⁷ + 2⁻¹⁹² keeps the last grid step under the largest in-range terms
  ExactSum t;
  t.add(std::ldexp(1.0, 127));
  t.add(std::ldexp(1.0, -kFrac));
  t.add(-std::ldexp(1.0, 127));
  EXPECT_EQ(t.value(), std::ldexp(1.0, -kFrac));
  // AND a set of values and their negations, in another order, sum to +0.0 exactly
  RandomStream rs = stream(4);
  std::vector<double> v = wide_range_values(rs, 1000);
  ExactSum zero = sum_of(v);
  std::reverse(v.begin(), v.end());
  for (double x : v) zero.add(-x);
  EXPECT_EQ(zero.words(), Words{});
  EXPECT_EQ(bits(zero.value()), bits(0.0));
}

TEST(ExactSum, TenTimesPointOneIsTheRoundedExactSum) {
  // GIVEN the double 0.1 (= 0.1 + 5.55e-18) added ten times
  ExactSum s;
  double naive = 0.0;
  for (int i = 0; i < 10; ++i) {
    s.add(0.1);
    naive += 0.1;
  }
  const cpp_int exact = 10 * truncated(0.1);
  // THEN the words hold the exact sum 1 + 2⁻⁵⁴, not 1
  EXPECT_EQ(s.words(), words_of(exact));
  EXPECT_NE(s.words(), words_of(truncated(1.0)));
  EXPECT_EQ(exact - truncated(1.0), cpp_int(1) << (kFrac - 54));
  // AND value() is its correctly rounded double, which is 1.0 (2⁻⁵⁴ is under half an ulp
  // of 1, 2⁻⁵³), unlike the naive running sum 0.9999999999999999
  EXPECT_EQ(bits(s.value()), bits(round_to_double(exact)));
  EXPECT_TRUE(correctly_rounded(exact, s.value()));
  EXPECT_EQ(s.value(), 1.0);
  EXPECT_NE(naive, 1.0);
  // AND subtracting 1 leaves exactly 2⁻⁵⁴
  s.add(-1.0);
  EXPECT_EQ(s.value(), std::ldexp(1.0, -54));
}

TEST(ExactSum, OutOfRangeIsStickyThroughAddsAndMerges) {
  // GIVEN the largest in-range magnitude, just below 2¹²⁸: in range, exact
  const double largest = std::nextafter(std::ldexp(1.0, 128), 0.0);
  ExactSum in;
  in.add(largest);
  in.add(-largest);
  in.add(largest);
  EXPECT_FALSE(in.out_of_range());
  EXPECT_EQ(in.value(), largest);
  // AND 2¹²⁸, 1e300 and −1e300 are out of range: +∞
  for (const double x : {std::ldexp(1.0, 128), 1e300, -1e300}) {
    ExactSum s;
    s.add(1.0);
    s.add(x);
    EXPECT_TRUE(s.out_of_range()) << x;
    EXPECT_EQ(s.value(), kInf) << x;
  }
  // AND it stays so after further adds (even of the negation)
  ExactSum big;
  big.add(1e300);
  big.add(-1e300);
  big.add(2.0);
  EXPECT_EQ(big.value(), kInf);
  // AND a merge propagates it both ways, the in-range words still summing
  ExactSum a = in, b = big;
  a.merge(big);
  b.merge(in);
  EXPECT_TRUE(a.out_of_range() && b.out_of_range());
  EXPECT_EQ(a.value(), kInf);
  EXPECT_EQ(b.value(), kInf);
  EXPECT_EQ(a.words(), b.words());
  // AND a non-finite addend (callers reject them) marks the sum out of range, not dropped
  ExactSum n;
  n.add(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(n.out_of_range());
}

TEST(ExactSum, EmptySumIsPositiveZero) {
  const ExactSum s;
  EXPECT_EQ(bits(s.value()), bits(0.0));
  EXPECT_FALSE(s.out_of_range());
  // AND so is a sum of negative zeros and values that truncate to zero
  ExactSum z;
  z.add(-0.0);
  z.add(-std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(bits(z.value()), bits(0.0));
}

// ---------------------------------------------------------------------------------------
// Checkpoint words

TEST(ExactSum, WordsRoundTripAndBadFlagsAreRejected) {
  RandomStream rs = stream(5);
  const std::vector<double> v = wide_range_values(rs, 500);
  ExactSum s = sum_of(v);
  std::array<std::uint64_t, ExactSum::kWords> w{};
  s.write_words(w.data());
  EXPECT_EQ(w[ExactSum::kWords - 1], 0U);
  ExactSum r = ExactSum::from_words(w.data());
  EXPECT_EQ(r, s);
  // THEN the restored sum continues bit for bit
  for (double x : v) {
    s.add(x);
    r.add(x);
  }
  EXPECT_EQ(r.words(), s.words());
  EXPECT_EQ(bits(r.value()), bits(s.value()));
  // AND the out-of-range flag travels as flags word 1
  s.add(1e300);
  s.write_words(w.data());
  EXPECT_EQ(w[ExactSum::kWords - 1], 1U);
  EXPECT_TRUE(ExactSum::from_words(w.data()).out_of_range());
  EXPECT_EQ(ExactSum::from_words(w.data()), s);
  // AND any other flags word is refused
  for (const std::uint64_t bad : {std::uint64_t{2}, ~std::uint64_t{0}}) {
    w[ExactSum::kWords - 1] = bad;
    EXPECT_EQ(expect_config_error([&] { ExactSum::from_words(w.data()); }).field(), "flags");
  }
}

// ---------------------------------------------------------------------------------------
// Accumulators: merges of disjoint run sets

constexpr int kRuns = 50, kEpochs = 20, kStates = 4, kDof = 3;

/// Run r's values: χ²-like magnitudes over a wide dynamic range; every seventh run ends
/// after 12 epochs.
int recorded_epochs(int r) { return r % 7 == 3 ? 12 : kEpochs; }
std::vector<double> run_values(int r) {
  RandomStream rs(StreamKey{kSeed, static_cast<std::uint64_t>(r), StreamSource::filter_init, 10});
  std::vector<double> v(static_cast<std::size_t>(recorded_epochs(r)));
  for (double& x : v) x = std::abs(rs.normal()) * std::exp(6.0 * rs.normal());
  return v;
}
void run_envelope(int r, Eigen::MatrixXd& e, Eigen::MatrixXd& s) {
  RandomStream rs(StreamKey{kSeed, static_cast<std::uint64_t>(r), StreamSource::filter_init, 11});
  e.resize(recorded_epochs(r), kStates);
  s.resize(recorded_epochs(r), kStates);
  for (Eigen::Index k = 0; k < e.rows(); ++k)
    for (Eigen::Index i = 0; i < kStates; ++i) {
      s(k, i) = std::exp(4.0 * rs.normal());
      e(k, i) = s(k, i) * rs.normal();
    }
}

/// The three run subsets of a partition, each in increasing run order.
std::array<std::vector<int>, 3> contiguous_subsets() {
  std::array<std::vector<int>, 3> p;
  for (int r = 0; r < kRuns; ++r) p[r < 10 ? 0 : r < 30 ? 1 : 2].push_back(r);
  return p;
}
std::array<std::vector<int>, 3> interleaved_subsets() {
  std::array<std::vector<int>, 3> p;
  for (int r = 0; r < kRuns; ++r) p[static_cast<std::size_t>(r % 3)].push_back(r);
  return p;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

/// The three merge orders of three parts tried below: left folds a·b·c, c·a·b, b·c·a and the
/// tree a·(c·b).
template <class Acc>
std::vector<Acc> merged_in_several_orders(const std::array<Acc, 3>& p) {
  std::vector<Acc> out;
  constexpr std::array<std::array<int, 3>, 3> kOrders{{{0, 1, 2}, {2, 0, 1}, {1, 2, 0}}};
  for (const auto& order : kOrders) {
    Acc a = p[static_cast<std::size_t>(order[0])];
    a.merge(p[static_cast<std::size_t>(order[1])]);
    a.merge(p[static_cast<std::size_t>(order[2])]);
    out.push_back(std::move(a));
  }
  Acc cb = p[2];
  cb.merge(p[1]);
  Acc tree = p[0];
  tree.merge(cb);
  out.push_back(std::move(tree));
  return out;
}

TEST(AccumulatorMerge, EpochAccumulatorPartitionsMergeBitIdentically) {
  // GIVEN all runs added to one accumulator in increasing run order
  EpochAccumulator all(kEpochs);
  for (int r = 0; r < kRuns; ++r) all.add_run(r, run_values(r));
  const EpochChi2Stats ref = all.finalize(kDof);
  const EpochAccumulator::State ref_state = all.state();
  int partitions = 0;
  for (const auto& subsets : {contiguous_subsets(), interleaved_subsets()}) {
    // WHEN the runs are split into three accumulators and merged in several orders
    std::array<EpochAccumulator, 3> p{EpochAccumulator(kEpochs), EpochAccumulator(kEpochs), EpochAccumulator(kEpochs)};
    for (std::size_t j = 0; j < 3; ++j)
      for (int r : subsets[j]) p[j].add_run(r, run_values(r));
    int order = 0;
    for (const EpochAccumulator& m : merged_in_several_orders(p)) {
      // THEN the averages, N and the bounds are bit-identical, and so is the whole state
      const EpochChi2Stats s = m.finalize(kDof);
      EXPECT_TRUE(same_bits(s.average, ref.average)) << "partition " << partitions << ", order " << order;
      EXPECT_EQ(s.runs, ref.runs);
      EXPECT_TRUE(same_bits(s.lo, ref.lo) && same_bits(s.hi, ref.hi));
      EXPECT_EQ(s.inside, ref.inside);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(s.fraction_inside), std::bit_cast<std::uint64_t>(ref.fraction_inside));
      const EpochAccumulator::State st = m.state();
      EXPECT_EQ(st.words, ref_state.words);
      EXPECT_EQ(st.count, ref_state.count);
      EXPECT_EQ(st.last_run, ref_state.last_run);  // the later run of the two at each epoch
      ++order;
    }
    ++partitions;
  }
  // AND the early-ending runs left N short at the late epochs (the test covers uneven N)
  EXPECT_LT(ref.runs.back(), ref.runs.front());
  // AND plain double sums of these values depend on the partition (the test can tell): the
  // per-epoch sum over runs in order against the sum of the three contiguous part sums
  int differing = 0;
  const auto subsets = contiguous_subsets();
  for (int k = 0; k < kEpochs; ++k) {
    double seq = 0.0, parts[3] = {0.0, 0.0, 0.0};
    for (std::size_t j = 0; j < 3; ++j)
      for (int r : subsets[j]) {
        const auto v = run_values(r);
        if (k < static_cast<int>(v.size())) {
          parts[j] += v[static_cast<std::size_t>(k)];
        }
      }
    for (int r = 0; r < kRuns; ++r) {
      const auto v = run_values(r);
      if (k < static_cast<int>(v.size())) seq += v[static_cast<std::size_t>(k)];
    }
    if (bits(seq) != bits(parts[2] + (parts[1] + parts[0]))) ++differing;
  }
  std::printf("epochs whose plain double sum depends on the partition: %d of %d\n", differing, kEpochs);
  EXPECT_GT(differing, 0);
}

TEST(AccumulatorMerge, ErrorEnvelopePartitionsMergeBitIdentically) {
  ErrorEnvelopeAccumulator all(kEpochs, kStates);
  Eigen::MatrixXd e, s;
  for (int r = 0; r < kRuns; ++r) {
    run_envelope(r, e, s);
    all.add_run(r, e, s);
  }
  const ErrorEnvelope ref = all.finalize();
  const ErrorEnvelopeAccumulator::State ref_state = all.state();
  int partitions = 0;
  for (const auto& subsets : {contiguous_subsets(), interleaved_subsets()}) {
    std::array<ErrorEnvelopeAccumulator, 3> p{ErrorEnvelopeAccumulator(kEpochs, kStates),
                                              ErrorEnvelopeAccumulator(kEpochs, kStates),
                                              ErrorEnvelopeAccumulator(kEpochs, kStates)};
    for (std::size_t j = 0; j < 3; ++j)
      for (int r : subsets[j]) {
        run_envelope(r, e, s);
        p[j].add_run(r, e, s);
      }
    int order = 0;
    for (const ErrorEnvelopeAccumulator& m : merged_in_several_orders(p)) {
      const ErrorEnvelope env = m.finalize();
      EXPECT_EQ(env.runs, ref.runs);
      EXPECT_TRUE(same_bits(env.rms, ref.rms)) << "partition " << partitions << ", order " << order;
      EXPECT_TRUE(same_bits(env.mean_error, ref.mean_error)) << "partition " << partitions << ", order " << order;
      EXPECT_TRUE(same_bits(env.mean_sigma, ref.mean_sigma)) << "partition " << partitions << ", order " << order;
      const ErrorEnvelopeAccumulator::State st = m.state();
      EXPECT_EQ(st.states, ref_state.states);
      EXPECT_EQ(st.words, ref_state.words);
      EXPECT_EQ(st.count, ref_state.count);
      EXPECT_EQ(st.last_run, ref_state.last_run);
      ++order;
    }
    ++partitions;
  }
}

TEST(AccumulatorMerge, MismatchedShapesThrowNamingOther) {
  EpochAccumulator a(kEpochs);
  a.add(0, 0, 1.0);
  EXPECT_EQ(expect_config_error([&] { a.merge(EpochAccumulator(kEpochs + 1)); }).field(), "other");
  ErrorEnvelopeAccumulator e(kEpochs, kStates);
  EXPECT_EQ(expect_config_error([&] { e.merge(ErrorEnvelopeAccumulator(kEpochs + 1, kStates)); }).field(), "other");
  EXPECT_EQ(expect_config_error([&] { e.merge(ErrorEnvelopeAccumulator(kEpochs, kStates + 1)); }).field(), "other");
  // AND the refused merges changed nothing
  EXPECT_EQ(a.runs_at(0), 1);
  EXPECT_EQ(a.finalize(kDof).average[0], 1.0);
}

TEST(AccumulatorMerge, StateWordsRoundTripAndCorruptionIsRefused) {
  // GIVEN accumulators with some runs, one cell out of range
  EpochAccumulator a(kEpochs);
  ErrorEnvelopeAccumulator env(kEpochs, kStates);
  Eigen::MatrixXd e, s;
  for (int r = 0; r < 5; ++r) {
    a.add_run(r, run_values(r));
    run_envelope(r, e, s);
    if (r == 4) e(1, 2) = 1e200;  // e² = 1e400 → +∞ (out of range)
    env.add_run(r, e, s);
  }
  const EpochAccumulator::State st = a.state();
  const ErrorEnvelopeAccumulator::State est = env.state();
  ASSERT_EQ(st.words.size(), ExactSum::kWords * kEpochs);
  ASSERT_EQ(est.words.size(), 3 * ExactSum::kWords * kEpochs * kStates);
  // THEN the flags word of e² at epoch 1, state 2 is set (epoch-major, e, e², σ per cell)
  EXPECT_EQ(est.words[(3 * (1 * kStates + 2) + 1) * ExactSum::kWords + ExactSum::kWords - 1], 1U);
  EXPECT_EQ(env.finalize().rms(1, 2), kInf);
  // AND the rebuilt accumulators continue bit for bit
  EpochAccumulator a2 = EpochAccumulator::from_state(st);
  ErrorEnvelopeAccumulator env2 = ErrorEnvelopeAccumulator::from_state(est);
  for (int r = 5; r < 10; ++r) {
    a.add_run(r, run_values(r));
    a2.add_run(r, run_values(r));
    run_envelope(r, e, s);
    env.add_run(r, e, s);
    env2.add_run(r, e, s);
  }
  EXPECT_EQ(a2.state().words, a.state().words);
  EXPECT_EQ(env2.state().words, env.state().words);
  EXPECT_TRUE(same_bits(a2.finalize(kDof).average, a.finalize(kDof).average));
  EXPECT_TRUE(same_bits(env2.finalize().rms, env.finalize().rms));
  // AND a short words vector or a bad flags word is refused naming `state`
  EpochAccumulator::State short_words = st;
  short_words.words.pop_back();
  EXPECT_EQ(expect_config_error([&] { EpochAccumulator::from_state(short_words); }).field(), "state");
  EpochAccumulator::State bad_flags = st;
  bad_flags.words[3 * ExactSum::kWords + ExactSum::kWords - 1] = 2;
  EXPECT_EQ(expect_config_error([&] { EpochAccumulator::from_state(bad_flags); }).field(), "state");
  ErrorEnvelopeAccumulator::State bad_env = est;
  bad_env.words[2 * ExactSum::kWords + ExactSum::kWords - 1] = 7;  // σ of cell 0
  EXPECT_EQ(expect_config_error([&] { ErrorEnvelopeAccumulator::from_state(bad_env); }).field(), "state");
}

}  // namespace
