#include "imu/error_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/attitude.hpp"
#include "core/error.hpp"

namespace navmc::imu {
namespace {

constexpr double kGmPerDecadeVariance = 2.302585092994045684 / std::numbers::pi;  // ln(10)/π
constexpr double kUpdatesPerCorrelationTime = 50.0;  // M·dt <= T/50

void require_nonneg(const std::string& field, double v) {
  require(std::isfinite(v) && v >= 0.0, field, v, "must be finite and >= 0");
}

Vec3 draw3(RandomStream& s, double sigma) {
  const double x = s.normal(), y = s.normal(), z = s.normal();
  return sigma * Vec3(x, y, z);
}

/// C_m N (I + S + X) from draws in a fixed order (all terms are drawn even when their σ
/// is zero, so enabling one term never changes another's values).
Mat3 draw_linear_errors(RandomStream& s, const TriadErrorConfig& c, Vec3& misalignment, Vec3& scale) {
  misalignment = draw3(s, c.misalignment_rad);
  const Vec3 no = draw3(s, c.non_orthogonality_rad);
  scale = draw3(s, c.scale_factor);
  Mat3 X = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) X(i, j) = c.cross_coupling * s.normal();
    }
  }
  // eq. 19: C_m = QuaternionToDCM(cos(½|θ|), θ/|θ| sin(½|θ|))
  const Mat3 C_m = att::dcm_from_quat(att::quat_from_rotvec(misalignment));
  Mat3 N = Mat3::Identity();
  N(1, 0) = no.x();
  N(2, 0) = no.y();
  N(2, 1) = no.z();
  // eq. 20: C_s = I + diag(s)
  const Mat3 C_s = Mat3::Identity() + Mat3(scale.asDiagonal()) + X;
  return C_m * N * C_s;
}

}  // namespace

void TriadErrorConfig::validate(const std::string& p, double dt) const {
  require_nonneg(p + ".noise_density", noise_density);
  require_nonneg(p + ".bias_instability", bias_instability);
  require_nonneg(p + ".bias_repeatability", bias_repeatability);
  require_nonneg(p + ".rate_random_walk", rate_random_walk);
  require_nonneg(p + ".scale_factor", scale_factor);
  require_nonneg(p + ".cross_coupling", cross_coupling);
  require_nonneg(p + ".non_orthogonality_rad", non_orthogonality_rad);
  require_nonneg(p + ".misalignment_rad", misalignment_rad);
  require_nonneg(p + ".quantization", quantization);
  require(scale_factor < 0.5, p + ".scale_factor", scale_factor, "must be < 0.5 (a small error)");
  require(misalignment_rad < 0.5, p + ".misalignment_rad", misalignment_rad, "must be < 0.5 rad (a small angle)");
  require(std::isfinite(flicker_tau_min_s) && flicker_tau_min_s >= 10.0 * dt, p + ".flicker_tau_min_s",
          flicker_tau_min_s,
          ("must be at least 10 sample intervals (" + to_error_string(10.0 * dt) +
           " s at this rate) for the flicker band to be representable").c_str());
  require(std::isfinite(flicker_tau_max_s) && flicker_tau_max_s > flicker_tau_min_s, p + ".flicker_tau_max_s",
          flicker_tau_max_s, "must be greater than flicker_tau_min_s");
  require(flicker_tau_max_s <= 1e12 * flicker_tau_min_s, p + ".flicker_tau_max_s", flicker_tau_max_s,
          "must be within 12 decades of flicker_tau_min_s");
}

void ImuErrorConfig::validate(double dt) const {
  require(std::isfinite(dt) && dt > 0.0, "dt", dt, "must be a positive sample interval");
  gyro.validate("gyro", dt);
  accel.validate("accel", dt);
  require_nonneg("gyro_g_sensitivity", gyro_g_sensitivity);
}

namespace {

int component_count(double tau_min_s, double tau_max_s) {
  const double decades = std::log10(100.0 * tau_max_s / tau_min_s);
  return std::min(static_cast<int>(std::floor(decades + 1e-9)) + 1, FlickerGenerator::kMaxComponents);
}

double component_tau(double tau_min_s, int i) { return tau_min_s / 10.0 * std::pow(10.0, i); }

}  // namespace

int flicker_components(const TriadErrorConfig& c) {
  return c.bias_instability > 0.0 ? component_count(c.flicker_tau_min_s, c.flicker_tau_max_s) : 0;
}

double flicker_variance(const TriadErrorConfig& c) {
  return flicker_components(c) * c.bias_instability * c.bias_instability * kGmPerDecadeVariance;
}

double flicker_change_variance(const TriadErrorConfig& c, double T_s) {
  const double var_i = c.bias_instability * c.bias_instability * kGmPerDecadeVariance;
  double d = 0.0;
  for (int i = 0; i < flicker_components(c); ++i) d += 2.0 * var_i * -std::expm1(-T_s / component_tau(c.flicker_tau_min_s, i));
  return d;
}

