#include "engine/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "aircraft/kinematic_trajectory.hpp"
#include "aircraft/vibration.hpp"
#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "gnss/ephemeris.hpp"
#include "gnss/gnss_fix_source.hpp"
#include "gnss/gps_time.hpp"
#include "gnss/measurements.hpp"
#include "gnss/ranging.hpp"
#include "imu/error_model.hpp"
#include "imu/grades.hpp"
#include "nav/inverse_ins.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"
#include "engine/campaign_params.hpp"
#include "engine/navigator_factory.hpp"

namespace navmc::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

imu::ImuErrorConfig imu_errors(const ImuSpec& spec, const std::string& field) {
  imu::ImuErrorConfig c = imu::grade_preset(spec.grade, field).config;
  if (!spec.misalignment) c.gyro.misalignment_rad = c.accel.misalignment_rad = 0.0;
  return c;
}

namespace {

/// The true state of an IMU's navigation filter, whose bias states estimate the bias less the
/// flicker components of τ below the cuts (0: the whole bias).
nav::InsState ins_truth(const earth::Pva& pva, const imu::ImuErrorModel& m, const BiasCuts& cuts) {
  nav::InsState x;
  x.pva = pva;
  x.b_a = m.accel_bias();
  x.b_g = m.gyro_bias();
  if (cuts.accel_s > 0.0) x.b_a -= m.accel_flicker_below(cuts.accel_s);
  if (cuts.gyro_s > 0.0) x.b_g -= m.gyro_flicker_below(cuts.gyro_s);
  x.s_a = m.turn_on().scale_factor_a;
  x.s_g = m.turn_on().scale_factor_g;
  return x;
}

nav::NavigatorTruth filter_truth(const earth::Pva& pva, const imu::ImuErrorModel& m, const BiasCuts& bias_cuts,
                                 const std::array<Vec3, 3>& aiding_error, const std::array<Vec3, 4>& aiding_sensor_error) {
  nav::NavigatorTruth t;
  t.ins = ins_truth(pva, m, bias_cuts);
  t.aiding_error = aiding_error;
  t.aiding_sensor_error = aiding_sensor_error;
  return t;
}

/// The metrics of a run that did not end ok.
void set_all_nan(FilterRun& f) {
  for (auto& b : f.blocks) b = {kNaN, kNaN, kNaN};
  f.nees_mean = kNaN;
  f.nees_inertial_mean = kNaN;
  std::fill(f.nees_block_mean.begin(), f.nees_block_mean.end(), kNaN);
  std::fill(f.nis_mean.begin(), f.nis_mean.end(), kNaN);
  for (BlockConvergence& c : f.convergence) std::fill(c.axes.begin(), c.axes.end(), analysis::ConvergenceResult{});
  std::fill(f.attitude_at_error.begin(), f.attitude_at_error.end(), kNaN);
  std::fill(f.attitude_at_sigma.begin(), f.attitude_at_sigma.end(), kNaN);
  std::fill(f.rms_prior.begin(), f.rms_prior.end(), kNaN);
  std::fill(f.max_prior.begin(), f.max_prior.end(), kNaN);
  f.nees_prior_mean = kNaN;
  for (FilterRun::OutageDrift& d : f.outages) {
    std::fill(d.final.begin(), d.final.end(), kNaN);
    std::fill(d.max.begin(), d.max.end(), kNaN);
    d.nees_end = kNaN;
  }
}

/// A scheduled aiding outage of a run, in simulation time.
struct OutageWindow {
  AidingSource aiding = AidingSource::egi;
  Ticks start = 0, end = 0;  ///< [ns] messages at start ≤ t < end are not delivered
  bool cuts(AidingSource a, Ticks t) const { return a == aiding && t >= start && t < end; }
};

std::vector<OutageWindow> outage_windows(const ScenarioSpec& sc) {
  std::vector<OutageWindow> w;
  for (const AidingOutage& o : sc.outages) {
    OutageWindow x;
    x.aiding = o.aiding == AidingOutage::Aiding::gnss ? AidingSource::gnss : AidingSource::egi;
    // To the nearest ns (a dispersed start or length is any real number of seconds).
    x.start = static_cast<Ticks>(std::llround(o.start_s * static_cast<double>(kTicksPerSecond)));
    x.end = static_cast<Ticks>(std::llround((o.start_s + o.duration_s) * static_cast<double>(kTicksPerSecond)));
    w.push_back(x);
  }
  return w;
}

/// Records one navigator at its record epochs, accumulates its NIS and its a priori errors,
/// and follows its drift over the aiding outages. Every buffer is sized once: nothing is
/// allocated per step.
class Recorder {
 public:
  Recorder(FilterRun& out, std::int64_t epochs, Ticks record_period, bool full_rate, std::span<const OutageWindow> outages)
      : out_(out), record_period_(record_period), n_(out.states()), B_(out.num_blocks()), T_(out.num_types()),
        e_(n_), s_(n_), P_(n_, n_), nis_(static_cast<std::size_t>(T_)), blocks_(static_cast<std::size_t>(B_)),
        nis_sum_(static_cast<std::size_t>(T_)), norms_(static_cast<std::size_t>(B_)),
        prior_sum_(static_cast<std::size_t>(B_)), prior_max_(static_cast<std::size_t>(B_), 0.0), outages_(outages),
        closed_(outages.size(), 0) {
    out_.epochs = epochs;
    const auto n = static_cast<std::size_t>(epochs);
    out_.error.reserve(n * static_cast<std::size_t>(n_));
    out_.sigma.reserve(n * static_cast<std::size_t>(n_));
    out_.nees.reserve(n);
    out_.nees_inertial.reserve(n);
    out_.nees_block.reserve(n * static_cast<std::size_t>(B_));
    out_.nis.reserve(n * static_cast<std::size_t>(T_));
    out_.aided.reserve(n);
    for (FilterRun::OutageDrift& d : out_.outages) std::fill(d.max.begin(), d.max.end(), 0.0);
    if (full_rate) {
      out_.full = std::make_unique<FilterRun::Full>();
      out_.full->innovations.resize(static_cast<std::size_t>(T_));
    }
  }

