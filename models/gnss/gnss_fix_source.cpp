#include "gnss/gnss_fix_source.hpp"

#include "core/error.hpp"

namespace navmc::gnss {

SatelliteFixSource::SatelliteFixSource(const GnssReceiverConfig& truth_cfg, const PvtConfig& pvt_cfg,
                                       std::shared_ptr<const SatelliteSource> truth,
                                       std::shared_ptr<const SatelliteSource> receiver_ephemeris, GpsTime epoch,
                                       std::uint64_t seed, std::uint64_t run, std::uint32_t instance,
                                       GnssEventSchedule events)
    : gen_(truth_cfg, std::move(truth), seed, run, instance),
      pvt_(pvt_cfg),
      receiver_(std::move(receiver_ephemeris)),
      epoch_(epoch),
      period_(period_from_rate_hz(truth_cfg.rate_hz, "rate_hz")),
      events_(std::move(events)) {
  pvt_.assumed.validate();
  if (!receiver_) throw ConfigError("constellation", "(none)", "the receiver needs an ephemeris source");
}

GnssFix SatelliteFixSource::fix(Ticks t, const earth::Lla& true_pos, const Vec3& true_v_n) {
  const Vec3 r_e = earth::ecef_from_lla(true_pos);
  const Vec3 v_e = earth::C_n_e(true_pos.lat, true_pos.lon) * true_v_n;
  const ObservationEpoch& generated = gen_.generate(GpsTime{epoch_.ns + t}, r_e, v_e);
  last_epoch_ = &generated;
  if (!events_.empty()) {  // the events edit a copy: the generator's epoch stays the world's
    edited_ = generated;
    events_.apply(to_seconds(t), edited_);
    last_epoch_ = &edited_;
  }
  last_ = solve_pvt(*last_epoch_, *receiver_, pvt_, last_r_);
  GnssFix f;
  f.t = t;
  f.num_sats = last_.num_sats;
  for (int i = 0; i < last_epoch_->count; ++i) {
    f.satellites |= std::uint64_t{1} << last_epoch_->obs[static_cast<std::size_t>(i)].prn;
  }
  f.valid = last_.valid();
  if (!f.valid) {
    last_r_.reset();
    return f;
  }
  last_r_ = last_.r_eb_e + last_.v_eb_e * to_seconds(period_);  // where the next fix should start
  f.pos = earth::lla_from_ecef(last_.r_eb_e);
  f.v_n = earth::C_e_n(f.pos.lat, f.pos.lon) * last_.v_eb_e;
  f.sigma_pos_n = last_.P_pos_n.diagonal().cwiseSqrt();
  f.sigma_vel_n = last_.P_vel_n.diagonal().cwiseSqrt();
  f.pdop = last_.dops.pdop;
  return f;
}

GnssFix SatelliteFixSource::correlated_fix() {
  GnssFix f;
  if (last_epoch_ == nullptr || !last_.valid()) return f;
  correlated_ = *last_epoch_;
  for (int i = 0; i < correlated_.count; ++i) {
    Observation& o = correlated_.obs[static_cast<std::size_t>(i)];
    const double white_range = o.error_m - gen_.range_markov_m(o.prn);  // ε_mp + ε_n
    o.pseudorange_m -= white_range;
    o.error_m -= white_range;
    const double white_rate = o.rate_error_mps - gen_.rate_common_mps();  // w_s
    o.range_rate_mps -= white_rate;
    o.rate_error_mps -= white_rate;
    o.doppler_hz = -o.range_rate_mps * kL1Frequency_Hz / kSpeedOfLight_mps;
  }
  const PvtSolution s = solve_pvt(correlated_, *receiver_, pvt_, last_.r_eb_e);
  f.valid = s.valid();
  if (!f.valid) return f;
  f.t = last_epoch_->t.ns - epoch_.ns;  // run time of the epoch
  f.num_sats = s.num_sats;
  f.pos = earth::lla_from_ecef(s.r_eb_e);
  f.v_n = earth::C_e_n(f.pos.lat, f.pos.lon) * s.v_eb_e;
  return f;
}

}  // namespace navmc::gnss
