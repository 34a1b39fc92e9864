#include "nav/egi_tightly_coupled.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <boost/math/distributions/chi_squared.hpp>

#include "core/error.hpp"
#include "earth/earth.hpp"
#include "gnss/atmosphere.hpp"
#include "gnss/ephemeris.hpp"

namespace navmc::nav {
namespace {

constexpr double kC = gnss::kSpeedOfLight_mps;

/// The antenna of state x: its ECEF position and velocity, and NED from ECEF there.
struct Antenna {
  earth::Lla lla;
  Vec3 r_e, v_e;
  Mat3 C_e_n;
};

Antenna antenna_of(const InsState& x, const Vec3& lever_b) {
  Antenna a;
  a.lla = lever_arm_position(x.pva, lever_b);
  a.r_e = earth::ecef_from_lla(a.lla);
  a.C_e_n = earth::C_e_n(a.lla.lat, a.lla.lon);
  a.v_e = a.C_e_n.transpose() * lever_arm_velocity(x.pva, x.omega_ib_b, lever_b);
  return a;
}

/// The decorrelation factor (1 + φ)/(1 − φ) of a Gauss–Markov error of correlation time τ
/// sampled every dt (aiding_error.hpp, AidingErrorModel::inflated); 1 for white.
double decorrelation(double tau_s, double dt_s) {
  if (!(tau_s > 0.0)) return 1.0;
  const double phi = std::exp(-dt_s / tau_s);
  return (1.0 + phi) / (1.0 - phi);
}

bool with_states(AidingErrorModel m) { return m == AidingErrorModel::augmented || m == AidingErrorModel::schmidt; }

}  // namespace

void PseudorangeAtAntenna::innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const {
  const Antenna a = antenna_of(x, lever_b_);
  nu(0) = s_.p_corr - atmosphere_m_ - gnss::range_geometry(s_, atmosphere_m_, a.r_e, a.v_e).range_m;
}

void PseudorangeAtAntenna::linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu,
                                     Eigen::Ref<Eigen::MatrixXd> H) const {
  const Antenna a = antenna_of(x, lever_b_);
  const gnss::RangeGeometry g = gnss::range_geometry(s_, atmosphere_m_, a.r_e, a.v_e);
  nu(0) = s_.p_corr - atmosphere_m_ - g.range_m;
  // ν = z − ρ(p_a): ∂ν/∂δx = u_nᵀ ∂p_a/∂δx, and ∂p_a/∂δx = −H of the position model.
  Vec3 unused;
  Jacobian3 Hp;
  PositionAtLeverArm(lever_b_, a.lla).linearize3(x, unused, Hp);
  H = -(a.C_e_n * g.los_e).transpose() * Hp;
}

void RangeRateAtAntenna::innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const {
  const Antenna a = antenna_of(x, lever_b_);
  nu(0) = s_.rate_corr - gnss::range_geometry(s_, atmosphere_m_, a.r_e, a.v_e).rate_mps;
}

void RangeRateAtAntenna::linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu,
                                   Eigen::Ref<Eigen::MatrixXd> H) const {
  const Antenna a = antenna_of(x, lever_b_);
  const gnss::RangeGeometry g = gnss::range_geometry(s_, atmosphere_m_, a.r_e, a.v_e);
  nu(0) = s_.rate_corr - g.rate_mps;
  // ν = z − u·(v_s' − v_a)/(1 − κ): ∂ν/∂δx = (1 − κ)⁻¹ u_nᵀ ∂v_a/∂δx, ∂v_a/∂δx = −H of the velocity model.
  Vec3 unused;
  Jacobian3 Hv;
  VelocityAtLeverArm(lever_b_, Vec3::Zero()).linearize3(x, unused, Hv);
  H = -g.rate_gain * (a.C_e_n * g.los_e).transpose() * Hv;
}

