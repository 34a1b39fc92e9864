#include "nav/egi_statistical.hpp"

#include <cmath>
#include <string>

#include "core/attitude.hpp"
#include "core/error.hpp"

namespace navmc::nav {
namespace {

const StatisticalEgiConfig& validated(const StatisticalEgiConfig& cfg) {
  cfg.validate();
  return cfg;
}

}  // namespace

void StatisticalEgiConfig::validate() const {
  require_sigma3(sigma_pos_m, "sigma_pos_m");
  require_sigma3(sigma_vel_mps, "sigma_vel_mps");
  require_sigma3(sigma_att_rad, "sigma_att_rad");
  for (int i = 0; i < 3; ++i) {
    // The attitude error is a rotation vector: keep it a small angle so that
    // "σ per axis" keeps its meaning (and rotvec(q_out ⊗ q_true⁻¹) recovers it).
    require(sigma_att_rad[i] <= 0.1, "sigma_att_rad[" + std::to_string(i) + "]", sigma_att_rad[i],
            "must be <= 0.1 rad (a small attitude error)");
  }
  require(!std::isnan(tau_s) && tau_s >= 0.0, "tau_s", tau_s,
          "must be >= 0 (0 = white noise, inf = random constant)");
  (void)period_from_rate_hz(rate_hz, "rate_hz");
}

StatisticalEgi::StatisticalEgi(const StatisticalEgiConfig& cfg, std::uint64_t seed, std::uint64_t run)
    : cfg_(validated(cfg)),
      period_(period_from_rate_hz(cfg.rate_hz, "rate_hz")),
      pos_stream_(StreamKey{seed, run, StreamSource::egi_errors, 0}),
      vel_stream_(StreamKey{seed, run, StreamSource::egi_errors, 1}),
      att_stream_(StreamKey{seed, run, StreamSource::egi_errors, 2}),
      pos_err_(cfg.sigma_pos_m, cfg.tau_s, to_seconds(period_), "position_error"),
      vel_err_(cfg.sigma_vel_mps, cfg.tau_s, to_seconds(period_), "velocity_error"),
      att_err_(cfg.sigma_att_rad, cfg.tau_s, to_seconds(period_), "attitude_error") {}

EgiOutput StatisticalEgi::measure(Ticks t, const earth::Pva& truth) {
  EgiOutput out;
  out.t = t;
  out.pva.pos = earth::lla_plus_ned(truth.pos, pos_err_.next(pos_stream_));
  out.pva.v_eb_n = truth.v_eb_n + vel_err_.next(vel_stream_);
  // estimate = exp(δψ_n) ⊗ truth: the error rotates the NED side (left).
  out.pva.q_b_n = (att::quat_from_rotvec(att_err_.next(att_stream_)) * truth.q_b_n).normalized();
  out.sigma_pos_n = cfg_.sigma_pos_m;
  out.sigma_vel_n = cfg_.sigma_vel_mps;
  out.sigma_att_n = cfg_.sigma_att_rad;
  return out;
}

}  // namespace navmc::nav
