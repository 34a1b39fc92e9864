#pragma once
/// @file error_model.hpp
/// IMU error model for a gyro triad and an accelerometer triad, applied to the
/// error-free increments of the inverse INS (paper §2.2, eq. 18–20):
///
///   Δθ_meas = C_m,g · N_g · (I + S_g + X_g) · Δθ_true + (b_g + G f_ib_b) dt + n_g,
///   Δv_meas = C_m,a · N_a · (I + S_a + X_a) · Δv_true + b_a dt + n_a,
///
/// then quantized (residual carried, so nothing is lost over time). Per triad:
///  - C_m  misalignment: a small rotation from a rotation vector θ_m drawn per run,
///         quaternion → DCM exactly as eq. 19 (cos ½θ, θ/|θ| sin ½θ);
///  - N    non-orthogonality: sensitive axes tilted towards the others (lower-triangular
///         small-angle matrix, x defines the frame, y lies in the x–y plane);
///  - S    scale factor: diag(s1, s2, s3), eq. 20; X cross-coupling: off-diagonal terms;
///  - b    bias = repeatability (constant per run, "turn-on") + bias instability (flicker)
///         + rate random walk;
///  - n    white noise: angle / velocity random walk with density N, per-sample σ of the
///         increment N·√dt (of the rate Δθ/dt: N/√dt);
///  - G    g-sensitive gyro bias (3×3 per run), driven by the true specific force.
///
/// Bias instability is flicker (1/f) noise, S(f) = B²/(2π f) across a band of τ, generated
/// as a documented sum of first-order Gauss–Markov processes: one per decade of correlation
/// time from τ_min/10 to 10·τ_max, each with variance σ_i² = B² ln(10)/π (which makes the
/// sum's PSD ≈ B²/(2πf): ∫ 2σ²T/(1+(2πfT)²) d(ln T)/ln r = σ²/(2 f ln r)). Its overlapping
/// Allan deviation is the IEEE Std 952 floor 0.664·B within ±2.5 % over [τ_min, τ_max]
/// (analytic sum of the GM Allan variances; tests/imu/imu_error_test.cpp measures it). Each
/// component is advanced exactly (φ = e^{−h/T}, q = σ√(1−φ²)) every M samples, with
/// M = the largest power of two with M·dt ≤ T/50, and linearly interpolated in between, so
/// the whole flicker generator costs ~1.6 normal variates per sample per axis.
///
/// Every source has its own random stream (StreamSource::gyro_noise, …, keyed by seed,
/// run and the IMU's instance number): the model is a pure function of
/// (config, streams, input).

#include <array>
#include <cstdint>
#include <string>

#include "core/random.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "messages/messages.hpp"

namespace navmc::imu {

/// Error parameters of one sensor triad, SI units, 1σ per axis. Units below are for the
/// gyros; for the accelerometers read m/s for rad and m/s² for rad/s.
struct TriadErrorConfig {
  double noise_density = 0.0;          ///< [rad/√s] ARW (= rad/s/√Hz); accel VRW [m/s/√s]
  double bias_instability = 0.0;       ///< [rad/s] IEEE 952 coefficient B (ADEV floor 0.664·B)
  double flicker_tau_min_s = 1.0;      ///< [s] lower end of the flat ADEV band
  double flicker_tau_max_s = 1.0e4;    ///< [s] upper end of the flat ADEV band
  double bias_repeatability = 0.0;     ///< [rad/s] turn-on bias, drawn once per run
  double rate_random_walk = 0.0;       ///< [rad/s/√s] K (ADEV K·√(τ/3))
  double scale_factor = 0.0;           ///< [-] diagonal scale-factor error, drawn per run
  double cross_coupling = 0.0;         ///< [-] off-diagonal cross-axis sensitivity, drawn per run
  double non_orthogonality_rad = 0.0;  ///< [rad] axis non-orthogonality angles, drawn per run
  double misalignment_rad = 0.0;       ///< [rad] mounting rotation vector per axis, drawn per run
  double quantization = 0.0;           ///< [rad/s] output LSB as a rate (increment LSB = q·dt); 0 = none

  /// Throws ConfigError naming `prefix.field`, the value and the rule. `dt` is the sample
  /// interval the triad will run at (the flicker band must be representable).
  void validate(const std::string& prefix, double dt) const;
};

struct ImuErrorConfig {
  TriadErrorConfig gyro;
  TriadErrorConfig accel;
  double gyro_g_sensitivity = 0.0;  ///< [rad/s per m/s²] σ of each element of G, drawn per run