void EgiTightlyCoupledConfig::validate(Ticks imu_period) const {
  filter.validate(imu_period);
  require(filter.type == EstimatorType::ekf, "type", to_string(filter.type),
          "must be \"ekf\" for the tightly coupled EGI (its clock states are the extended filter's)");
  require(antenna_lever_arm_b.allFinite() && antenna_lever_arm_b.norm() < 1000.0, "antenna_lever_arm_b",
          antenna_lever_arm_b.norm(), "must be finite and shorter than 1 km");
  require(std::isfinite(r_inflation) && r_inflation > 0.0, "r_inflation", r_inflation, "must be a positive factor");
  assumed.validate();
  clock.validate();
  const int max_channels = with_states(range_errors) ? (kMaxAidingErrorStates - 3) / 2 : kMaxGnssChannels;
  require(channels >= 1 && channels <= max_channels, "channels", channels,
          ("must be in [1, " + std::to_string(max_channels) + "]").c_str());
  require(std::isfinite(satellite_gate_probability) && satellite_gate_probability > 0.0 &&
              satellite_gate_probability < 1.0,
          "satellite_gate_probability", satellite_gate_probability, "must be in (0, 1)");
  require(std::isfinite(rate_hz) && rate_hz > 0.0, "rate_hz", rate_hz, "must be positive");
  require(ephemeris != nullptr, "ephemeris", 0, "the tightly coupled EGI needs the receiver's satellites");
  if (with_states(range_errors)) {
    const auto gauss_markov = [](double sigma, double tau, const char* field) {
      require(sigma > 0.0 && tau > 0.0 && std::isfinite(tau), field, tau,
              "range-error states need this Gauss-Markov error with sigma > 0 and a finite tau > 0");
    };
    gauss_markov(assumed.pr_markov_sigma_m, assumed.pr_markov_tau_s, "pr_markov_tau_s");
    gauss_markov(assumed.prr_common_sigma_mps, assumed.prr_common_tau_s, "prr_common_tau_s");
    require(assumed.multipath_tau_s > 0.0 && std::isfinite(assumed.multipath_tau_s), "multipath_tau_s",
            assumed.multipath_tau_s, "must be finite and > 0 with range-error states");
  }
  if (range_errors == AidingErrorModel::inflated) {
    require(std::isfinite(assumed.pr_markov_tau_s) && std::isfinite(assumed.prr_common_tau_s), "pr_markov_tau_s",
            assumed.pr_markov_tau_s, "must be finite for the inflated model (a random constant does not average out)");
  }
}

InsFilterConfig EgiTightlyCoupled::filter_with_states(const EgiTightlyCoupledConfig& cfg) {
  InsFilterConfig f = cfg.filter;
  f.aiding_errors.groups.clear();
  AidingErrorGroup clock;
  clock.block = "clock";
  clock.unit = "m";
  clock.type = -1;
  clock.size = 2;
  clock.dynamics = AidingErrorDynamics::clock;
  clock.sigma = {kC * cfg.clock.initial_bias_sigma_s, kC * cfg.clock.initial_drift_sigma_sps};
  // Brown & Hwang's two-state clock in seconds (receiver_clock.hpp), times c²: metres.
  clock.clock_psd_bias = kC * kC * cfg.clock.h0 / 2.0;
  clock.clock_psd_drift = kC * kC * 2.0 * std::numbers::pi * std::numbers::pi * cfg.clock.h_minus2;
  // An exactly known clock (initial σ 0) still needs positive variances: 1 mm, 1 µm/s.
  clock.sigma[0] = std::max(clock.sigma[0], 1e-3);
  clock.sigma[1] = std::max(clock.sigma[1], 1e-6);
  f.aiding_errors.groups.push_back(clock);
  if (with_states(cfg.range_errors)) {
    const AidingErrorUse use =
        cfg.range_errors == AidingErrorModel::augmented ? AidingErrorUse::estimated : AidingErrorUse::considered;
    const gnss::GnssErrorBudget& b = cfg.assumed;
    AidingErrorGroup c;
    c.block = "prr_common";
    c.unit = "m/s";
    c.type = -1;
    c.size = 1;
    c.sigma = {b.prr_common_sigma_mps};
    c.tau_s = b.prr_common_tau_s;
    c.use = use;
    f.aiding_errors.groups.push_back(c);
    AidingErrorGroup r;
    r.block = "range_err";
    r.unit = "m";
    r.type = -1;
    r.size = cfg.channels;
    r.sigma.assign(static_cast<std::size_t>(cfg.channels), b.pr_markov_sigma_m);
    r.tau_s = b.pr_markov_tau_s;
    r.use = use;
    f.aiding_errors.groups.push_back(r);
    // Unit variance: H_a carries σ_mp/sin(el), so the layout does not depend on the budget
    // (zero multipath: states the measurements never see, at their prior like their truth).
    AidingErrorGroup mp = r;
    mp.block = "range_mp";
    mp.unit = "1";
    mp.sigma.assign(static_cast<std::size_t>(cfg.channels), 1.0);
    mp.tau_s = b.multipath_tau_s;
    f.aiding_errors.groups.push_back(mp);
  }
  f.aiding_errors.validate("aiding_errors");
  return f;
}

std::vector<MeasurementTypeInfo> EgiTightlyCoupled::types(int channels) {
  std::vector<MeasurementTypeInfo> t;
  char name[16];
  for (int k = 1; k <= channels; ++k) {
    std::snprintf(name, sizeof name, "pr_ch%02d", k);
    t.push_back({name, 1, "m"});
  }
  for (int k = 1; k <= channels; ++k) {
    std::snprintf(name, sizeof name, "prr_ch%02d", k);
    t.push_back({name, 1, "m/s"});
  }
  return t;
}

