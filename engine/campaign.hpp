#pragma once
/// @file campaign.hpp
/// A campaign file (TOML) resolved into typed, SI-unit settings: the scenario, the sensors as
/// the world has them (`truth`) and as the filters believe them (`assumed`), the filters'
/// tuning, the dispersions and their sampling, what to record and the convergence thresholds.
/// The file format is documented key by key in campaigns/README.md; this header is its
/// contract with the pipeline (engine/pipeline.hpp) and the runner.
///
/// Truth and assumption. Every sensor setting exists twice: `RunSetup::truth` (what the
/// world is: the IMU that generates the measurements, the lever arm the signals really
/// travel, the EGI's real error σ) and `RunSetup::assumed` (what the navigation software is
/// configured with: the filter's IMU model, its lever arm and mounting, the σ the EGI and the
/// receiver report). The campaign file's `[sensors.*]` sections set both. A dispersion
/// target selects which one it changes:
///   "sensors.radar_imu.lever_arm_m"        both (a different airframe: the filter knows it)
///   "truth.sensors.radar_imu.lever_arm_m"  the world only (a lever-arm error: the filter keeps the nominal)
///   "filter.sensors.radar_imu.lever_arm_m" the software only (a mis-surveyed lever arm)
/// `scenario.*` targets change the world, `filters.*` targets the software; neither takes a
/// prefix. The known targets and their kinds are `dispersion_targets()`, built from the
/// campaign's parameter table (engine/campaign_params.hpp), where each key is declared once
/// with its unit, range and side for the reader, the description and apply_sample alike.
///
/// Units. Key names carry the unit in the file (`alt_ft`, `mount_deg`, `sigma_att_deg`,
/// `scale_factor_converged_ppm`); every value is converted to SI once, here. Sampled
/// dispersion values are kept in the file's unit (that is what the results file records,
/// with the unit as an attribute) and converted when applied to a RunSetup.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aircraft/flight.hpp"
#include "aircraft/kinematic_trajectory.hpp"
#include "core/types.hpp"
#include "engine/dispersion.hpp"
#include "gnss/constellation.hpp"
#include "gnss/gnss_events.hpp"
#include "gnss/measurements.hpp"
#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/ins_estimator.hpp"
#include "core/units.hpp"