  void validate(double dt) const;
};

/// The constants one run draws at turn-on.
struct TurnOnErrors {
  Mat3 M_g = Mat3::Identity();             ///< [-] gyro linear error C_m N (I + S + X)
  Mat3 M_a = Mat3::Identity();             ///< [-] accelerometer linear error
  Vec3 scale_factor_g = Vec3::Zero();      ///< [-] diag of S_g
  Vec3 scale_factor_a = Vec3::Zero();      ///< [-] diag of S_a
  Vec3 misalignment_g_rad = Vec3::Zero();  ///< [rad] rotation vector of C_m,g
  Vec3 misalignment_a_rad = Vec3::Zero();  ///< [rad] rotation vector of C_m,a
  Vec3 bias_repeatability_g = Vec3::Zero();  ///< [rad/s]
  Vec3 bias_repeatability_a = Vec3::Zero();  ///< [m/s²]
  Mat3 G = Mat3::Zero();                   ///< [rad/s per m/s²] g-sensitivity
};

/// The law of the flicker components FlickerGenerator draws for a triad's axis (its band and B):
/// the number of Gauss–Markov components (the i-th's correlation time τ_i = τ_min/10 · 10^i),
/// their stationary variance Σσ_i², and the structure function D(T) = E[(b(t+T) − b(t))²] =
/// Σ 2σ_i²(1 − e^{−T/τ_i}) (≈ 2σ_i² per decade of τ_i below T: the 1/f law's logarithmic growth).
int flicker_components(const TriadErrorConfig& c);
double flicker_variance(const TriadErrorConfig& c);
double flicker_change_variance(const TriadErrorConfig& c, double T_s);
/// The same over the components whose τ_i is at least `tau_from_s` (the slow part of a split
/// model: the rest taken for white noise), and the white-noise PSD Σ 2σ_i²τ_i of those below
/// it (a Gauss–Markov process's PSD below its corner frequency: what it looks like over spans
/// much longer than its τ).
double flicker_variance(const TriadErrorConfig& c, double tau_from_s);
double flicker_change_variance(const TriadErrorConfig& c, double T_s, double tau_from_s);
double flicker_white_psd(const TriadErrorConfig& c, double tau_below_s);

/// Flicker (1/f) noise on one axis as a sum of Gauss–Markov processes (see the file notes).
class FlickerGenerator {
 public:
  static constexpr int kMaxComponents = 16;

  FlickerGenerator() = default;
  /// B [unit/s-rate], band [τ_min, τ_max] [s], sample interval dt [s]; draws the stationary
  /// initial state from `stream`.
  FlickerGenerator(double B, double tau_min_s, double tau_max_s, double dt, RandomStream& stream);

  /// The flicker value for the current sample; advances one sample.
  double next(RandomStream& stream);
  /// The value returned by the last next() (0 before the first).
  double current() const { return current_; }
  /// The share of current() from the components whose τ_i is below `tau_s` (0 before the first
  /// next()): what a model taking them for white noise leaves out of its bias state.
  double current_below(double tau_s) const;

  int components() const { return n_; }
  double correlation_time_s(int i) const { return T_[i]; }
  double component_sigma(int i) const { return sigma_[i]; }
  int update_interval(int i) const { return static_cast<int>(M_[i]); }

 private:
  /// Recomputes value_ and slope_ from the components (bounds rounding drift).
  void resync();

  int n_ = 0;                 ///< components, sorted by update interval (ascending)
  std::uint64_t sample_ = 0;  ///< samples generated
  double current_ = 0.0;      ///< value returned by the last next()
  double value_ = 0.0;        ///< Σ of the interpolated components at the next sample
  double slope_ = 0.0;        ///< Σ of their per-sample slopes
  std::array<double, kMaxComponents> T_{}, sigma_{}, phi_{}, q_{}, a_{}, b_{}, s_{};
  std::array<double, kMaxComponents> s_prev_{};  ///< the slope before a component's last update
  std::array<std::uint64_t, kMaxComponents> M_{};  ///< update interval, a power of two
};

class ImuErrorModel {
 public:
  /// `instance` tells the IMUs of one run apart (0 = EGI IMU, 1 = radar IMU, ...).
  ImuErrorModel(const ImuErrorConfig& cfg, std::uint64_t seed, std::uint64_t run,
                std::uint32_t instance, Ticks period);

  /// The measured increments over one sample interval given the true ones.
  ImuIncrement apply(const ImuIncrement& truth);

  const TurnOnErrors& turn_on() const { return turn_on_; }
  /// [rad/s] total gyro bias in effect in the last sample (repeatability + instability +
  /// rate random walk + g-sensitivity).
  const Vec3& gyro_bias() const { return bias_g_; }
  /// [m/s²] total accelerometer bias in effect in the last sample.
  const Vec3& accel_bias() const { return bias_a_; }
  /// The part of gyro_bias() / accel_bias() from flicker components whose τ_i is below `tau_s`
  /// (FlickerGenerator::current_below): the bias a split model's state estimates is the total
  /// less this.
  Vec3 gyro_flicker_below(double tau_s) const;
  Vec3 accel_flicker_below(double tau_s) const;
  const ImuErrorConfig& config() const { return cfg_; }
  double dt() const { return dt_; }

 private:
  ImuErrorConfig cfg_;
  double dt_;
  double sqrt_dt_;
  TurnOnErrors turn_on_;
  RandomStream gyro_noise_, accel_noise_, gyro_bi_, accel_bi_, gyro_rrw_, accel_rrw_;
  std::array<FlickerGenerator, 3> flicker_g_, flicker_a_;
  Vec3 rrw_g_ = Vec3::Zero(), rrw_a_ = Vec3::Zero();
  Vec3 quant_res_g_ = Vec3::Zero(), quant_res_a_ = Vec3::Zero();
  Vec3 bias_g_ = Vec3::Zero(), bias_a_ = Vec3::Zero();
};

}  // namespace navmc::imu