  /// Whether t is one of the campaign's record epochs not yet recorded.
  bool record_epoch(Ticks t) const { return t % record_period_ == 0 && out_.recorded < out_.epochs; }
  /// Whether an outage's drift is being followed at t (started, its closing update not yet seen).
  bool drifting(Ticks t) const {
    for (std::size_t k = 0; k < outages_.size(); ++k) {
      if (!closed_[k] && t >= outages_[k].start) return true;
    }
    return false;
  }

  /// At an IMU step that is not an aiding epoch, a record epoch or inside an outage: the
  /// propagated estimate (P is current at a record epoch, record_period_fits()).
  void between_aiding(const nav::Navigator& nav, const nav::NavigatorTruth& truth) {
    nav.error_against(truth, e_);
    block_norms();
    follow_outages(nav.time(), false);
    if (record_epoch(nav.time())) row(nav, truth, false, true, false);
  }

  /// At an aiding epoch whose message was not delivered (an outage); P is current.
  void without_update(const nav::Navigator& nav, const nav::NavigatorTruth& truth) {
    std::fill(nis_.begin(), nis_.end(), kNaN);
    nav.error_against(truth, e_);
    block_norms();
    follow_outages(nav.time(), false);
    const bool record = record_epoch(nav.time());
    if (record || out_.full) row(nav, truth, false, record, true);
  }

  /// Just before an update (the covariance brought to the epoch): the a priori error, kept
  /// until after_update() knows whether the message updated the filter, and its NEES where a
  /// metric takes it — at a record epoch, or at the update that closes an outage (a 21-state
  /// factorization at every update would cost the run a seventh of its time).
  void before_update(const nav::Navigator& nav, const nav::NavigatorTruth& truth) {
    nav.error_against(truth, e_);
    const Ticks t = nav.time();
    bool closes = false;
    for (std::size_t k = 0; k < outages_.size(); ++k) closes = closes || (!closed_[k] && t >= outages_[k].end);
    prior_nees_ = kNaN;
    if (record_epoch(t) || closes) {
      P_ = nav.covariance();
      prior_nees_ = analysis::nees_dynamic(e_, P_);
    }
    block_norms();
  }

  /// After the updates `rec` at time t of navigator `nav`, whose truth is `truth`.
  void after_update(const nav::Navigator& nav, const nav::NavigatorTruth& truth,
                    std::span<const nav::InnovationRecord> rec) {
    const Ticks t = nav.time();
    const bool updated = std::any_of(rec.begin(), rec.end(), [](const nav::InnovationRecord& r) { return !r.rejected; });
    if (updated) {
      ++updates_;
      if (record_epoch(t)) {
        prior_nees_sum_.add(prior_nees_);
        ++prior_nees_count_;
      }
      for (std::size_t b = 0; b < norms_.size(); ++b) {
        prior_sum_[b].add(norms_[b] * norms_[b]);
        prior_max_[b] = std::max(prior_max_[b], norms_[b]);
      }
    }
    follow_outages(t, updated);
    std::fill(nis_.begin(), nis_.end(), kNaN);
    for (const nav::InnovationRecord& r : rec) {
      const auto type = static_cast<std::size_t>(r.type);
      if (out_.full) keep_innovation(r);
      if (r.rejected) {  // skipped by its gate (a tightly coupled EGI's satellite): counted, not in the NIS
        ++out_.rejected_count[type];
        continue;
      }
      nis_[type] = r.nis;
      nis_sum_[type].add(r.nis);
      ++out_.nis_count[type];
    }
    const bool record = record_epoch(t);
    if (!record && !out_.full) return;
    nav.error_against(truth, e_);
    row(nav, truth, updated, record, true);
  }

  /// The updates of the message a filter stopped at (DivergenceError::innovations): into the
  /// full-rate history only (the run's metrics are NaN).
  void at_divergence(std::span<const nav::InnovationRecord> rec) {
    if (!out_.full) return;
    for (const nav::InnovationRecord& r : rec) keep_innovation(r);
  }