namespace navmc::engine {

/// The 6-DOF truth's settings (`scenario.truth = "aircraft_6dof"`; unused by the kinematic
/// truth). The wind is kept as the file gives it (speed and the direction it blows from);
/// flight_config() turns it into the model's NED vector.
struct SixDofSpec {
  /// Start, route, turbulence (level, spec), ground height, mass properties (xcg) and
  /// dynamics rate, resolved (SI; the parser starts from the route's preset,
  /// aircraft::paper_route() or aircraft::alignment_*_route(), which also sets the autopilot's
  /// wing rock; explicit waypoints start from paper_route()'s airframe and autopilot).
  /// `wind.steady_n_mps` and `truth_rate_hz` are set by flight_config(), from the fields
  /// below and the scenario.
  aircraft::FlightConfig flight;
  /// The preset route's waypoints are offsets from its start (`route = "paper_route"` or an
  /// `alignment_*` route): a start moved or turned (in the file or by a dispersion) moves and
  /// turns them with it. False for explicit `[[scenario.waypoints]]`, which stay where they are.
  bool route_relative = true;
  aircraft::FlightStart route_origin;  ///< the start the relative waypoints were given from
  double wind_speed_mps = 0.0;  ///< [m/s] steady wind speed (`scenario.wind.speed_mps`)
  /// [rad] meteorological direction: where the wind blows FROM, clockwise from north (a
  /// westerly is 270°, blowing toward the east).
  double wind_from_rad = 0.0;
};

/// Where the body truth comes from (`scenario.truth`).
enum class TruthSource {
  kinematic,      ///< a kinematic trajectory of legs (aircraft/kinematic_trajectory.hpp)
  aircraft_6dof,  ///< the 6-DOF F-16 flown by its autopilot (aircraft/flight.hpp)
};
/// The truth sources as the file spells them, in enum order.
const std::vector<std::string>& truth_source_names();
/// The routes as the file spells them, in ScenarioSpec::Route order.
const std::vector<std::string>& route_names();

/// A scheduled aiding outage (`[[scenario.outages]]`): during [start, start + duration) the
/// aiding named is not delivered. The source itself keeps running (the statistical EGI's and
/// the receiver's error processes advance at every epoch as without the outage: the world
/// goes on); only its messages are dropped. A message exactly at start + duration is delivered.
struct AidingOutage {
  enum class Aiding {
    egi,   ///< the radar filter gets no EGI outputs
    gnss,  ///< the loosely coupled EGI's filter gets no GNSS fixes (loosely coupled EGI only)
  };
  Aiding aiding = Aiding::egi;
  double start_s = 0.0;     ///< [s] from the flight's start, ≥ 0 (taken to the nearest ns)
  double duration_s = 0.0;  ///< [s] > 0; start + duration ≤ scenario.duration_s (the end to the nearest ns)
};
/// The aiding kinds as the file spells them, in AidingOutage::Aiding order.
const std::vector<std::string>& outage_aiding_names();
/// The GNSS event kinds as the file spells them (`[[scenario.gnss_events]]` kind), in
/// gnss::GnssEvent::Kind order: mask, remove, keep, step.
const std::vector<std::string>& gnss_event_kind_names();

/// The flight.
struct ScenarioSpec {
  TruthSource truth = TruthSource::kinematic;  ///< truth source
  /// A preset (kinematic: paper_weave_north, closure_2g; 6-DOF: paper_route; both: the
  /// transfer-alignment manoeuvres alignment_straight, alignment_wing_rock, alignment_s_turns,
  /// aircraft::alignment_*() as legs and aircraft::alignment_*_route() as waypoints), or
  /// explicit legs (kinematic [[scenario.legs]]) / waypoints (6-DOF [[scenario.waypoints]]).
  enum class Route {
    paper_weave_north,
    closure_2g,
    legs,
    paper_route,
    waypoints,
    alignment_straight,
    alignment_wing_rock,
    alignment_s_turns
  };
  Route route = Route::paper_weave_north;
  aircraft::KinematicTrajectoryConfig trajectory;  ///< kinematic truth: start and legs, resolved (SI)
  SixDofSpec six_dof;            ///< 6-DOF truth: start, waypoints, wind, airframe
  double duration_s = 0.0;       ///< [s] simulated length, > 0 (kinematic: ≤ the route's length)
  double truth_rate_hz = 100.0;  ///< [Hz] truth sample rate = IMU rate of both IMUs
  /// [ns since 1970-01-01T00:00:00Z, UTC] epoch of the flight's start (`scenario.epoch`).
  /// Recorded with each run; it places the flight among the satellites (the satellite GNSS
  /// source works in GPS time = UTC + leap seconds). Neither truth depends on it.
  std::int64_t epoch_ns = 0;
  /// Aiding outages, in file order (their start and duration are dispersible targets
  /// `scenario.outages[i].start_s`, `scenario.outages[i].duration_s`).
  std::vector<AidingOutage> outages;
  /// Events of the EGI's GNSS receiver (`[[scenario.gnss_events]]`, gnss/gnss_events.hpp: a
  /// raised mask, satellites lost, jamming, a range fault), in file order; they need the
  /// satellite receiver (sensors.gnss.source = "satellites") under an EGI filter. Their start
  /// and duration are dispersible targets `scenario.gnss_events[i].start_s`,
  /// `scenario.gnss_events[i].duration_s`; the kind and its values are not.
  std::vector<gnss::GnssEvent> gnss_events;