EgiTightlyCoupled::EgiTightlyCoupled(const EgiTightlyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0,
                                     Ticks imu_period)
    : InsNavigator("egi", types(cfg.channels), (cfg.validate(imu_period), filter_with_states(cfg)), initial, t0,
                   imu_period),
      cfg_(cfg),
      klob_(cfg.ephemeris->klobuchar() ? *cfg.ephemeris->klobuchar() : gnss::default_klobuchar()),
      prn_of_channel_(static_cast<std::size_t>(cfg.channels)),
      last_tracked_(static_cast<std::size_t>(cfg.channels), -1) {
  const gnss::GnssErrorBudget& b = cfg.assumed;
  const double dt = 1.0 / cfg.rate_hz;
  int next = 2;  // after the clock
  if (with_states(cfg.range_errors)) {
    common_ = next++;
    range0_ = next;
    mp0_ = next + cfg.channels;
  }
  const double f_gm = cfg.range_errors == AidingErrorModel::inflated ? decorrelation(b.pr_markov_tau_s, dt) : 1.0;
  const double f_c = cfg.range_errors == AidingErrorModel::inflated ? decorrelation(b.prr_common_tau_s, dt) : 1.0;
  const double f_mp = cfg.range_errors == AidingErrorModel::inflated ? decorrelation(b.multipath_tau_s, dt) : 1.0;
  r_gm_ = range0_ < 0 ? f_gm * b.pr_markov_sigma_m * b.pr_markov_sigma_m : 0.0;
  r_mp_ = mp0_ < 0 ? f_mp * b.multipath_sigma_m * b.multipath_sigma_m : 0.0;
  r_common_ = common_ < 0 ? f_c * b.prr_common_sigma_mps * b.prr_common_sigma_mps : 0.0;
  gate_ = boost::math::quantile(boost::math::complement(boost::math::chi_squared(1.0), cfg.satellite_gate_probability));
  for (int k = 0; k < cfg.channels; ++k) prn_of_channel_[static_cast<std::size_t>(k)] = k + 1;
}

void EgiTightlyCoupled::assign_channels(int n, Ticks t) {
  const auto channels = static_cast<int>(prn_of_channel_.size());
  std::array<bool, kMaxGnssChannels> taken{};
  // Satellites already in a channel keep it.
  for (int i = 0; i < n; ++i) {
    Satellite& s = sats_[static_cast<std::size_t>(i)];
    s.channel = -1;
    for (int k = 0; k < channels; ++k) {
      if (prn_of_channel_[static_cast<std::size_t>(k)] == s.signal.prn) {
        s.channel = k;
        taken[static_cast<std::size_t>(k)] = true;
      }
    }
  }
  // The others take the channel untracked the longest (never tracked first, then the lowest).
  for (int i = 0; i < n; ++i) {
    Satellite& s = sats_[static_cast<std::size_t>(i)];
    if (s.channel >= 0) continue;
    int best = -1;
    for (int k = 0; k < channels; ++k) {
      if (taken[static_cast<std::size_t>(k)]) continue;
      if (best < 0 || last_tracked_[static_cast<std::size_t>(k)] < last_tracked_[static_cast<std::size_t>(best)]) best = k;
    }
    s.channel = best;  // n ≤ channels: there is one
    taken[static_cast<std::size_t>(best)] = true;
    // A channel given to another satellite: its range state restarts from the prior.
    if (prn_of_channel_[static_cast<std::size_t>(best)] != s.signal.prn) {
      prn_of_channel_[static_cast<std::size_t>(best)] = s.signal.prn;
      if (range0_ >= 0) mutable_estimator().reset_aiding_error(range0_ + best);
      if (mp0_ >= 0) mutable_estimator().reset_aiding_error(mp0_ + best);
    }
  }
  for (int i = 0; i < n; ++i) last_tracked_[static_cast<std::size_t>(sats_[static_cast<std::size_t>(i)].channel)] = t;
}

