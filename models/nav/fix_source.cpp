#include "nav/fix_source.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace navmc::nav {
namespace {

void require_tau(double tau_s, const char* field) {
  require(!std::isnan(tau_s) && tau_s >= 0.0, field, tau_s,
          "must be >= 0 (0 = white noise, inf = random constant)");
}

const GaussMarkovFixConfig& validated(const GaussMarkovFixConfig& cfg) {
  cfg.validate();
  return cfg;
}

}  // namespace

void GaussMarkovFixConfig::validate() const {
  require_sigma3(sigma_pos_m, "sigma_pos_m");
  require_sigma3(sigma_vel_mps, "sigma_vel_mps");
  require_tau(tau_pos_s, "tau_pos_s");
  require_tau(tau_vel_s, "tau_vel_s");
  (void)period_from_rate_hz(rate_hz, "rate_hz");
}

GaussMarkovFixSource::GaussMarkovFixSource(const GaussMarkovFixConfig& cfg, std::uint64_t seed,
                                           std::uint64_t run, std::uint32_t instance)
    : cfg_(validated(cfg)),
      period_(period_from_rate_hz(cfg.rate_hz, "rate_hz")),
      pos_stream_(StreamKey{seed, run, StreamSource::gnss_pseudorange, instance}),
      vel_stream_(StreamKey{seed, run, StreamSource::gnss_doppler, instance}),
      pos_err_(cfg.sigma_pos_m, cfg.tau_pos_s, to_seconds(period_), "position_error"),
      vel_err_(cfg.sigma_vel_mps, cfg.tau_vel_s, to_seconds(period_), "velocity_error") {}

GnssFix GaussMarkovFixSource::fix(Ticks t, const earth::Lla& true_pos, const Vec3& true_v_n) {
  GnssFix f;
  f.t = t;
  f.pos = earth::lla_plus_ned(true_pos, pos_err_.next(pos_stream_));
  f.v_n = true_v_n + vel_err_.next(vel_stream_);
  f.sigma_pos_n = cfg_.sigma_pos_m;
  f.sigma_vel_n = cfg_.sigma_vel_mps;
  f.num_sats = 0;  // not modelled by this source
  f.valid = true;
  return f;
}

}  // namespace navmc::nav