  bool is_six_dof() const { return truth == TruthSource::aircraft_6dof; }
};

/// [m/s] The NED air velocity of a steady wind of `speed_mps` blowing FROM `from_rad`
/// (clockwise from north): −speed · [cos from, sin from, 0] (a westerly, 270°, is [0, +speed, 0]).
Vec3 wind_from_direction_n(double speed_mps, double from_rad);

/// The 6-DOF model's configuration of a scenario: `six_dof.flight` with the steady wind from
/// the speed and direction, the scenario's truth rate, and, for a relative route whose start
/// was moved or turned, the waypoints moved with it. Does not validate.
aircraft::FlightConfig flight_config(const ScenarioSpec& scenario);

/// The turbulence severities and specifications as the file spells them, in enum order.
const std::vector<std::string>& turbulence_level_names();
const std::vector<std::string>& turbulence_spec_names();

/// The radar IMU station's vibration presets as the file spells them, in
/// SensorSpec::Vibration order.
const std::vector<std::string>& vibration_names();
/// The estimator types as the file spells them (`filters.<name>.type`), in enum order.
const std::vector<std::string>& estimator_type_names();
/// The names of nav::AidingErrorModel, in enum order (`filters.<name>.aiding_errors`).
const std::vector<std::string>& aiding_error_model_names();

/// One IMU: its grade preset and whether the triad's mounting misalignment is simulated
/// (neither filter has states for it, so the default leaves it out, as in the paper).
struct ImuSpec {
  std::string grade = "tactical_mems";  ///< a preset of imu::grade_presets()
  bool misalignment = false;
};

/// The sensors of one aircraft.
struct SensorSpec {
  ImuSpec radar_imu;
  Vec3 radar_lever_arm_m{6.2, 0.0, 0.4};  ///< [m] radar IMU from the EGI reference point, body axes
  Vec3 radar_mount_rad{0.0, 3.0 * units::kDeg_rad, 1.0 * units::kDeg_rad};  ///< [rad] roll, pitch, yaw of the radar IMU axes in body axes
  /// Structural vibration at the radar IMU station (`sensors.radar_imu.vibration`): off, or
  /// nose (aircraft::VibrationConfig::nose_preset()). Only the world's side matters: no
  /// filter models it.
  enum class Vibration { off, nose };
  Vibration radar_vibration = Vibration::off;

