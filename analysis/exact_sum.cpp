#include "analysis/exact_sum.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace navmc::analysis {

static_assert(sizeof(ExactSum) == 56, "the memory figures of consistency.hpp assume 7 words per ExactSum");

void ExactSum::merge(const ExactSum& other) {
  std::uint64_t carry = 0;
  for (std::size_t j = 0; j < w_.size(); ++j) {
    const std::uint64_t b = other.w_[j];  // read before writing: other may be *this
    std::uint64_t a = w_[j] + b;
    std::uint64_t c = a < b ? 1 : 0;
    a += carry;
    c |= a < carry ? 1 : 0;
    w_[j] = a;
    carry = c;
  }
  // The carry out of w₅ is dropped: two's-complement arithmetic modulo 2³⁸⁴.
  out_of_range_ = out_of_range_ || other.out_of_range_;
}

double ExactSum::value() const {
  if (out_of_range_) return std::numeric_limits<double>::infinity();
  // |W| as an unsigned 384-bit integer.
  std::array<std::uint64_t, kValueWords> mag = w_;
  const bool negative = (w_.back() >> 63) != 0;
  if (negative) {
    std::uint64_t carry = 1;
    for (std::uint64_t& v : mag) {
      v = ~v + carry;
      carry = (carry != 0 && v == 0) ? 1 : 0;
    }
  }
  int t = kValueWords - 1;
  while (t >= 0 && mag[static_cast<std::size_t>(t)] == 0) --t;
  if (t < 0) return 0.0;
  const auto tw = static_cast<std::size_t>(t);
  const int top = 64 * t + 63 - std::countl_zero(mag[tw]);  // bit index of the leading 1
  // The 64 bits of |W| below and including the leading 1 (top64, its bit 63 set), and
  // whether any bit below those is set (sticky).
  std::uint64_t top64 = 0;
  bool sticky = false;
  if (top < 63) {
    top64 = mag[0] << (63 - top);  // all of |W|
  } else {
    const int low = top - 63;  // bit index of top64's bit 0
    const auto q = static_cast<std::size_t>(low >> 6);
    const int r = low & 63;
    top64 = mag[q] >> r;
    if (r != 0) {
      top64 |= mag[q + 1] << (64 - r);
      sticky = (mag[q] & ((std::uint64_t{1} << r) - 1)) != 0;
    }
    for (std::size_t j = 0; j < q && !sticky; ++j) sticky = mag[j] != 0;
  }
  // Round 64 → 53 bits, ties to even: the 11 dropped bits against half (0x400), sticky
  // breaking a tie upward.
  std::uint64_t keep = top64 >> 11;
  const std::uint64_t rest = top64 & 0x7ffU;
  int exp = top - 52 - kFractionBits;  // |value| = keep · 2^exp
  if (rest > 0x400U || (rest == 0x400U && (sticky || (keep & 1U) != 0))) {
    ++keep;
    if (keep == (std::uint64_t{1} << 53)) {  // carried into a new leading bit
      keep >>= 1;
      ++exp;
    }
  }
  // keep < 2⁵³ converts exactly; ldexp by exp ∈ [−244, 139] is exact (a normal result).
  const double v = std::ldexp(static_cast<double>(keep), exp);
  return negative ? -v : v;
}

void ExactSum::write_words(std::uint64_t* out) const {
  for (std::size_t j = 0; j < w_.size(); ++j) out[j] = w_[j];
  out[kWords - 1] = out_of_range_ ? 1 : 0;
}

ExactSum ExactSum::from_words(const std::uint64_t* in) {
  const std::uint64_t flags = in[kWords - 1];
  require(flags <= 1, "flags", flags, "must be 0 (in range) or 1 (out of range): the last of an ExactSum's words");
  ExactSum s;
  for (std::size_t j = 0; j < s.w_.size(); ++j) s.w_[j] = in[j];
  s.out_of_range_ = flags == 1;
  return s;
}

}  // namespace navmc::analysis