  /// The per-run metrics of a run that ended ok.
  void finish() {
    for (std::size_t k = 0; k < static_cast<std::size_t>(T_); ++k) {
      out_.nis_mean[k] = out_.nis_count[k] > 0 ? nis_sum_[k].value() / static_cast<double>(out_.nis_count[k]) : kNaN;
    }
    const double updates = static_cast<double>(updates_);
    out_.nees_prior_mean =
        prior_nees_count_ > 0 ? prior_nees_sum_.value() / static_cast<double>(prior_nees_count_) : kNaN;
    for (std::size_t b = 0; b < prior_sum_.size(); ++b) {
      out_.rms_prior[b] = updates_ > 0 ? std::sqrt(prior_sum_[b].value() / updates) : kNaN;
      out_.max_prior[b] = updates_ > 0 ? prior_max_[b] : kNaN;
    }
    for (std::size_t k = 0; k < outages_.size(); ++k) {
      if (!closed_[k]) std::fill(out_.outages[k].max.begin(), out_.outages[k].max.end(), kNaN);
    }
    const auto K = static_cast<std::size_t>(out_.recorded);
    if (K == 0) {
      set_all_nan(out_);
      return;
    }
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> err(
        out_.error.data(), out_.recorded, n_);
    out_.blocks = analysis::block_error_stats_all(err, out_.layout);
    analysis::CompensatedSum nees, inertial;
    std::vector<analysis::CompensatedSum> block(static_cast<std::size_t>(B_));
    for (std::size_t k = 0; k < K; ++k) {
      nees.add(out_.nees[k]);
      inertial.add(out_.nees_inertial[k]);
      for (std::size_t b = 0; b < block.size(); ++b) block[b].add(out_.nees_block[k * block.size() + b]);
    }
    out_.nees_mean = nees.value() / static_cast<double>(K);
    out_.nees_inertial_mean = inertial.value() / static_cast<double>(K);
    for (std::size_t b = 0; b < block.size(); ++b) out_.nees_block_mean[b] = block[b].value() / static_cast<double>(K);
    std::vector<double> e(K), s(K);
    const auto n = static_cast<std::size_t>(n_);
    for (BlockConvergence& c : out_.convergence) {
      const StateBlock& b = out_.layout.at(c.block);
      for (int axis = 0; axis < b.size; ++axis) {
        const auto state = static_cast<std::size_t>(b.offset + axis);
        for (std::size_t k = 0; k < K; ++k) {
          e[k] = out_.error[k * n + state];
          s[k] = out_.sigma[k * n + state];
        }
        c.axes[static_cast<std::size_t>(axis)] = analysis::convergence_time(t_s_, e, s, c.threshold);
      }
    }
    if (!out_.attitude_at_s.empty()) {
      // Each time is a record epoch (check_analysis), found by its recorded time.
      const StateBlock& att = out_.layout.at("att");
      for (std::size_t i = 0; i < out_.attitude_at_s.size(); ++i) {
        const auto ticks = static_cast<Ticks>(std::llround(out_.attitude_at_s[i] * static_cast<double>(kTicksPerSecond)));
        const auto it = std::find(t_s_.begin(), t_s_.begin() + static_cast<std::ptrdiff_t>(K), to_seconds(ticks));
        const auto k = static_cast<std::size_t>(it - t_s_.begin());
        for (std::size_t axis = 0; axis < 3; ++axis) {
          const bool reached = k < K;
          const std::size_t at = k * n + static_cast<std::size_t>(att.offset) + axis;
          out_.attitude_at_error[3 * i + axis] = reached ? out_.error[at] : kNaN;
          out_.attitude_at_sigma[3 * i + axis] = reached ? out_.sigma[at] : kNaN;
        }
      }
    }
  }

 private:
  /// ‖e_block‖ of each block of e_ into norms_.
  void block_norms() {
    for (int b = 0; b < B_; ++b) {
      const StateBlock& blk = out_.layout.block(b);
      norms_[static_cast<std::size_t>(b)] = e_.segment(blk.offset, blk.size).norm();
    }
  }

  /// The outages' drift at t from norms_ (the a priori ones at an update): the max of every
  /// open outage; an update at or after an outage's end closes it with its final values.
  void follow_outages(Ticks t, bool updated) {
    for (std::size_t k = 0; k < outages_.size(); ++k) {
      if (closed_[k] || t < outages_[k].start) continue;
      FilterRun::OutageDrift& d = out_.outages[k];
      for (std::size_t b = 0; b < norms_.size(); ++b) d.max[b] = std::max(d.max[b], norms_[b]);
      if (updated && t >= outages_[k].end) {
        std::copy(norms_.begin(), norms_.end(), d.final.begin());
        d.nees_end = prior_nees_;
        closed_[k] = 1;
      }
    }
  }

  /// An update's innovation and its covariance into the full-rate history (a type's dim
  /// columns; a smaller update's are NaN-padded).
  void keep_innovation(const nav::InnovationRecord& r) {
    FilterRun::Full::Innovations& in = out_.full->innovations[static_cast<std::size_t>(r.type)];
    const int dim = out_.types[static_cast<std::size_t>(r.type)].dim;
    require(r.m <= dim, "measurement dimension", r.m, "exceeds its type's dimension");
    in.t_s.push_back(to_seconds(r.t));
    for (int i = 0; i < dim; ++i) in.nu.push_back(i < r.m ? r.nu(i) : kNaN);
    for (int i = 0; i < dim; ++i) {
      for (int j = 0; j < dim; ++j) in.S.push_back(i < r.m && j < r.m ? r.S(i, j) : kNaN);
    }
    in.nis.push_back(r.nis);
    in.rejected.push_back(r.rejected ? 1 : 0);
  }

  /// One row of the record (and of the full-rate history) from e_ and the navigator's P.
  void row(const nav::Navigator& nav, const nav::NavigatorTruth& truth, bool aided, bool record, bool aiding_epoch) {
    const Ticks t = nav.time();
    P_ = nav.covariance();
    s_ = P_.diagonal().cwiseSqrt();
    const double nees = analysis::nees_dynamic(e_, P_);
    const double nees_inertial =
        n_ > nav::kNumStates
            ? analysis::nees_dynamic(e_.head(nav::kNumStates), P_.topLeftCorner(nav::kNumStates, nav::kNumStates))
            : nees;
    analysis::nees_blocks(e_, P_, out_.layout, blocks_);
    const auto append = [&](std::vector<double>& to, const double* from, int count) {
      to.insert(to.end(), from, from + count);
    };
    if (out_.full && aiding_epoch) {
      FilterRun::Full& full = *out_.full;
      append(full.nees_block, blocks_.data(), B_);
      full.t_s.push_back(to_seconds(t));
      append(full.error, e_.data(), n_);
      append(full.sigma, s_.data(), n_);
      full.nees.push_back(nees);
      full.nees_inertial.push_back(nees_inertial);
      append(full.nis, nis_.data(), T_);
      full.aided.push_back(aided ? 1 : 0);
      append_state_columns(full.truth, truth.ins);
      append_state_columns(full.estimate, nav.solution());
    }
    if (!record) return;
    if (!aiding_epoch) std::fill(nis_.begin(), nis_.end(), kNaN);
    append(out_.error, e_.data(), n_);
    append(out_.sigma, s_.data(), n_);
    out_.nees.push_back(nees);
    out_.nees_inertial.push_back(nees_inertial);
    append(out_.nees_block, blocks_.data(), B_);
    append(out_.nis, nis_.data(), T_);
    out_.aided.push_back(aided ? 1 : 0);
    t_s_.push_back(to_seconds(t));
    ++out_.recorded;
  }