  /// The EGI: statistical (truth + errors), or its own filter on its IMU aided by GNSS
  /// position/velocity fixes (loosely coupled) or by each satellite's pseudorange and rate
  /// (tightly coupled, nav/egi_tightly_coupled.hpp; satellites only).
  enum class EgiMode { statistical, loosely_coupled, tightly_coupled };
  EgiMode egi_mode = EgiMode::statistical;
  /// Whether the EGI runs its own filter aided by GNSS (loosely or tightly coupled).
  bool egi_filter() const { return egi_mode != EgiMode::statistical; }
  /// Statistical EGI (truth + Table 1 errors). In `assumed`, the σ are what the EGI reports.
  /// rate_hz is also the EGI output rate in loosely coupled mode.
  nav::StatisticalEgiConfig egi;
  /// Loosely coupled EGI: its IMU (at the EGI reference point, body axes) and GNSS fixes.
  ImuSpec egi_imu{"tactical_rlg", false};
  /// Where the loosely coupled EGI's fixes come from: a receiver tracking the campaign's
  /// satellites (the default), or truth plus Gauss–Markov errors (`gnss`).
  enum class GnssSource { satellites, gauss_markov };
  GnssSource gnss_source = GnssSource::satellites;
  /// The simple fix model (source = gauss_markov); its rate_hz is also the satellite
  /// receiver's fix rate. In `assumed`, the σ the receiver reports.
  nav::GaussMarkovFixConfig gnss;
  /// The satellite receiver. In `truth`: the real error budget, clock, mask and signal
  /// delays; in `assumed`: the budget the receiver weights and reports with (its rate_hz is
  /// not used: sensors.gnss.rate_hz is in `gnss`).
  gnss::GnssReceiverConfig receiver;
  std::string gnss_errors = "paper";      ///< the budget preset the values start from
  std::string oscillator = "tcxo";        ///< the receiver clock preset
  bool correct_ionosphere = true;         ///< the receiver applies the Klobuchar model (assumed side)
  bool correct_troposphere = true;        ///< the receiver applies the troposphere model (assumed side)
  Vec3 antenna_lever_arm_m{-2.0, 0.0, -1.5};  ///< [m] GNSS antenna from the EGI reference point, body axes
};

/// Tuning of one navigation filter (the radar's, or the loosely coupled EGI's).
struct FilterSpec {
  /// The estimator (`filters.<name>.type`): extended or unscented (nav/estimators.hpp).
  nav::EstimatorType type = nav::EstimatorType::ekf;
  nav::UnscentedParams unscented;    ///< `filters.<name>.ukf_alpha|ukf_beta|ukf_kappa` (unscented only)
  double covariance_rate_hz = 10.0;  ///< [Hz] a divisor of the IMU rate
  /// [-] multiplies every assumed process-noise PSD (ARW², VRW², bias random walks); 1 = the
  /// model derived from the assumed IMU grade.
  double process_noise_scale = 1.0;
  double r_inflation = 1.0;          ///< [-] R = inflation × the aiding source's reported covariance
  /// How the filter models each IMU triad's in-run bias (engine/navigator_factory.cpp,
  /// bias_assumption): one state per axis, a Gauss–Markov process of the truth's stationary
  /// variance whose change over `bias_match_s` equals the truth's; the same state for the slow
  /// part only (the turn-on bias and the flicker components of τ ≥ `bias_white_below_s`), the
  /// faster components taken for white rate noise (split); or a random walk of PSD B².
  enum class BiasModel : int { gauss_markov, random_walk, split };
  BiasModel bias_model = BiasModel::gauss_markov;
  double bias_match_s = 3.0;         ///< [s] gauss_markov, split: the horizon its change is matched at
  double bias_white_below_s = 10.0;  ///< [s] split: flicker components of shorter τ are white noise
  /// The gyros' own horizon and cut (0: bias_match_s, bias_white_below_s): a gyro bias is seen
  /// through the tilt and heading it causes, over longer spans than an accelerometer's.
  double gyro_bias_match_s = 0.0;
  double gyro_bias_white_below_s = 0.0;
  enum class Triad : int { accel, gyro };
  double match_s(Triad t) const { return t == Triad::gyro && gyro_bias_match_s > 0.0 ? gyro_bias_match_s : bias_match_s; }
  /// [s] The τ below which this filter takes the truth's flicker components of a triad for
  /// noise: what its bias states estimate is the truth's bias less those (0: the whole bias).
  double bias_truth_cut_s(Triad t) const {
    if (bias_model != BiasModel::split) return 0.0;
    return t == Triad::gyro && gyro_bias_white_below_s > 0.0 ? gyro_bias_white_below_s : bias_white_below_s;
  }
  bool use_attitude = true;          ///< radar only: aid with the EGI attitude
  bool use_position = true;          ///< radar only: aid with the EGI position (false: velocity matching)
  /// radar only, with a filter EGI and `augmented` or `schmidt`: carry the EGI's sensor errors
  /// (its biases and scale factors) beside its output errors (nav::RadarNavigatorConfig).
  bool egi_sensor_states = true;
  /// radar only: how it models the vibration it assumes at its station (the nose preset).
  enum class VibrationModel : int {
    states,  ///< the modes as states, forced in 6-DOF turbulence by the gust's (nav::StationModes);
             ///< extended filter (the unscented: white)
    white,   ///< the modes as white measurement noise (nav::RadarNavigatorConfig::vibration_cov_s)
  };
  VibrationModel vibration_model = VibrationModel::states;
  Vec3 init_sigma_pos_m{2.0, 2.0, 3.0};     ///< [m] initial 1σ NED; also the σ of the initial error drawn
  Vec3 init_sigma_vel_mps{0.1, 0.1, 0.1};   ///< [m/s]
  Vec3 init_sigma_att_rad{1e-3, 1e-3, 2e-3};///< [rad]
  /// How the initial errors are drawn from those σ (`init_error_draw`): normal, or ±σ
  /// (nav::InitialErrorDraw::sign: a fixed magnitude, as an alignment study's "5° heading error").
  nav::InitialErrorDraw init_error_draw = nav::InitialErrorDraw::normal;
  double gate_probability = 1e-9;    ///< innovation gate (0 = off), see nav::InsFilterConfig
  /// How the filter treats its aiding source's correlated errors (nav::AidingErrorModel), with
  /// their σ and τ from the filter side (radar: `filter.sensors.egi.*`; egi: `filter.sensors.gnss.*`).
  nav::AidingErrorModel aiding_errors = nav::AidingErrorModel::white;
  double aiding_white_fraction = 0.01;  ///< augmented, schmidt: the reported variance's share left white in R
  /// Tightly coupled EGI only (nav::EgiTightlyCoupledConfig): its receiver channels, and the
  /// tail probability of its per-satellite gate (an innovation outside it is skipped and recorded).
  int channels = 12;
  double satellite_gate_probability = 1e-5;
};

/// Everything one run needs besides its index and the seed.
struct RunSetup {
  ScenarioSpec scenario;
  SensorSpec truth;
  SensorSpec assumed;
  FilterSpec radar_filter;
  FilterSpec egi_filter;
};

/// What the results file keeps.
struct RecordSpec {
  /// [Hz] rate of the record epochs (the decimated time series, the per-run metrics over
  /// record epochs, the /stats epochs). For each filter its period must be a whole number of
  /// the filter's aiding periods (every record epoch is an aiding epoch), or, when the
  /// filter's covariance period divides its aiding period, a whole number of covariance
  /// periods (the covariance is current at every one of them; pipeline.hpp).
  double timeseries_rate_hz = 1.0;
  /// The first N runs (by index) keep their decimated time series in /timeseries; 0 = none.
  /// Capped at the number of runs.
  std::int64_t full_timeseries_runs = 20;
};

/// Whether a filter's covariance is current at every record epoch without the record
/// touching the filter: the record period is a whole number of its aiding periods (every
/// record epoch is an aiding epoch, where the pipeline brings P to the epoch), or its
/// covariance period divides its aiding period and the record period (P is propagated on
/// that grid). [ns] each.
bool record_period_fits(Ticks record_period, Ticks aiding_period, Ticks covariance_period);

/// Campaign statistics settings.
struct AnalysisSpec {
  double sf_threshold_accel = 100e-6;  ///< [-] scale-factor convergence threshold (file: ppm)
  double sf_threshold_gyro = 100e-6;   ///< [-]
  /// [rad] Attitude convergence threshold (file: `attitude_converged_deg`; 0: not measured):
  /// each attitude axis of each filter (the NED components of δψ: north and east tilt,
  /// heading) gets its convergence time as a scale factor does (block "att"); a run is
  /// aligned when every axis converged by covariance and by error (summary.hpp).
  double attitude_threshold = 0.0;
  /// [s] Times at which each filter's attitude error and 1σ are kept per run (file:
  /// `attitude_at_s`; record epochs, increasing; empty: none).
  std::vector<double> attitude_at_s;
  double chi2_probability = 0.95;      ///< two-sided probability of the ANEES/ANIS bounds
  /// Dispersed targets (or `target[i]`, or "cell") whose groups of runs get their own
  /// statistics (engine/groups.hpp); empty: none, or "cell" for a grid campaign.
  std::vector<std::string> group_by;
  int group_bins = 4;  ///< equal-probability bins of a continuous target in group_by
};

/// `[limits]`: what a campaign may cost, checked when the file is read (campaign_footprint()).
struct LimitsSpec {
  /// [GiB] memory the campaign may imply (runs in flight × threads + statistics); 0 = 3/4 of
  /// this machine's physical memory.
  double memory_gib = 0.0;
  /// truth samples per run (duration_s × truth_rate_hz): the time a run costs.
  double samples_per_run = 1e8;
};

/// The memory a campaign implies (estimated from its sizes; campaign_limits.cpp).
struct CampaignFootprint {
  double truth_samples_per_run = 0;
  double record_epochs = 0;
  double run_bytes = 0;         ///< one run in flight: its truth, sensors, filters and record
  double statistics_bytes = 0;  ///< the writer's exact sums (campaign, groups), buffered series; a Latin hypercube's permutations
  double total_bytes(int threads) const { return threads * run_bytes + statistics_bytes; }
};
struct Campaign {
  std::string name;
  std::uint64_t runs = 1;
  std::uint64_t seed = 0;
  SamplingMethod sampling = SamplingMethod::monte_carlo;
  int grid_repeats = 1;
  RunSetup nominal;
  std::vector<Dispersion> dispersions;  ///< targets as written, e.g. "truth.sensors.radar_imu.lever_arm_m"
  RecordSpec record;
  AnalysisSpec analysis;
  LimitsSpec limits;
  /// `sensors.gnss.constellation` as written: "builtin", or a RINEX navigation or SP3 file
  /// (relative paths from the campaign file's folder), and the source loaded from it, shared
  /// by every run (truth and receiver see the same satellites).
  std::string constellation = "builtin";
  std::shared_ptr<const gnss::SatelliteSource> satellites;
  /// `sensors.gnss.truth_orbits`: "" (the true satellites are `satellites`), or an SP3 file
  /// whose precise orbits and clocks are the true satellites while the receiver keeps using
  /// `satellites` (a broadcast file): the orbit and clock errors of eq. 8 are then real.
  std::string truth_orbits;
  std::shared_ptr<const gnss::SatelliteSource> true_satellites;  ///< = satellites when truth_orbits is ""

