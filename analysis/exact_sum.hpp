#pragma once
/// @file exact_sum.hpp
/// An exact, order-independent sum of doubles: a 384-bit two's-complement fixed-point
/// accumulator (a "long accumulator" in the sense of Kulisch), so that campaign statistics
/// are bit-identical however the runs are partitioned (shards, MPI ranks, resumed segments)
/// and in whatever order partial sums are merged.
///
/// References
///  - U. Kulisch & W. L. Miranker, "The arithmetic of the digital computer: a new
///    approach", SIAM Review 28 (1986) 1–40 (the fixed-point long accumulator).
///  - IEEE 754-2008 §3.4 (binary64 encoding: sign, biased exponent, trailing significand)
///    and §4.3.1 (roundTiesToEven).
///
/// Representation. W = (w₅ … w₀), six 64-bit words, w₀ least significant, read as a 384-bit
/// two's-complement integer with the binary point at bit 192:
///
///   @note Eq. (1)  value = W · 2⁻¹⁹²,   W = Σ_i t(x_i),   t(x) = trunc(x · 2¹⁹²)
///
/// t(x) truncates the magnitude of each addend toward zero onto the 2⁻¹⁹² grid, on its own
/// and before it is added, so t(x) depends on x alone and the integer sum Σ t(x_i) is exact:
/// the words are the same for any order of add() and merge(). Addends with |x| < 2⁻¹⁹²
/// (≈ 1.6e-58, every subnormal among them) contribute nothing; an addend with
/// 2⁻¹⁹² ≤ |x| < 2⁻¹³⁹ (≈ 1.4e-42) loses its bits below 2⁻¹⁹². Larger addends are exact.
///
/// Range. An addend with |x| ≥ 2¹²⁸ (≈ 3.4e38) makes the sum "out of range": a sticky flag,
/// after which value() is +∞ (whatever the sign of the addends) and every merge with this sum
/// is out of range too. The words go on accumulating the in-range addends, so they stay
/// order-independent. With |x| < 2¹²⁸ each |t(x)| < 2³²⁰, so fewer than 2⁶² addends in total
/// (counting those of merged sums) keep |W| < 2³⁸², and the 384-bit sum cannot overflow.
///
/// Non-finite addends. Callers reject NaN and ±∞ before adding (the accumulators of
/// consistency.hpp throw ConfigError); should one reach add() anyway it marks the sum out of
/// range, like an addend ≥ 2¹²⁸, rather than being dropped silently.
///
/// Written by hand on a fixed std::array<std::uint64_t, 6> (no heap, no Boost) because add()
/// sits in the per-run hot path: ~15,000 adds per simulated run (3 sums × 48 states ×
/// 100 record epochs of the error envelope). value() uses integer operations only (no long
/// double, no FMA, no dependence on the rounding mode) and std::ldexp of an exact integer, so
/// it is the same on any x86-64.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace navmc::analysis {

class ExactSum {
 public:
  /// 64-bit words of the 384-bit integer W.
  static constexpr int kValueWords = 6;
  /// Words of the checkpoint form: the 6 words of W (w₀ first), then a flags word (0 in
  /// range, 1 out of range).
  static constexpr std::size_t kWords = 7;
  /// Bit position of the binary point in W.
  static constexpr int kFractionBits = 192;