  FilterRun& out_;
  Ticks record_period_;
  int n_, B_, T_;
  Eigen::VectorXd e_, s_;             ///< error and 1σ, per record, reused
  Eigen::MatrixXd P_;
  std::vector<double> nis_, blocks_;  ///< per record, reused
  std::vector<analysis::CompensatedSum> nis_sum_;
  std::vector<double> t_s_;
  std::vector<double> norms_;                       ///< ‖e_block‖ of the last error taken
  double prior_nees_ = kNaN;                        ///< the last a priori NEES
  std::int64_t updates_ = 0;                        ///< updates so far
  analysis::CompensatedSum prior_nees_sum_;       ///< over the updated record epochs
  std::int64_t prior_nees_count_ = 0;
  std::vector<analysis::CompensatedSum> prior_sum_;  ///< Σ ‖e_block‖² a priori
  std::vector<double> prior_max_;
  std::span<const OutageWindow> outages_;
  std::vector<std::uint8_t> closed_;                ///< per outage: its closing update seen
};

/// The simulation proper; throws on divergence or bad settings.
void simulate(const Campaign& c, const RunSetup& setup, std::uint64_t run, const SharedTruth& shared,
              const RunOptions& options, RunResult& r, Ticks& sim_time) {
  const std::uint64_t seed = c.seed;
  if (!shared.failure.empty()) throw std::runtime_error(shared.failure);
  std::shared_ptr<const BodyTruth> body = shared.body ? shared.body : make_body_truth(setup.scenario, seed, run);
  r.flight = body->flight;
  std::shared_ptr<const SensorTruth> sensors =
      shared.sensors ? shared.sensors : make_sensor_truth(*body, setup.truth, seed, run);
  const Ticks dt = body->period;
  const Ticks duration = static_cast<Ticks>(body->body.size() - 1) * dt;
  const Ticks egi_period = period_from_rate_hz(setup.truth.egi.rate_hz, "sensors.egi.rate_hz");
  const Ticks record_period = period_from_rate_hz(c.record.timeseries_rate_hz, "record.timeseries_rate_hz");
  require(egi_period % dt == 0, "sensors.egi.rate_hz", setup.truth.egi.rate_hz, "must divide the truth rate");
  require(record_period % dt == 0, "record.timeseries_rate_hz", c.record.timeseries_rate_hz,
          "must divide the truth rate");
  for (std::size_t i = 0; i < setup.scenario.outages.size(); ++i) {
    if (const auto bad = campaign_detail::outage_violation(setup, i)) {
      throw ConfigError("scenario.outages[" + std::to_string(i) + "]." + bad->first, "", bad->second);
    }
  }
  for (std::size_t i = 0; i < setup.scenario.gnss_events.size(); ++i) {
    if (const auto bad = campaign_detail::gnss_event_violation(setup, i)) {
      throw ConfigError("scenario.gnss_events[" + std::to_string(i) + "]." + bad->first, "", bad->second);
    }
  }
  const std::vector<OutageWindow> outages = outage_windows(setup.scenario);

  // The IMUs (instance 0 = EGI IMU, 1 = radar IMU); the EGI IMU runs only under an EGI filter.
  imu::ImuErrorModel radar_imu(imu_errors(setup.truth.radar_imu, "sensors.radar_imu.grade"), seed, run, 1, dt);
  const bool loosely = setup.truth.egi_filter();
  const bool tightly = setup.truth.egi_mode == SensorSpec::EgiMode::tightly_coupled;
  std::optional<imu::ImuErrorModel> egi_imu;
  // The aiding sources: GNSS fixes at the antenna (a loosely coupled EGI filter's), the
  // receiver's observation epochs (a tightly coupled one's), or the statistical EGI.
  std::unique_ptr<FixSource> gnss;
  gnss::SatelliteFixSource* satellite_fixes = nullptr;  // gnss, where it solves fixes from satellites
  std::optional<gnss::MeasurementGenerator> receiver;
  nav::ReceiverTruth receiver_truth;  // at the receiver's latest epoch
  gnss::GnssEventSchedule receiver_events;  // what the tightly coupled EGI's receiver loses or gets wrong
  gnss::ObservationEpoch tracked;           // its epoch after the events
  const bool gnss_satellites = setup.truth.gnss_source == SensorSpec::GnssSource::satellites;
  std::optional<nav::StatisticalEgi> stat_egi;
  nav::SensorMount antenna;
  Ticks gnss_period = 0;
  const gnss::GpsTime gps0 = gnss::gps_from_utc(setup.scenario.epoch_ns);  // GPS time of t = 0
  if (tightly) {
    require(gnss_satellites, "sensors.egi.mode", "tightly_coupled", "needs sensors.gnss.source = \"satellites\"");
    egi_imu.emplace(imu_errors(setup.truth.egi_imu, "sensors.egi_imu.grade"), seed, run, 0, dt);
    gnss::GnssReceiverConfig rc = setup.truth.receiver;
    rc.rate_hz = setup.truth.gnss.rate_hz;
    receiver.emplace(rc, c.true_satellites, seed, run, 0);
    receiver_events = gnss::GnssEventSchedule(setup.scenario.gnss_events);
    gnss_period = period_from_rate_hz(rc.rate_hz, "sensors.gnss.rate_hz");
    require(gnss_period % dt == 0, "sensors.gnss.rate_hz", setup.truth.gnss.rate_hz, "must divide the truth rate");
    antenna.lever_arm_b = setup.truth.antenna_lever_arm_m;
  } else if (loosely) {
    egi_imu.emplace(imu_errors(setup.truth.egi_imu, "sensors.egi_imu.grade"), seed, run, 0, dt);
    if (gnss_satellites) {
      gnss::GnssReceiverConfig rc = setup.truth.receiver;
      rc.rate_hz = setup.truth.gnss.rate_hz;
      gnss::PvtConfig pc;
      pc.assumed = setup.assumed.receiver.errors;
      pc.correct_ionosphere = setup.assumed.correct_ionosphere;
      pc.correct_troposphere = setup.assumed.correct_troposphere;
      auto source = std::make_unique<gnss::SatelliteFixSource>(rc, pc, c.true_satellites, c.satellites,
                                                               gnss::gps_from_utc(setup.scenario.epoch_ns), seed, run,
                                                               0, gnss::GnssEventSchedule(setup.scenario.gnss_events));
      satellite_fixes = source.get();
      gnss = std::move(source);
    } else {
      gnss = std::make_unique<nav::GaussMarkovFixSource>(setup.truth.gnss, seed, run, 0);
    }
    gnss_period = gnss->period();
    require(gnss_period % dt == 0, "sensors.gnss.rate_hz", setup.truth.gnss.rate_hz, "must divide the truth rate");
    antenna.lever_arm_b = setup.truth.antenna_lever_arm_m;
  } else {
    stat_egi.emplace(setup.truth.egi, seed, run);
  }

  // The navigators, in the order they run, each with its recorder.
  std::vector<NavigatorSlot> slots = make_navigators(c, setup, seed, run, body->body.front().pva, sensors->radar.front(), dt);
  nav::Navigator* egi_navigator = nullptr;
  BiasCuts egi_bias_cuts;  // what the EGI filter's bias states estimate (its hand-over's truth)
  r.filters.resize(slots.size());
  std::vector<Recorder> recorders;
  recorders.reserve(slots.size());
  for (std::size_t i = 0; i < slots.size(); ++i) {
    nav::Navigator& n = *slots[i].navigator;
    const bool egi_side = slots[i].imu == ImuSource::egi_imu;
    const FilterSpec& tuning = egi_side ? setup.egi_filter : setup.radar_filter;
    const char* cov_key = egi_side ? "filters.egi.covariance_rate_hz" : "filters.radar.covariance_rate_hz";
    require(record_period_fits(record_period, slots[i].aiding_period,
                               period_from_rate_hz(tuning.covariance_rate_hz, cov_key)),
            cov_key, tuning.covariance_rate_hz,
            ("must be a whole multiple of the " + n.name() +
             " filter's aiding rate and of the record rate, unless the record period is a whole number of aiding "
             "periods (its covariance must be current at every record epoch)")
                .c_str());
    r.filters[i] = make_filter_run(n.name(), n.layout(), n.measurement_types(), c.analysis, outages.size());
    recorders.emplace_back(r.filters[i], record_epochs(duration, record_period), record_period, options.full_rate,
                           outages);
    if (egi_side) {
      egi_navigator = &n;
      egi_bias_cuts = slots[i].bias_cuts;
    }
  }

  // The error of each navigator's latest aiding message (held between messages): the truth of
  // its aiding-error states.
  std::vector<std::array<Vec3, 3>> aiding_error(slots.size(), {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  // And a filter EGI's sensor errors at its latest output (the radar filter's egi_ba_err, ...).
  std::vector<std::array<Vec3, 4>> aiding_sensor_error(slots.size(),
                                                       {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()});
  std::vector<std::uint8_t> scores_aiding_error(slots.size());  // only a navigator with such states needs it
  for (std::size_t i = 0; i < slots.size(); ++i) {
    scores_aiding_error[i] = slots[i].navigator->layout().dim() > nav::kNumStates ? 1 : 0;
  }
  double sats_sum = 0.0, pdop_sum = 0.0;  // over the GNSS solutions
  analysis::CompensatedSum egi_pos2, egi_vel2, egi_att2;  // over the EGI outputs
  const std::size_t N = sensors->radar_imu.size();
  for (std::size_t k = 0; k < N; ++k) {
    const Ticks t = static_cast<Ticks>(k + 1) * dt;
    const aircraft::TruthSample& ts = body->body[k + 1];
    for (std::size_t i = 0; i < slots.size(); ++i) {
      NavigatorSlot& slot = slots[i];
      nav::Navigator& n = *slot.navigator;
      const bool egi_side = slot.imu == ImuSource::egi_imu;
      n.propagate(egi_side ? egi_imu->apply(body->egi_imu[k]) : radar_imu.apply(sensors->radar_imu[k]));
      if (i + 1 == slots.size()) sim_time = t;
      Recorder& rec = recorders[i];
      const auto truth = [&] {
        nav::NavigatorTruth x =
            egi_side ? filter_truth(ts.pva, *egi_imu, slot.bias_cuts, aiding_error[i], aiding_sensor_error[i])
                     : filter_truth(sensors->radar[k + 1], radar_imu, slot.bias_cuts, aiding_error[i],
                                    aiding_sensor_error[i]);
        if (egi_side && tightly) x.receiver = &receiver_truth;
        if (!egi_side && !body->w_gust_state.empty()) x.gust_state = body->w_gust_state[k + 1];
        if (!egi_side && !sensors->modal.empty()) x.modal = sensors->modal[k + 1];
        return x;
      };
      if (t % slot.aiding_period != 0) {
        if (rec.record_epoch(t) || rec.drifting(t)) rec.between_aiding(n, truth());
        continue;
      }
      // Every aiding epoch, updated or not, brings P to the epoch (what an update does first).
      n.flush_covariance();
      // The source produces its message in an outage too (its errors advance); it is not delivered.
      const bool delivered = std::none_of(outages.begin(), outages.end(),
                                          [&](const OutageWindow& w) { return w.cuts(slot.aiding, t); });
      nav::AidingMessage message;
      if (slot.aiding == AidingSource::gnss && tightly) {
        const earth::Pva ant = nav::sensor_pva(ts.pva, ts.omega_nb_b, antenna);
        const gnss::ObservationEpoch* generated =
            &receiver->generate(gnss::GpsTime{gps0.ns + t}, earth::ecef_from_lla(ant.pos),
                                earth::C_n_e(ant.pos.lat, ant.pos.lon) * ant.v_eb_n);
        if (!receiver_events.empty()) {  // the world's epoch stays as generated; the receiver tracks this
          tracked = *generated;
          receiver_events.apply(to_seconds(t), tracked);
          generated = &tracked;
        }
        const gnss::ObservationEpoch& ep = *generated;
        receiver_truth.clock_bias_m = gnss::kSpeedOfLight_mps * ep.clock.bias_s;
        receiver_truth.clock_drift_mps = gnss::kSpeedOfLight_mps * ep.clock.drift_sps;
        receiver_truth.rate_common_mps = receiver->rate_common_mps();
        for (int prn = 1; prn <= gnss::kMaxGpsPrn; ++prn) {
          receiver_truth.range_error_m[static_cast<std::size_t>(prn)] = receiver->range_markov_m(prn);
          receiver_truth.multipath[static_cast<std::size_t>(prn)] = receiver->multipath_unit(prn);
        }
        if (c.true_satellites != c.satellites && scores_aiding_error[i]) {
          // Satellites flying other orbits than the receiver's ephemeris: their orbit and clock
          // errors are in what the range-error states see, beside the Gauss–Markov residual.
          const gnss::ReceiverTimeTag tag = gnss::receiver_time_tag(ep);
          const Vec3 r_ant = earth::ecef_from_lla(ant.pos), v_ant = earth::C_n_e(ant.pos.lat, ant.pos.lon) * ant.v_eb_n;
          for (int j = 0; j < ep.count; ++j) {
            const gnss::Observation& o = ep.obs[static_cast<std::size_t>(j)];
            receiver_truth.range_error_m[static_cast<std::size_t>(o.prn)] +=
                gnss::ephemeris_range_error_m(o, tag, *c.satellites, *c.true_satellites, r_ant, v_ant);
          }
        }
        if (delivered && ep.count > 0) {  // the satellites tracked over the epochs delivered
          ++r.gnss.fixes;
          sats_sum += ep.count;
        } else if (delivered) {
          ++r.gnss.outages;
        }
        message = ep.message(t);
      } else if (slot.aiding == AidingSource::gnss) {
        const earth::Pva ant = nav::sensor_pva(ts.pva, ts.omega_nb_b, antenna);
        GnssFix fix = gnss->fix(t, ant.pos, ant.v_eb_n);
        if (!gnss_satellites) {  // the satellite receiver reports its own covariance
          fix.sigma_pos_n = setup.assumed.gnss.sigma_pos_m;  // what the receiver reports
          fix.sigma_vel_n = setup.assumed.gnss.sigma_vel_mps;
        }
        if (fix.valid && scores_aiding_error[i]) {
          // The fix-error states' truth: the fix error's Gauss–Markov part, where the fix comes
          // from satellites (its multipath and code noise are what the filter takes for white).
          const GnssFix correlated = satellite_fixes ? satellite_fixes->correlated_fix() : fix;
          const GnssFix& f = correlated.valid ? correlated : fix;
          aiding_error[i][0] = nav::position_error_n(f.pos, ant.pos);
          aiding_error[i][1] = f.v_n - ant.v_eb_n;
        }
        if (delivered && fix.valid) {  // the receiver's figures over the epochs delivered
          ++r.gnss.fixes;
          sats_sum += fix.num_sats;
          pdop_sum += fix.pdop;
        } else if (delivered) {
          ++r.gnss.outages;
        }
        message = fix;
      } else if (egi_navigator) {
        message = egi_navigator->output();
      } else {
        EgiOutput out = stat_egi->measure(t, ts.pva);
        out.sigma_pos_n = setup.assumed.egi.sigma_pos_m;  // what the EGI reports
        out.sigma_vel_n = setup.assumed.egi.sigma_vel_mps;
        out.sigma_att_n = setup.assumed.egi.sigma_att_rad;
        message = out;
      }
      if (slot.aiding == AidingSource::egi && scores_aiding_error[i]) {
        const EgiOutput& out = std::get<EgiOutput>(message);
        aiding_error[i] = {nav::position_error_n(out.pva.pos, ts.pva.pos), out.pva.v_eb_n - ts.pva.v_eb_n,
                           nav::attitude_error_n(out.pva.q_b_n, ts.pva.q_b_n)};
        if (out.has_cross) {  // the filter EGI's sensor errors, as its own error against its truth
          const nav::StateVec e =
              nav::local(egi_navigator->solution(), ins_truth(ts.pva, *egi_imu, egi_bias_cuts));
          for (std::size_t g = 0; g < 4; ++g) aiding_sensor_error[i][g] = e.segment<3>(nav::kIdxBa + 3 * static_cast<int>(g));
        }
      }
      if (!delivered) {
        rec.without_update(n, truth());
        continue;
      }
      if (slot.aiding == AidingSource::egi) {
        const EgiOutput& out = std::get<EgiOutput>(message);
        ++r.egi_output.outputs;
        egi_pos2.add(nav::position_error_n(out.pva.pos, ts.pva.pos).squaredNorm());
        egi_vel2.add((out.pva.v_eb_n - ts.pva.v_eb_n).squaredNorm());
        const double att = att::angle_between(out.pva.q_b_n, ts.pva.q_b_n);
        egi_att2.add(att * att);
      }
      const nav::NavigatorTruth x = truth();
      std::span<const nav::InnovationRecord> records;
      try {
        // The message's a priori: its aiding-error states brought to it first, as the truth is.
        n.predict(message);
        rec.before_update(n, x);
        records = n.update(message);
      } catch (const nav::DivergenceError& e) {
        rec.at_divergence(e.innovations());  // a rerun keeps what the filter stopped at
        throw;
      }
      rec.after_update(n, x, records);
    }
  }
  for (Recorder& rec : recorders) rec.finish();
  if (const auto n = static_cast<double>(r.egi_output.outputs); n > 0) {
    r.egi_output.pos_rms_m = std::sqrt(egi_pos2.value() / n);
    r.egi_output.vel_rms_mps = std::sqrt(egi_vel2.value() / n);
    r.egi_output.att_rms_rad = std::sqrt(egi_att2.value() / n);
  }
  if (loosely) {
    r.gnss.mean_satellites = r.gnss.fixes > 0 ? sats_sum / static_cast<double>(r.gnss.fixes) : kNaN;
    r.gnss.mean_pdop = r.gnss.fixes > 0 ? pdop_sum / static_cast<double>(r.gnss.fixes) : kNaN;
  }
}

}  // namespace

FilterRun make_filter_run(const std::string& name, const StateLayout& layout, std::span<const MeasurementTypeInfo> types,
                          const AnalysisSpec& a, std::size_t outages) {
  FilterRun f;
  f.name = name;
  f.layout = layout;
  f.types.assign(types.begin(), types.end());
  const auto B = static_cast<std::size_t>(layout.num_blocks()), T = types.size();
  f.blocks.assign(B, {});
  f.nees_block_mean.assign(B, 0.0);
  f.nis_mean.assign(T, 0.0);
  f.nis_count.assign(T, 0);
  f.rejected_count.assign(T, 0);
  f.rms_prior.assign(B, 0.0);
  f.max_prior.assign(B, 0.0);
  f.outages.assign(outages, FilterRun::OutageDrift{std::vector<double>(B), std::vector<double>(B), 0.0});
  if (layout.find("att")) {
    f.attitude_at_s = a.attitude_at_s;
    f.attitude_at_error.assign(3 * a.attitude_at_s.size(), 0.0);
    f.attitude_at_sigma.assign(3 * a.attitude_at_s.size(), 0.0);
  }
  for (const auto& [block, threshold] : convergence_thresholds(a)) {
    if (const StateBlock* b = layout.find(block)) {
      f.convergence.push_back(
          {block, threshold, std::vector<analysis::ConvergenceResult>(static_cast<std::size_t>(b->size))});
    }
  }
  set_all_nan(f);
  return f;
}

std::vector<std::pair<std::string, double>> convergence_thresholds(const AnalysisSpec& a) {
  std::vector<std::pair<std::string, double>> v{{"s_a", a.sf_threshold_accel}, {"s_g", a.sf_threshold_gyro}};
  if (a.attitude_threshold > 0.0) v.emplace_back("att", a.attitude_threshold);
  return v;
}

const FilterRun* RunResult::find_filter(std::string_view name) const {
  for (const FilterRun& f : filters) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const FilterRun& RunResult::filter(std::string_view name) const {
  if (const FilterRun* f = find_filter(name)) return *f;
  throw std::out_of_range("run " + std::to_string(run) + " has no filter \"" + std::string(name) + "\"");
}

static_assert(
    [] {
      int n = 0;
      for (const StateQuantity& q : kStateQuantities) n += q.size;
      return n;
    }() == kStateColumns,
    "kStateQuantities must cover kStateColumns");

void append_state_columns(std::vector<double>& to, const nav::InsState& x) {
  const att::Euler321 e = att::euler_from_quat(x.pva.q_b_n);
  const double v[kStateColumns] = {x.pva.pos.lat, x.pva.pos.lon, x.pva.pos.h, x.pva.v_eb_n.x(), x.pva.v_eb_n.y(),
                                   x.pva.v_eb_n.z(), e.roll,       e.pitch,     e.yaw,           x.b_a.x(),
                                   x.b_a.y(),       x.b_a.z(),     x.b_g.x(),   x.b_g.y(),       x.b_g.z(),
                                   x.s_a.x(),       x.s_a.y(),     x.s_a.z(),   x.s_g.x(),       x.s_g.y(),
                                   x.s_g.z()};
  to.insert(to.end(), v, v + kStateColumns);
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::ok: return "ok";
    case RunStatus::diverged: return "diverged";
    case RunStatus::failed: return "failed";
  }
  return "unknown";
}

std::int64_t record_epochs(Ticks duration, Ticks record_period) { return duration / record_period; }

FlightSummary summarize_flight(const aircraft::FlightResult& f) {
  FlightSummary s;
  s.flown = true;
  for (const aircraft::WaypointPass& p : f.passes) {
    const double lat = std::abs(p.lateral_m), ver = std::abs(p.vertical_m);
    s.max_lateral_miss_m = std::isnan(s.max_lateral_miss_m) ? lat : std::max(s.max_lateral_miss_m, lat);
    s.max_vertical_miss_m = std::isnan(s.max_vertical_miss_m) ? ver : std::max(s.max_vertical_miss_m, ver);
  }
  s.waypoints_passed = static_cast<std::int64_t>(f.passes.size());
  s.route_complete = f.route_complete;
  s.saturated_steps = static_cast<std::int64_t>(f.usage.saturated_steps);
  s.trim_residual = f.trim.residual;
  return s;
}

std::shared_ptr<const BodyTruth> make_body_truth(const ScenarioSpec& scenario, std::uint64_t seed, std::uint64_t run,
                                                 aircraft::FlightResult* flight) {
  require(scenario.truth == TruthSource::kinematic || scenario.is_six_dof(), "scenario.truth",
          static_cast<int>(scenario.truth), "must be \"kinematic\" or \"aircraft_6dof\"");
  auto out = std::make_shared<BodyTruth>();
  out->period = period_from_rate_hz(scenario.truth_rate_hz, "scenario.truth_rate_hz");
  const Ticks duration = ticks_from_seconds(scenario.duration_s, "scenario.duration_s");
  if (scenario.is_six_dof()) {
    aircraft::FlightResult f;
    aircraft::FlyOptions options;
    options.keep_log = flight != nullptr;  // a campaign run needs the truth, not the log
    aircraft::fly_into(flight_config(scenario), duration, seed, run, f, options);
    require(f.body.size() >= 2 && f.body[1].t - f.body[0].t == out->period, "scenario.truth_rate_hz",
            scenario.truth_rate_hz, "must be the 6-DOF flight's truth rate");
    out->flight = summarize_flight(f);
    if (flight) {
      out->body = f.body;
      out->w_gust_mps = f.w_gust_mps;
      out->w_gust_state = f.w_gust_state;
      *flight = std::move(f);
    } else {
      out->body = std::move(f.body);
      out->w_gust_mps = std::move(f.w_gust_mps);
      out->w_gust_state = std::move(f.w_gust_state);
    }
  } else {
    const aircraft::KinematicTrajectory traj(scenario.trajectory);
    require(duration > 0 && duration <= traj.duration(), "scenario.duration_s", scenario.duration_s,
            "must be > 0 and no longer than the route");
    require(duration % out->period == 0, "scenario.duration_s", scenario.duration_s,
            "must be a whole number of truth periods");
    out->body = traj.sample(out->period);
    out->body.resize(static_cast<std::size_t>(duration / out->period) + 1);
  }
  std::vector<earth::Pva> pva;
  pva.reserve(out->body.size());
  for (const auto& s : out->body) pva.push_back(s.pva);
  out->egi_imu = nav::inverse_ins({}, pva, to_seconds(out->period));
  return out;
}

std::shared_ptr<const SensorTruth> make_sensor_truth(const BodyTruth& body, const SensorSpec& truth_sensors,
                                                     std::uint64_t seed, std::uint64_t run) {
  auto out = std::make_shared<SensorTruth>();
  const nav::SensorMount mount = radar_mount(truth_sensors);
  mount.validate("sensors.radar_imu");
  out->radar.reserve(body.body.size());
  if (truth_sensors.radar_vibration == SensorSpec::Vibration::off) {
    for (const auto& s : body.body) out->radar.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, mount));
  } else {
    require(truth_sensors.radar_vibration == SensorSpec::Vibration::nose, "sensors.radar_imu.vibration",
            static_cast<int>(truth_sensors.radar_vibration), "must be \"off\" or \"nose\"");
    const aircraft::VibrationConfig preset = aircraft::VibrationConfig::nose_preset();
    aircraft::StructuralVibration vib(preset, to_seconds(body.period), seed, run, 1);
    out->modal.resize(body.body.size());
    for (std::size_t k = 0; k < body.body.size(); ++k) {
      const aircraft::TruthSample& s = body.body[k];
      // The vertical gust at sample k drives the step from k (turbulence buffeting).
      const aircraft::VibrationSample v = vib.step(k < body.w_gust_mps.size() ? body.w_gust_mps[k] : 0.0);
      out->radar.push_back(nav::sensor_pva(s.pva, s.omega_nb_b, mount, v.d_m, v.theta_rad, v.v_mps));
      for (int i = 0; i < preset.num_modes; ++i) {  // nav::StationModes's normalised (η, η̇/ω)
        const auto j = static_cast<std::size_t>(i);
        out->modal[k][2 * j] = v.eta[j];
        out->modal[k][2 * j + 1] = v.eta_dot[j] / (2.0 * std::numbers::pi * preset.modes[j].frequency_hz);
      }
    }
  }
  out->radar_imu = nav::inverse_ins({}, out->radar, to_seconds(body.period));
  return out;
}

