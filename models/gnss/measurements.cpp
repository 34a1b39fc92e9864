#include "gnss/measurements.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "gnss/ranging.hpp"

namespace navmc::gnss {
namespace {

/// φ and √(1 − φ²) of a unit-variance first-order Gauss–Markov sampled every dt.
void gm_coefficients(double tau_s, double dt_s, double& phi, double& drive) {
  if (tau_s == 0.0) {
    phi = 0.0;
    drive = 1.0;
  } else if (std::isinf(tau_s)) {
    phi = 1.0;
    drive = 0.0;
  } else {
    phi = std::exp(-dt_s / tau_s);
    drive = std::sqrt(-std::expm1(-2.0 * dt_s / tau_s));
  }
}

void require_sigma(double v, const char* field) {
  require(std::isfinite(v) && v >= 0.0, field, v, "must be finite and >= 0");
}
void require_tau(double v, const char* field) {
  require(!std::isnan(v) && v >= 0.0, field, v, "must be >= 0 (0 = white noise, inf = random constant)");
}

/// [rad] satellites this far below the mask at t − τ0 are skipped before the transit-time solution.
constexpr double kVisibilityMargin_rad = 0.01;

/// [rad/s] a bound on how fast a GPS satellite's elevation can change for a receiver moving
/// at up to Mach 3: the satellite's angular rate seen from the ground (< 2e-4 rad/s: 3.9 km/s
/// across 20,000 km) plus the Earth's rotation (7.3e-5 rad/s) plus the local vertical's
/// rotation for the receiver (1 km/s / 6371 km = 1.6e-4 rad/s), rounded up.
constexpr double kMaxElevationRate_rps = 5e-4;

}  // namespace

GnssErrorBudget GnssErrorBudget::preset(const std::string& name) {
  GnssErrorBudget b;
  if (name == "paper") return b;
  if (name == "sps_l1") {
    b.pr_markov_sigma_m = 3.5;
    b.pr_markov_tau_s = 1800.0;
    b.pr_noise_sigma_m = 0.3;
    b.multipath_sigma_m = 0.4;
    b.multipath_tau_s = 30.0;
    b.prr_common_sigma_mps = 0.02;
    b.prr_common_tau_s = 30.0;
    b.prr_sat_sigma_mps = 0.03;
    return b;
  }
  if (name == "dual_frequency") {
    b.pr_markov_sigma_m = 1.0;
    b.pr_markov_tau_s = 1800.0;
    b.pr_noise_sigma_m = 0.6;
    b.multipath_sigma_m = 0.4;
    b.multipath_tau_s = 30.0;
    b.prr_common_sigma_mps = 0.01;
    b.prr_common_tau_s = 30.0;
    b.prr_sat_sigma_mps = 0.02;
    return b;
  }
  if (name == "error_free") {
    b.pr_markov_sigma_m = b.pr_noise_sigma_m = b.multipath_sigma_m = 0.0;
    b.prr_common_sigma_mps = b.prr_sat_sigma_mps = 0.0;
    return b;
  }
  throw ConfigError("errors", name, "unknown GNSS error budget (one of paper, sps_l1, dual_frequency, error_free)");
}

void GnssErrorBudget::validate() const {
  require_sigma(pr_markov_sigma_m, "pr_markov_sigma_m");
  require_tau(pr_markov_tau_s, "pr_markov_tau_s");
  require_sigma(pr_noise_sigma_m, "pr_noise_sigma_m");
  require_sigma(multipath_sigma_m, "multipath_sigma_m");
  require_tau(multipath_tau_s, "multipath_tau_s");
  require_sigma(prr_common_sigma_mps, "prr_common_sigma_mps");
  require_tau(prr_common_tau_s, "prr_common_tau_s");
  require_sigma(prr_sat_sigma_mps, "prr_sat_sigma_mps");
}

double GnssErrorBudget::pseudorange_sigma_m(double elevation_rad) const {
  const double k = 1.0 / std::max(std::sin(elevation_rad), kMinSinElevation);
  const double n = pr_noise_sigma_m * k, mp = multipath_sigma_m * k;
  return std::sqrt(pr_markov_sigma_m * pr_markov_sigma_m + mp * mp + n * n);
}

double GnssErrorBudget::range_rate_sigma_mps() const {
  return std::sqrt(prr_common_sigma_mps * prr_common_sigma_mps + prr_sat_sigma_mps * prr_sat_sigma_mps);
}

void GnssReceiverConfig::validate() const {
  require(std::isfinite(rate_hz) && rate_hz > 0.0, "rate_hz", rate_hz, "must be finite and > 0");
  require(std::isfinite(mask_rad) && mask_rad >= 0.0 && mask_rad < 0.5 * std::numbers::pi, "mask_deg",
          mask_rad * units::kRad_deg, "must be in [0, 90) degrees");
  errors.validate();
  clock.validate();
}

MeasurementGenerator::MeasurementGenerator(const GnssReceiverConfig& cfg, std::shared_ptr<const SatelliteSource> truth,
                                           std::uint64_t seed, std::uint64_t run, std::uint32_t instance)
    : cfg_(cfg),
      truth_(std::move(truth)),
      klob_(truth_ && truth_->klobuchar() ? *truth_->klobuchar() : default_klobuchar()),
      pr_stream_({seed, run, StreamSource::gnss_pseudorange, instance}),
      prr_stream_({seed, run, StreamSource::gnss_doppler, instance}),
      clock_stream_({seed, run, StreamSource::receiver_clock, instance}),
      clock_((cfg.validate(), cfg.clock), 1.0 / cfg.rate_hz),
      dt_s_(1.0 / cfg.rate_hz) {
  if (!truth_) throw ConfigError("constellation", "(none)", "a satellite source is required");
  gm_coefficients(cfg_.errors.pr_markov_tau_s, dt_s_, phi_gm_, drive_gm_);
  gm_coefficients(cfg_.errors.multipath_tau_s, dt_s_, phi_mp_, drive_mp_);
  gm_coefficients(cfg_.errors.prr_common_tau_s, dt_s_, phi_c_, drive_c_);
}

GnssObservationEpoch ObservationEpoch::message(Ticks t_sim) const {
  GnssObservationEpoch m;
  m.t = t_sim;
  const ReceiverTimeTag tag = receiver_time_tag(*this);
  m.time_tag_gps_ns = tag.whole.ns;
  m.time_tag_frac_s = tag.frac_s;
  m.count = count;
  for (int i = 0; i < count; ++i) {
    m.meas[static_cast<std::size_t>(i)] = static_cast<const GnssMeasurement&>(obs[static_cast<std::size_t>(i)]);
  }
  return m;
}

const ObservationEpoch& MeasurementGenerator::generate(GpsTime t, const Vec3& r_eb_e, const Vec3& v_eb_e) {
  const GnssErrorBudget& b = cfg_.errors;
  const double c = kSpeedOfLight_mps;
  ObservationEpoch& ep = epoch_;
  ep.t = t;
  ep.clock = clock_.next(clock_stream_);
  ep.receiver_time_offset_s = ep.clock.bias_s;
  ep.count = 0;

  // Advance every error process one step (all PRNs, fixed draw order).
  const bool first = !started_;
  const bool started_before = started_ && t.ns >= last_t_ns_;  // time runs forward: the skip list holds
  last_t_ns_ = t.ns;
  started_ = true;
  std::array<double, kMaxGpsPrn + 1> white{};
  for (int p = 1; p <= kMaxGpsPrn; ++p) {
    const double w_gm = pr_stream_.normal(), w_mp = pr_stream_.normal(), w_n = pr_stream_.normal();
    auto& gm = gm_[static_cast<std::size_t>(p)];
    auto& mp = mp_[static_cast<std::size_t>(p)];
    gm = first ? w_gm : phi_gm_ * gm + drive_gm_ * w_gm;
    mp = first ? w_mp : phi_mp_ * mp + drive_mp_ * w_mp;
    white[static_cast<std::size_t>(p)] = w_n;
  }
  const double w_c = prr_stream_.normal();
  common_ = first ? w_c : phi_c_ * common_ + drive_c_ * w_c;
  std::array<double, kMaxGpsPrn + 1> w_rate{};
  for (int p = 1; p <= kMaxGpsPrn; ++p) w_rate[static_cast<std::size_t>(p)] = prr_stream_.normal();

  const earth::Lla rx = earth::lla_from_ecef(r_eb_e);
  const Mat3 C_e_n = earth::C_e_n(rx.lat, rx.lon);
  const double tow = t.tow_s();
  const double doy = day_of_year(t);
  const double w = kOmegaEGps_rps;

  const TropoAtPoint tropo = tropo_at(rx.lat, rx.h, doy);
  constexpr double kTau0_s = 0.075;  // [s] a typical transit time: the one orbit evaluation is at t − τ0
  const GpsTime t0{t.ns - static_cast<std::int64_t>(kTau0_s * 1e9)};
  const Vec3 w_ie(0.0, 0.0, w);
  const double sin_skip = std::sin(cfg_.mask_rad - kVisibilityMargin_rad);
  for (int prn : truth_->prns()) {
    std::int64_t& wake_ns = next_check_ns_[static_cast<std::size_t>(prn)];
    if (started_before && t.ns < wake_ns) continue;  // known to be below the mask until then
    const std::optional<SatState> s0 = truth_->state(prn, t0);
    if (!s0) continue;
    // Well below the mask already (the transit-time correction moves the line of sight by
    // < 1e-5 rad): skip before any further work, and for as long as it cannot have risen
    // above the mask at the fastest elevation rate a receiver can see.
    const Vec3 u0 = (s0->r_es_e - r_eb_e).normalized();
    const double sin_el0 = -(C_e_n.row(2).dot(u0));
    if (sin_el0 < sin_skip) {
      const double below_rad = (cfg_.mask_rad - kVisibilityMargin_rad) - std::asin(std::clamp(sin_el0, -1.0, 1.0));
      wake_ns = t.ns + static_cast<std::int64_t>(below_rad / kMaxElevationRate_rps * 1e9);
      continue;
    }
    // The satellite near t − τ0 by its second-order Taylor expansion with the ECEF
    // acceleration of a Keplerian orbit (|Δ| < 0.02 s: error ½ a_J2 Δ² < 1e-8 m).
    const double rn = s0->r_es_e.norm();
    const Vec3 a_e = -kMuGps_m3ps2 / (rn * rn * rn) * s0->r_es_e - 2.0 * w_ie.cross(s0->v_es_e) -
                     w_ie.cross(w_ie.cross(s0->r_es_e));
    Vec3 r_s = s0->r_es_e;
    double tau = (r_s - r_eb_e).norm() / c;
    for (int it = 0; it < 3; ++it) {  // fixed point in τ: each step shrinks the error by ~v/c
      const double d = kTau0_s - tau;  // t_tx − (t − τ0)
      r_s = s0->r_es_e + d * s0->v_es_e + (0.5 * d * d) * a_e;
      tau = (rotate_sagnac(r_s, w * tau) - r_eb_e).norm() / c;
    }
    const double d = kTau0_s - tau;
    r_s = s0->r_es_e + d * s0->v_es_e + (0.5 * d * d) * a_e;
    const Vec3 v_s = s0->v_es_e + d * a_e;
    const double clock_s = s0->clock_s + d * s0->clock_drift_sps;
    const Vec3 r_rot = rotate_sagnac(r_s, w * tau);
    const Vec3 v_rot = rotate_sagnac(v_s, w * tau);
    const Vec3 dR_r = sagnac_rate(r_s, w * tau, w);  // dR/dτ r_s
    const Vec3 d_e = r_rot - r_eb_e;
    const double rho = d_e.norm();
    const Vec3 u_e = d_e / rho;
    const Vec3 u_n = C_e_n * u_e;
    const double el = -std::asin(std::clamp(u_n.z(), -1.0, 1.0));
    if (el < cfg_.mask_rad) continue;
    double az = std::atan2(u_n.y(), u_n.x());
    if (az < 0.0) az += 2.0 * std::numbers::pi;

    const double k_el = 1.0 / std::max(std::sin(el), kMinSinElevation);
    const std::size_t pi = static_cast<std::size_t>(prn);
    Observation& o = ep.obs[static_cast<std::size_t>(ep.count++)];
    o.prn = prn;
    o.azimuth_rad = az;
    o.elevation_rad = el;
    o.range_m = rho;
    o.transit_s = tau;
    o.iono_m = cfg_.ionosphere ? klobuchar_delay_m(klob_, rx.lat, rx.lon, az, el, tow) : 0.0;
    o.tropo_m = cfg_.troposphere ? tropo_delay_m(tropo, el) : 0.0;
    o.error_m = b.pr_markov_sigma_m * gm_[pi] + b.multipath_sigma_m * k_el * mp_[pi] + b.pr_noise_sigma_m * k_el * white[pi];
    // @note Eq. (8).
    o.pseudorange_m = rho + c * (ep.clock.bias_s - clock_s + s0->tgd_s) + o.iono_m + o.tropo_m + o.error_m;
    // @note Eq. (7), (9)–(11): the exact dρ/dt_r (transit-time rate included), clock drifts, errors.
    const double kappa = u_e.dot(dR_r - v_rot) / c;
    const double rate_geo = u_e.dot(v_rot - v_eb_e) / (1.0 - kappa);
    o.rate_error_mps = b.prr_common_sigma_mps * common_ + b.prr_sat_sigma_mps * w_rate[pi];
    o.range_rate_mps = rate_geo + c * (ep.clock.drift_sps - s0->clock_drift_sps) + o.rate_error_mps;
    o.doppler_hz = -o.range_rate_mps * kL1Frequency_Hz / c;
  }
  return ep;
}

}  // namespace navmc::gnss