  std::string file;                    ///< the file name used in messages
  std::string text;                    ///< the campaign file's text, as read
  std::vector<std::string> overrides;  ///< the --set key=value strings, in order
};

/// The memory and time `c` implies.
CampaignFootprint campaign_footprint(const Campaign& c);
/// [bytes] limits.memory_gib, or 3/4 of this machine's physical memory when it is 0.
double memory_limit_bytes(const Campaign& c);
/// Why `threads` concurrent runs of `c` would exceed its memory limit ("" if they would not):
/// the figures, the limit and how to raise it.
std::string memory_violation(const Campaign& c, int threads);

/// Why `name` cannot name a campaign ("" if it can): the default output is
/// results/<name>.h5, so a name is one file name in that folder: not empty, at most 200
/// bytes, no '/', '\\' or control character, not starting with '.' (hidden files, "..").
std::string campaign_name_violation(const std::string& name);

/// Parses and validates a campaign file. `overrides` are `key.path=value` strings (the CLI's
/// --set) applied on top of the file before it is read: the value is TOML
/// (`campaign.runs=200`, `sensors.radar_imu.lever_arm_m=[6.0,0,0.4]`), and a value that is
/// not valid TOML is taken as a string (`sensors.radar_imu.grade=tactical_rlg`).
/// Throws CampaignError (file:line:column: key path: rule) for every mistake: syntax, unknown
/// key, wrong type, out-of-range value, unknown preset or dispersion target, a dispersion
/// whose kind does not suit its target, bad sampling settings (a grid whose combinations ×
/// repeats ≠ runs). An error in an override names `--set[i]` as the file.
Campaign load_campaign(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});
/// The same from text; `file` names it in errors.
Campaign parse_campaign(std::string_view text, std::string file, const std::vector<std::string>& overrides = {});