SharedTruth make_shared_truth(const Campaign& campaign) {
  SharedTruth s;
  if (!trajectory_shared(campaign)) return s;
  try {
    s.body = make_body_truth(campaign.nominal.scenario, campaign.seed, 0);
    if (radar_truth_shared(campaign)) s.sensors = make_sensor_truth(*s.body, campaign.nominal.truth);
  } catch (const std::exception& e) {
    s = SharedTruth{};
    s.failure = e.what();
  }
  return s;
}

namespace {

/// One run; `setup` null means: apply `sample` to the campaign (a failure there is the run's).
RunResult run_impl(const Campaign& campaign, const RunSetup* setup, std::vector<SampledValue> sample,
                   std::uint64_t run, const SharedTruth& shared, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RunResult r;
  r.run = run;
  r.sample = std::move(sample);
  Ticks sim_time = 0;
  try {
    RunSetup applied;
    if (!setup) applied = apply_sample(campaign, r.sample);
    simulate(campaign, setup ? *setup : applied, run, shared, options, r, sim_time);
  } catch (const nav::DivergenceError& e) {
    r.status = RunStatus::diverged;
    r.reason = e.what();
    sim_time = e.time();
  } catch (const std::exception& e) {
    r.status = RunStatus::failed;
    r.reason = e.what();
  }
  if (r.status != RunStatus::ok) {
    for (FilterRun& f : r.filters) set_all_nan(f);
  }
  r.end_time_s = to_seconds(sim_time);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

RunResult run_setup(const Campaign& campaign, const RunSetup& setup, std::vector<SampledValue> sample,
                    std::uint64_t run, const SharedTruth& shared, const RunOptions& options) {
  return run_impl(campaign, &setup, std::move(sample), run, shared, options);
}

RunResult run_one(const Campaign& campaign, const DispersionSampler& sampler, std::uint64_t run,
                  const SharedTruth& shared, const RunOptions& options) {
  return run_impl(campaign, nullptr, sampler.sample(run), run, shared, options);
}

}  // namespace navmc::engine
