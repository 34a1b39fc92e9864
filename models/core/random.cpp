/// @file random.cpp
/// Philox4x64-10 streams, open-interval uniforms and the AS 241 (PPND16) normal quantile.
/// See random.hpp for the key/counter layout and the references.

#include "core/random.hpp"

#include <Random123/philox.h>

#include <cmath>
#include <limits>

namespace navmc {

namespace {

using Philox = r123::Philox4x64;  // Philox4x64-10: 4 × 64-bit counter, 2 × 64-bit key

constexpr double kTwoPowMinus53 = 0x1.0p-53;
constexpr std::uint64_t kTwoPow52 = std::uint64_t{1} << 52;

}  // namespace

RandomStream::RandomStream(const StreamKey& key) : key_(key) {}

void RandomStream::refill() {
  // Key = (seed, run); counter = (block, source << 32 | instance, 0, 0)  (random.hpp).
  const Philox::key_type k = {{key_.seed, key_.run}};
  const Philox::ctr_type c = {{block_,
                               (static_cast<std::uint64_t>(key_.source) << 32) |
                                   static_cast<std::uint64_t>(key_.instance),
                               0, 0}};
  const Philox::ctr_type out = Philox()(c, k);
  for (std::size_t i = 0; i < buf_.size(); ++i) buf_[i] = out[i];
  ++block_;
  next_ = 0;
}

std::uint64_t RandomStream::next_u64() {
  if (next_ == 4) refill();
  return buf_[static_cast<std::size_t>(next_++)];
}

double RandomStream::uniform() {
  // k: the top 53 bits of the word, uniform on [0, 2^53).
  //
  // The textbook open-interval map (k + 1/2)·2^-53 is NOT exact in double: for k ≥ 2^52 the
  // result lies in [1/2, 1), where doubles are spaced 2^-53, so the half-step midpoints do
  // not exist and round to even — and k = 2^53 − 1 rounds to exactly 1.0 (normal() = +inf
  // once in 2^53 draws). Instead we round that midpoint half a step *toward 1/2*:
  //   j = k + 1 for k < 2^52,  j = k for k ≥ 2^52,   u = j·2^-53,
  // which is exact (j < 2^53), never 0 or 1 (2^-53 ≤ u ≤ 1 − 2^-53), keeps the 2^-53
  // resolution everywhere, and is exactly symmetric: complementing the 53 bits
  // (k → 2^53 − 1 − k) maps u to 1 − u. The price is that u = 1/2 has probability 2^-52
  // instead of 2^-53 (normal() returns exactly 0 with that probability).
  const std::uint64_t k = next_u64() >> 11;
  const std::uint64_t j = k + 1 - (k >> 52);  // k >> 52 is 1 exactly when k ≥ 2^52
  return static_cast<double>(j) * kTwoPowMinus53;
}

namespace {

/// Tables of the 256-layer ziggurat for the standard normal (Doornik 2005, after Marsaglia
/// & Tsang 2000): R = the start of the tail, V = the area of each layer; X[i] the layer
/// edges (X[0] = V/f(R) so the base layer's box plus tail has area V, X[1] = R, X[256] = 0),
/// Q[i] = X[i+1]/X[i] the fraction of layer i inside the next one. Built once from
/// sqrt, log and exp (immutable afterwards).
struct Ziggurat {
  static constexpr int kLayers = 256;
  static constexpr double kR = 3.6541528853610088;
  static constexpr double kV = 0.00492867323399;
  double X[kLayers + 1];
  double Q[kLayers];
  Ziggurat() {
    double f = std::exp(-0.5 * kR * kR);
    X[0] = kV / f;
    X[1] = kR;
    X[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      X[i] = std::sqrt(-2.0 * std::log(kV / X[i - 1] + f));
      f = std::exp(-0.5 * X[i] * X[i]);
    }
    for (int i = 0; i < kLayers; ++i) Q[i] = X[i + 1] / X[i];
  }
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

}  // namespace

double RandomStream::normal() {
  // One 64-bit word per attempt: the layer from its low 8 bits, a symmetric uniform
  // u in (−1, 1) from its top 53 bits, u = (k − 2^52 + ½)·2^-52 (exact in double). About
  // 99 % of draws return from the first comparison.
  const Ziggurat& z = ziggurat();
  for (;;) {
    const std::uint64_t w = next_u64();
    const int i = static_cast<int>(w & 0xFF);
    const auto k = static_cast<std::int64_t>(w >> 11) - static_cast<std::int64_t>(kTwoPow52);
    const double u = (static_cast<double>(k) + 0.5) * 0x1.0p-52;
    if (std::fabs(u) < z.Q[i]) return u * z.X[i];
    if (i == 0) {
      // The tail beyond R (Marsaglia 1964): x = −ln(U1)/R, accept if −2 ln(U2) ≥ x².
      double x, y;
      do {
        x = std::log(uniform()) / Ziggurat::kR;
        y = std::log(uniform());
      } while (-2.0 * y < x * x);
      return u < 0.0 ? x - Ziggurat::kR : Ziggurat::kR - x;
    }
    // The wedge between layer i's box and the density.
    const double x = u * z.X[i];
    const double f0 = std::exp(-0.5 * (z.X[i] * z.X[i] - x * x));
    const double f1 = std::exp(-0.5 * (z.X[i + 1] * z.X[i + 1] - x * x));
    if (f1 + uniform() * (f0 - f1) < 1.0) return x;
  }
}

double normal_quantile(double p) {
  // Wichura, Algorithm AS 241, Appl. Statist. 37 (1988) 477–484, function PPND16:
  // three rational approximations of degree 7/7, relative accuracy about 1e-16.
  // Coefficients as published (checked against two independent transcriptions and
  // against boost::math::quantile in tests/core/random_test.cpp).
  constexpr double kSplit1 = 0.425;   // |q| ≤ 0.425: central region, p in [0.075, 0.925]
  constexpr double kSplit2 = 5.0;     // r ≤ 5: intermediate tail, min(p, 1 − p) ≥ e^-25
  constexpr double kConst1 = 0.180625;  // 0.425²
  constexpr double kConst2 = 1.6;

  constexpr double a0 = 3.3871328727963666080e0, a1 = 1.3314166789178437745e+2,
                   a2 = 1.9715909503065514427e+3, a3 = 1.3731693765509461125e+4,
                   a4 = 4.5921953931549871457e+4, a5 = 6.7265770927008700853e+4,
                   a6 = 3.3430575583588128105e+4, a7 = 2.5090809287301226727e+3;
  constexpr double b1 = 4.2313330701600911252e+1, b2 = 6.8718700749205790830e+2,
                   b3 = 5.3941960214247511077e+3, b4 = 2.1213794301586595867e+4,
                   b5 = 3.9307895800092710610e+4, b6 = 2.8729085735721942674e+4,
                   b7 = 5.2264952788528545610e+3;

  constexpr double c0 = 1.42343711074968357734e0, c1 = 4.63033784615654529590e0,
                   c2 = 5.76949722146069140550e0, c3 = 3.64784832476320460504e0,
                   c4 = 1.27045825245236838258e0, c5 = 2.41780725177450611770e-1,
                   c6 = 2.27238449892691845833e-2, c7 = 7.74545014278341407640e-4;
  constexpr double d1 = 2.05319162663775882187e0, d2 = 1.67638483018380384940e0,
                   d3 = 6.89767334985100004550e-1, d4 = 1.48103976427480074590e-1,
                   d5 = 1.51986665636164571966e-2, d6 = 5.47593808499534494600e-4,
                   d7 = 1.05075007164441684324e-9;

  constexpr double e0 = 6.65790464350110377720e0, e1 = 5.46378491116411436990e0,
                   e2 = 1.78482653991729133580e0, e3 = 2.96560571828504891230e-1,
                   e4 = 2.65321895265761230930e-2, e5 = 1.24266094738807843860e-3,
                   e6 = 2.71155556874348757815e-5, e7 = 2.01033439929228813265e-7;
  constexpr double f1 = 5.99832206555887937690e-1, f2 = 1.36929880922735805310e-1,
                   f3 = 1.48753612908506148525e-2, f4 = 7.86869131145613259100e-4,
                   f5 = 1.84631831751005468180e-5, f6 = 1.42151175831644588870e-7,
                   f7 = 2.04426310338993978564e-15;

  const double q = p - 0.5;
  if (std::fabs(q) <= kSplit1) {
    const double r = kConst1 - q * q;
    return q * (((((((a7 * r + a6) * r + a5) * r + a4) * r + a3) * r + a2) * r + a1) * r + a0) /
           (((((((b7 * r + b6) * r + b5) * r + b4) * r + b3) * r + b2) * r + b1) * r + 1.0);
  }

  // Tail: the smaller of p and 1 − p. For p ≥ 1/2, 1 − p is exact in binary floating point
  // (Sterbenz: 1/2 ≤ p ≤ 2), so no precision is lost for p close to 1.
  double r = (q < 0.0) ? p : 1.0 - p;
  if (!(r > 0.0)) {
    // Outside the open interval (0, 1): the limits at the ends, NaN beyond them or for NaN.
    if (p == 0.0) return -std::numeric_limits<double>::infinity();
    if (p == 1.0) return std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  r = std::sqrt(-std::log(r));
  double x;
  if (r <= kSplit2) {
    r -= kConst2;
    x = (((((((c7 * r + c6) * r + c5) * r + c4) * r + c3) * r + c2) * r + c1) * r + c0) /
        (((((((d7 * r + d6) * r + d5) * r + d4) * r + d3) * r + d2) * r + d1) * r + 1.0);
  } else {
    r -= kSplit2;
    x = (((((((e7 * r + e6) * r + e5) * r + e4) * r + e3) * r + e2) * r + e1) * r + e0) /
        (((((((f7 * r + f6) * r + f5) * r + f4) * r + f3) * r + f2) * r + f1) * r + 1.0);
  }
  return (q < 0.0) ? -x : x;
}

}  // namespace navmc