std::span<const InnovationRecord> EgiTightlyCoupled::update(const AidingMessage& message) {
  const GnssObservationEpoch* epoch = std::get_if<GnssObservationEpoch>(&message);
  if (!epoch) {
    throw ConfigError(name() + ".aiding", std::to_string(message.index()), "must be a GNSS observation epoch");
  }
  begin_message();
  if (epoch->count == 0) return records();
  flush_covariance();
  const gnss::ReceiverTimeTag tag{gnss::GpsTime{epoch->time_tag_gps_ns}, epoch->time_tag_frac_s};
  const gnss::GpsTime t_gps{cfg_.epoch.ns + epoch->t};
  // The geometry at the a priori antenna: elevations, the atmosphere models, the weights.
  const Antenna a = antenna_of(solution(), cfg_.antenna_lever_arm_b);
  const gnss::TropoAtPoint tropo = gnss::tropo_at(a.lla.lat, a.lla.h, gnss::day_of_year(t_gps));
  const double tow = t_gps.tow_s();
  int n = 0;
  for (int i = 0; i < epoch->count; ++i) {
    const std::optional<gnss::TransmittedSignal> s =
        gnss::transmitted_signal(epoch->meas[static_cast<std::size_t>(i)], tag, *cfg_.ephemeris);
    if (!s) continue;
    Satellite& sat = sats_[static_cast<std::size_t>(n++)];
    sat.signal = *s;
    const gnss::RangeGeometry g = gnss::range_geometry(*s, 0.0, a.r_e, a.v_e);
    const Vec3 u_n = a.C_e_n * g.los_e;
    sat.elevation = -std::asin(std::clamp(u_n.z(), -1.0, 1.0));
    const double azimuth = std::atan2(u_n.y(), u_n.x());
    double atm = 0.0;
    if (sat.elevation > 0.0) {
      if (cfg_.correct_ionosphere) atm += gnss::klobuchar_delay_m(klob_, a.lla.lat, a.lla.lon, azimuth, sat.elevation, tow);
      if (cfg_.correct_troposphere) atm += gnss::tropo_delay_m(tropo, sat.elevation);
    }
    sat.atmosphere_m = atm;
  }
  // The receiver's channels: the highest elevations when more are in view.
  const auto channels = static_cast<int>(prn_of_channel_.size());
  if (n > channels) {
    std::sort(sats_.begin(), sats_.begin() + n,
              [](const Satellite& x, const Satellite& y) { return x.elevation > y.elevation; });
    n = channels;
  }
  assign_channels(n, epoch->t);
  std::sort(sats_.begin(), sats_.begin() + n,
            [](const Satellite& x, const Satellite& y) { return x.channel < y.channel; });

  const gnss::GnssErrorBudget& b = cfg_.assumed;
  const double k = cfg_.r_inflation;
  Eigen::Matrix<double, 1, 1> R;
  for (int i = 0; i < n; ++i) {
    const Satellite& s = sats_[static_cast<std::size_t>(i)];
    const double inv_sin = 1.0 / std::max(std::sin(s.elevation), gnss::kMinSinElevation);
    const double white = (b.pr_noise_sigma_m * b.pr_noise_sigma_m + r_mp_) * inv_sin * inv_sin;
    std::array<AidingTerm, 3> terms{AidingTerm{0, 0, -1.0}, AidingTerm{0, range0_ + s.channel, -1.0},
                                    AidingTerm{0, mp0_ + s.channel, -b.multipath_sigma_m * inv_sin}};
    UpdateOptions options;
    options.gate = gate_;
    options.skip_outside_gate = true;
    options.terms = std::span<const AidingTerm>(terms.data(), range0_ < 0 ? 1 : mp0_ < 0 ? 2 : 3);
    R(0, 0) = k * (white + r_gm_);
    update_with(s.channel, PseudorangeAtAntenna(s.signal, s.atmosphere_m, cfg_.antenna_lever_arm_b), R, options);
  }
  for (int i = 0; i < n; ++i) {
    const Satellite& s = sats_[static_cast<std::size_t>(i)];
    std::array<AidingTerm, 2> terms{AidingTerm{0, 1, -1.0}, AidingTerm{0, common_, -1.0}};
    UpdateOptions options;
    options.gate = gate_;
    options.skip_outside_gate = true;
    options.terms = std::span<const AidingTerm>(terms.data(), common_ >= 0 ? 2 : 1);
    R(0, 0) = k * (b.prr_sat_sigma_mps * b.prr_sat_sigma_mps + r_common_);
    update_with(channels + s.channel, RangeRateAtAntenna(s.signal, s.atmosphere_m, cfg_.antenna_lever_arm_b), R,
                options);
  }
  return records();
}

void EgiTightlyCoupled::error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const {
  InsNavigator::error_against(truth, e);
  const AidVec a = estimator().aiding_error_estimate();
  const ReceiverTruth none;
  const ReceiverTruth& r = truth.receiver ? *truth.receiver : none;
  e(kNumStates + 0) = a[0] - r.clock_bias_m;
  e(kNumStates + 1) = a[1] - r.clock_drift_mps;
  if (common_ >= 0) e(kNumStates + common_) = a[common_] - r.rate_common_mps;
  if (range0_ < 0) return;
  for (std::size_t k = 0; k < prn_of_channel_.size(); ++k) {
    const int j = range0_ + static_cast<int>(k);
    const auto prn = static_cast<std::size_t>(prn_of_channel_[k]);
    e(kNumStates + j) = a[j] - r.range_error_m[prn];
    if (mp0_ >= 0) e(kNumStates + mp0_ + static_cast<int>(k)) = a[mp0_ + static_cast<int>(k)] - r.multipath[prn];
  }
}

}  // namespace navmc::nav