/// What a dispersion target holds.
enum class TargetKind {
  number,  ///< a scalar (numeric distributions, grid)
  vec3,    ///< three components (numeric distributions, per axis or shared)
  preset,  ///< a string from a list (choice only)
  time,    ///< an epoch (uniform_time only)
};

struct TargetInfo {
  std::string target;  ///< without the truth./filter. prefix, e.g. "sensors.radar_imu.lever_arm_m"
  TargetKind kind = TargetKind::number;
  std::string units;   ///< UDUNITS spelling of the sampled value ("m", "degree", "1", "ns")
  bool prefixable = false;  ///< true for sensors.*: truth./filter. prefixes allowed
  /// true if the target changes the body truth trajectory (scenario.start.*, scenario.wind.*,
  /// scenario.xcg): such a campaign cannot share the truth between runs.
  bool changes_trajectory = false;
  std::vector<std::string> options;  ///< preset targets: the allowed strings
  /// The truth source the target applies to ("kinematic", "aircraft_6dof"), or "" for both;
  /// a campaign with the other truth rejects it.
  std::string truth_only;
};

/// Every target a dispersion may name (without prefixes).
const std::vector<TargetInfo>& dispersion_targets();
/// The target info for a dispersion target as written (prefix stripped); nullptr if unknown.
const TargetInfo* find_target(std::string_view target);

/// The RunSetup of one run: the nominal one with the sampled values applied (in dispersion
/// order). Throws ConfigError naming the target if an applied value makes a setting invalid
/// (e.g. a sampled covariance rate that does not divide the IMU rate) — the runner records
/// that run as failed.
RunSetup apply_sample(const Campaign& campaign, const std::vector<SampledValue>& sample);

/// True if every run flies the same body truth: no dispersion changes the trajectory, and
/// (6-DOF) there is no turbulence, whose stream is the run's own.
bool trajectory_shared(const Campaign& campaign);
/// True if, in addition, the radar IMU's true mount (lever arm and mounting) is the same in
/// every run, so the radar IMU's true increments can be shared too.
bool radar_truth_shared(const Campaign& campaign);

/// The resolved campaign as readable text (TOML-like, values in SI with their units, every
/// default shown), for `navmc validate`.
std::string describe(const Campaign& campaign);

/// The sampler of a campaign's dispersions.
DispersionSampler make_sampler(const Campaign& campaign);

}  // namespace navmc::engine

namespace navmc::engine {

/// An epoch [ns since 1970-01-01T00:00:00Z, UTC] as RFC 3339 text, e.g.
/// "2021-02-23T00:00:00Z" or "2020-06-25T13:44:02.5Z" (fractional seconds only when
/// non-zero, trailing zeros dropped): how `scenario.epoch` and uniform_time samples are shown.
std::string format_epoch_utc(std::int64_t epoch_ns);
/// The inverse: an RFC 3339 date-time with a zone ("2020-06-25T12:00:00Z",
/// "2021-02-23T09:00:00+09:00", fractional seconds allowed) as ns since 1970 UTC; nullopt if
/// the text is not one.
std::optional<std::int64_t> parse_epoch_utc(const std::string& text);

}  // namespace navmc::engine