double flicker_variance(const TriadErrorConfig& c, double tau_from_s) {
  if (tau_from_s <= 0.0) return flicker_variance(c);  // the whole bank, to the bit
  const double var_i = c.bias_instability * c.bias_instability * kGmPerDecadeVariance;
  double v = 0.0;
  for (int i = 0; i < flicker_components(c); ++i) {
    if (component_tau(c.flicker_tau_min_s, i) >= tau_from_s) v += var_i;
  }
  return v;
}

double flicker_change_variance(const TriadErrorConfig& c, double T_s, double tau_from_s) {
  const double var_i = c.bias_instability * c.bias_instability * kGmPerDecadeVariance;
  double d = 0.0;
  for (int i = 0; i < flicker_components(c); ++i) {
    const double tau = component_tau(c.flicker_tau_min_s, i);
    if (tau >= tau_from_s) d += 2.0 * var_i * -std::expm1(-T_s / tau);
  }
  return d;
}

double flicker_white_psd(const TriadErrorConfig& c, double tau_below_s) {
  const double var_i = c.bias_instability * c.bias_instability * kGmPerDecadeVariance;
  double q = 0.0;
  for (int i = 0; i < flicker_components(c); ++i) {
    const double tau = component_tau(c.flicker_tau_min_s, i);
    if (tau < tau_below_s) q += 2.0 * var_i * tau;
  }
  return q;
}

FlickerGenerator::FlickerGenerator(double B, double tau_min_s, double tau_max_s, double dt, RandomStream& s) {
  if (!(B > 0.0)) return;  // no flicker: n_ = 0
  n_ = component_count(tau_min_s, tau_max_s);
  const double sigma = B * std::sqrt(kGmPerDecadeVariance);
  for (int i = 0; i < n_; ++i) {
    T_[i] = component_tau(tau_min_s, i);
    sigma_[i] = sigma;
    std::uint64_t M = 1;
    while (2.0 * static_cast<double>(M) * dt <= T_[i] / kUpdatesPerCorrelationTime && M < (std::uint64_t{1} << 40)) {
      M *= 2;
    }
    M_[i] = M;
    phi_[i] = std::exp(-static_cast<double>(M) * dt / T_[i]);
    q_[i] = sigma * std::sqrt(1.0 - phi_[i] * phi_[i]);
    a_[i] = sigma * s.normal();                    // stationary start
    b_[i] = phi_[i] * a_[i] + q_[i] * s.normal();  // value at the next update point
    s_[i] = (b_[i] - a_[i]) / static_cast<double>(M);
  }
  resync();
}

void FlickerGenerator::resync() {
  value_ = 0.0;
  slope_ = 0.0;
  for (int i = 0; i < n_; ++i) {
    const auto j = static_cast<double>(sample_ & (M_[i] - 1));  // samples since the last update
    value_ += a_[i] + s_[i] * j;
    slope_ += s_[i];
  }
}

double FlickerGenerator::next(RandomStream& s) {
  if (n_ == 0) return 0.0;
  current_ = value_;
  ++sample_;
  value_ += slope_;
  // Components whose update point this is: M_ is ascending and a power of two, so the
  // first one that is not due ends the scan (on average < 2 components a sample).
  // At its update point a component's interpolated value has reached b (to rounding), so
  // only the slope changes.
  for (int i = 0; i < n_ && (sample_ & (M_[i] - 1)) == 0; ++i) {
    s_prev_[i] = s_[i];
    a_[i] = b_[i];
    b_[i] = phi_[i] * b_[i] + q_[i] * s.normal();
    const double s_new = (b_[i] - a_[i]) / static_cast<double>(M_[i]);
    slope_ += s_new - s_[i];
    s_[i] = s_new;
  }
  // Exact recomputation every 1024 samples bounds the incremental sums' rounding.
  if ((sample_ & 1023) == 0) resync();
  return current_;
}

double FlickerGenerator::current_below(double tau_s) const {
  if (sample_ == 0) return 0.0;
  double v = 0.0;
  for (int i = 0; i < n_ && T_[i] < tau_s; ++i) {  // T_ ascends with M_
    const std::uint64_t mask = M_[i] - 1;
    // The last next() returned sample n = sample_ − 1. A component updated at sample_ has moved
    // a_ to the next segment's start (the value at sample_): n was its old segment's last sample.
    v += (sample_ & mask) == 0 ? a_[i] - s_prev_[i] : a_[i] + s_[i] * static_cast<double>((sample_ - 1) & mask);
  }
  return v;
}