  /// Adds x (finite; see the file comment for |x| ≥ 2¹²⁸ and non-finite x). No heap, no
  /// floating-point arithmetic: decodes x, shifts its 53-bit significand to its place in W
  /// (truncating bits below 2⁻¹⁹²) and adds or subtracts it over two words, with a carry or
  /// borrow that stops at the first word it does not change. ~3 ns on x86-64, either sign.
  void add(double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const auto biased = static_cast<int>((bits >> 52) & 0x7ffU);
    std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
    int exp = biased;  // x = m · 2^(exp − 1075), m with its hidden bit
    if (biased == 0) {
      if (m == 0) return;  // ±0
      exp = 1;             // subnormal: no hidden bit, the exponent of the smallest normal
    } else {
      m |= std::uint64_t{1} << 52;
    }
    // |x| ≥ 2¹²⁸ ⇔ biased ≥ 1023 + 128; this also catches the non-finite (biased = 2047).
    if (biased >= kRangeLimitBiased) {
      out_of_range_ = true;
      return;
    }
    int pos = exp - 1075 + kFractionBits;  // bit of W that holds m's bit 0; ≤ 267 here
    if (pos < 0) {
      if (pos <= -53) return;  // |x| < 2⁻¹⁹²: t(x) = 0
      m >>= -pos;              // truncate the magnitude toward zero
      if (m == 0) return;
      pos = 0;
    }
    // Add ±m · 2^pos to W. A negative addend is added as its two's complement ~(m · 2^pos) + 1,
    // without a branch on the sign (random signs would mispredict half the time): the sign
    // selects the ones' complement of the significand's two words and a carry-in of 1. The
    // words above then receive the sign extension (all ones if negative) plus the carry out
    // of the two words, which leaves them unchanged unless that carry differs from the sign
    // bit: only then (rarely) a carry (positive) or a borrow (negative) runs up, stopping at
    // the first word it does not wrap.
    // The carries are bool-to-integer conversions on purpose: written `a < lo ? 1 : 0`, GCC 12
    // turned them into jumps on the carry, which mispredict with random signs (7 ns per add
    // instead of 2.9 ns, tools/bench BM_ExactSumAdd).
    const auto i = static_cast<std::size_t>(pos >> 6);  // ≤ 4, so i + 1 is a word of W
    const int s = pos & 63;
    const std::uint64_t neg = bits >> 63;
    const std::uint64_t flip = 0 - neg;  // all ones if negative
    const std::uint64_t lo = (m << s) ^ flip;
    const std::uint64_t hi = (s == 0 ? 0 : m >> (64 - s)) ^ flip;
    std::uint64_t a = w_[i] + lo;
    std::uint64_t carry = static_cast<std::uint64_t>(a < lo);
    a += neg;
    carry |= static_cast<std::uint64_t>(a < neg);
    w_[i] = a;
    a = w_[i + 1] + hi;
    std::uint64_t c2 = static_cast<std::uint64_t>(a < hi);
    a += carry;
    c2 |= static_cast<std::uint64_t>(a < carry);
    w_[i + 1] = a;
    if (c2 != neg) {
      if (neg == 0) {
        for (std::size_t j = i + 2; j < w_.size(); ++j) {
          if (++w_[j] != 0) break;  // carry
        }
      } else {
        for (std::size_t j = i + 2; j < w_.size(); ++j) {
          if (w_[j]-- != 0) break;  // borrow
        }
      }
    }
  }

  /// Adds another sum (a 384-bit add; out of range if either is). `other` may be *this.
  void merge(const ExactSum& other);

  /// The sum W · 2⁻¹⁹² correctly rounded to the nearest double, ties to even; +0.0 for a
  /// zero sum; +∞ if out of range. A nonzero in-range sum has 2⁻¹⁹² ≤ |value| ≤ 2¹⁹¹, so the
  /// result is a normal double and never overflows.
  double value() const;

  /// True once an addend (or a merged sum) was out of range: value() is then +∞.
  bool out_of_range() const { return out_of_range_; }

  /// The 384-bit integer W, w₀ first (the two's complement of |W| if the sum is negative).
  const std::array<std::uint64_t, kValueWords>& words() const { return w_; }

  /// Writes the kWords checkpoint words to out[0 … kWords−1]: w₀ … w₅, then the flags word.
  void write_words(std::uint64_t* out) const;
  /// Rebuilds a sum from write_words(); it continues bit for bit. Throws ConfigError naming
  /// `flags` if in[kWords−1] is neither 0 nor 1.
  static ExactSum from_words(const std::uint64_t* in);

  friend bool operator==(const ExactSum&, const ExactSum&) = default;

 private:
  static constexpr int kRangeLimitBiased = 1023 + 128;  ///< biased exponent of 2¹²⁸

  std::array<std::uint64_t, kValueWords> w_{};
  bool out_of_range_ = false;
};

}  // namespace navmc::analysis
