#pragma once
/// @file random.hpp
/// Counter-based random streams. Every noise source of a run draws from its own stream,
/// keyed by (campaign seed, run index, source, instance): a run's numbers depend only on
/// that key, never on the thread, the scheduling order or which other runs were executed.
///
/// Generator: Philox4x64-10 (Salmon, Moraes, Dror & Shaw, "Parallel random numbers: as
/// easy as 1, 2, 3", SC'11; Random123). Key = (seed, run); counter = (draw block,
/// source << 32 | instance, 0, 0). Each block gives four 64-bit words.
/// Uniforms: the top 53 bits of a word, mapped to the open interval (0, 1).
/// Normals: the 256-layer ziggurat of Marsaglia & Tsang, "The ziggurat method for generating
/// random variables", J. Stat. Softw. 5(8) 2000, in the form of Doornik, "An improved
/// ziggurat method to generate normal random samples" (2005), on one 64-bit word per
/// attempt (~1.01 words per normal, ~3 ns). It is the project's own: std::normal_distribution
/// differs between standard libraries; this depends only on the stream and on sqrt/log/exp.
/// normal_quantile() (Wichura, "Algorithm AS 241: The percentage points of the normal
/// distribution", Appl. Statist. 37 (1988) 477–484, PPND16, relative accuracy ~1e-16) is
/// the inverse CDF for callers that need a normal as a monotone function of one uniform
/// (Latin hypercube sampling, antithetic pairs).

#include <array>
#include <cstddef>
#include <cstdint>

namespace navmc {

/// The noise sources of a run. Values are part of the results format (a stream's key is
/// stored with the run): append new ones, never renumber.
enum class StreamSource : std::uint32_t {
  dispersion_sampling = 1,
  gyro_noise = 2,              ///< angle random walk
  accel_noise = 3,             ///< velocity random walk
  gyro_bias_instability = 4,   ///< flicker bias
  accel_bias_instability = 5,
  gyro_rate_random_walk = 6,
  accel_rate_random_walk = 7,
  gyro_turn_on = 8,            ///< per-run constants: bias repeatability, scale factor, misalignment
  accel_turn_on = 9,
  gnss_pseudorange = 10,
  gnss_doppler = 11,
  receiver_clock = 12,
  wind = 13,
  vibration = 14,
  egi_errors = 15,
  filter_init = 16,
};

/// Identifies one stream.
struct StreamKey {
  std::uint64_t seed = 0;          ///< campaign seed
  std::uint64_t run = 0;           ///< run index
  StreamSource source = StreamSource::dispersion_sampling;
  std::uint32_t instance = 0;      ///< which unit of that source (0 = EGI IMU, 1 = radar IMU, ...)
};

class RandomStream {
 public:
  explicit RandomStream(const StreamKey& key);

  /// 64 random bits.
  std::uint64_t next_u64();
  /// Uniform on the open interval (0, 1), 53-bit resolution.
  double uniform();
  /// Standard normal N(0, 1) (ziggurat; consumes one 64-bit word ~99 % of the time).
  double normal();

  const StreamKey& key() const { return key_; }
  /// Number of 64-bit words drawn so far.
  std::uint64_t words_drawn() const { return block_ * 4 - (4 - next_); }

 private:
  void refill();

  StreamKey key_;
  std::uint64_t block_ = 0;               ///< next counter block to generate
  std::array<std::uint64_t, 4> buf_{};    ///< current block's words
  int next_ = 4;                          ///< index of the next unused word in buf_
};

/// The standard normal quantile Φ⁻¹(p) for p in (0, 1) (AS 241 PPND16).
double normal_quantile(double p);

}  // namespace navmc