ImuErrorModel::ImuErrorModel(const ImuErrorConfig& cfg, std::uint64_t seed, std::uint64_t run,
                             std::uint32_t instance, Ticks period)
    : cfg_(cfg),
      dt_(to_seconds(period)),
      sqrt_dt_(std::sqrt(dt_)),
      gyro_noise_({seed, run, StreamSource::gyro_noise, instance}),
      accel_noise_({seed, run, StreamSource::accel_noise, instance}),
      gyro_bi_({seed, run, StreamSource::gyro_bias_instability, instance}),
      accel_bi_({seed, run, StreamSource::accel_bias_instability, instance}),
      gyro_rrw_({seed, run, StreamSource::gyro_rate_random_walk, instance}),
      accel_rrw_({seed, run, StreamSource::accel_rate_random_walk, instance}) {
  require(period > 0, "period_ns", period, "must be positive");
  cfg_.validate(dt_);
  RandomStream g_on({seed, run, StreamSource::gyro_turn_on, instance});
  RandomStream a_on({seed, run, StreamSource::accel_turn_on, instance});
  turn_on_.M_g = draw_linear_errors(g_on, cfg_.gyro, turn_on_.misalignment_g_rad, turn_on_.scale_factor_g);
  turn_on_.bias_repeatability_g = draw3(g_on, cfg_.gyro.bias_repeatability);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) turn_on_.G(i, j) = cfg_.gyro_g_sensitivity * g_on.normal();
  }
  turn_on_.M_a = draw_linear_errors(a_on, cfg_.accel, turn_on_.misalignment_a_rad, turn_on_.scale_factor_a);
  turn_on_.bias_repeatability_a = draw3(a_on, cfg_.accel.bias_repeatability);
  for (int i = 0; i < 3; ++i) {
    flicker_g_[i] = FlickerGenerator(cfg_.gyro.bias_instability, cfg_.gyro.flicker_tau_min_s,
                                     cfg_.gyro.flicker_tau_max_s, dt_, gyro_bi_);
    flicker_a_[i] = FlickerGenerator(cfg_.accel.bias_instability, cfg_.accel.flicker_tau_min_s,
                                     cfg_.accel.flicker_tau_max_s, dt_, accel_bi_);
  }
}

namespace {

/// One triad: linear errors, bias, white noise and rate random walk for one sample.
/// `bias` returns the total bias applied.
inline Vec3 triad(const Mat3& M, const Vec3& x_true, const Vec3& bias_const, std::array<FlickerGenerator, 3>& flicker,
                  RandomStream& bi_stream, Vec3& rrw, RandomStream& rrw_stream, double K, double density,
                  RandomStream& noise_stream, double dt, double sqrt_dt, Vec3& bias) {
  bias = bias_const + rrw;
  for (int i = 0; i < 3; ++i) bias[i] += flicker[i].next(bi_stream);
  Vec3 out = M * x_true + bias * dt;
  if (density > 0.0) {
    const double s = density * sqrt_dt;
    for (int i = 0; i < 3; ++i) out[i] += s * noise_stream.normal();
  }
  if (K > 0.0) {
    const double s = K * sqrt_dt;
    for (int i = 0; i < 3; ++i) rrw[i] += s * rrw_stream.normal();
  }
  return out;
}

inline void quantize(Vec3& x, Vec3& residual, double lsb) {
  for (int i = 0; i < 3; ++i) {
    const double acc = x[i] + residual[i];
    const double q = lsb * std::nearbyint(acc / lsb);
    residual[i] = acc - q;
    x[i] = q;
  }
}

}  // namespace

ImuIncrement ImuErrorModel::apply(const ImuIncrement& truth) {
  ImuIncrement out;
  Vec3 gyro_const = turn_on_.bias_repeatability_g;
  if (cfg_.gyro_g_sensitivity > 0.0) gyro_const += turn_on_.G * (truth.dv_ib_b / dt_);
  out.dtheta_ib_b = triad(turn_on_.M_g, truth.dtheta_ib_b, gyro_const, flicker_g_, gyro_bi_, rrw_g_, gyro_rrw_,
                          cfg_.gyro.rate_random_walk, cfg_.gyro.noise_density, gyro_noise_, dt_, sqrt_dt_, bias_g_);
  out.dv_ib_b = triad(turn_on_.M_a, truth.dv_ib_b, turn_on_.bias_repeatability_a, flicker_a_, accel_bi_, rrw_a_,
                      accel_rrw_, cfg_.accel.rate_random_walk, cfg_.accel.noise_density, accel_noise_, dt_, sqrt_dt_,
                      bias_a_);
  if (cfg_.gyro.quantization > 0.0) quantize(out.dtheta_ib_b, quant_res_g_, cfg_.gyro.quantization * dt_);
  if (cfg_.accel.quantization > 0.0) quantize(out.dv_ib_b, quant_res_a_, cfg_.accel.quantization * dt_);
  return out;
}

Vec3 ImuErrorModel::gyro_flicker_below(double tau_s) const {
  return {flicker_g_[0].current_below(tau_s), flicker_g_[1].current_below(tau_s), flicker_g_[2].current_below(tau_s)};
}

Vec3 ImuErrorModel::accel_flicker_below(double tau_s) const {
  return {flicker_a_[0].current_below(tau_s), flicker_a_[1].current_below(tau_s), flicker_a_[2].current_below(tau_s)};
}

}  // namespace navmc::imu
