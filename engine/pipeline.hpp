#pragma once
/// @file pipeline.hpp
/// One run of a campaign, end to end: truth → IMUs → EGI → radar filter → analysis.
///
///  1. Truth. The body (EGI reference point = the centre of gravity) trajectory at the truth
///     rate, from the kinematic generator or from one flight of the 6-DOF F-16
///     (aircraft::fly: trim, autopilot, wind and Dryden turbulence); the radar IMU's trajectory
///     through its true mount (lever arm and mounting, nav::sensor_pva), with the structural
///     vibration at the station when it is on (driven by the flight's vertical gust); the true
///     increments of each IMU by the inverse INS. Without turbulence, vibration or dispersions
///     of the scenario or the true mount these are the same in every run, so the runner builds
///     them once and shares them (read-only, `SharedTruth`); turbulence is drawn from the
///     run's own stream (seed, run), so a turbulent flight is flown per run. A flight that
///     fails (an untrimmable start, a flight out of the model's domain) is a failed run.
///  2. Sensors. Each IMU's errors (imu::ImuErrorModel, instance 0 = EGI IMU, 1 = radar IMU)
///     from its true grade. The EGI is either statistical (truth + Table 1 errors with the
///     true σ, reporting the assumed σ) or loosely coupled: its own 21-state filter on the
///     EGI IMU aided by Gauss–Markov GNSS fixes at the true antenna (the receiver reports the
///     assumed σ), whose estimate (σ from its P) is the EGI output at the EGI rate.
///  3. Radar filter: nav::RadarNavigator on the radar IMU with the assumed lever arm and
///     mounting, aided at every EGI output.
///  4. Analysis at the record epochs (t = k / record.timeseries_rate_hz, k = 1 … T, whether or
///     not a filter is aided then): the error against truth in the filter's error-state
///     coordinates — after that epoch's update if the filter is updated at it, else the
///     propagated estimate — its 1σ from P, the full NEES and the NEES of each 3-state block,
///     the NIS of each measurement type updated at that epoch, and whether it was updated
///     (`aided`). Per-run metrics are reductions over the record epochs
///     (analysis::block_error_stats_all, analysis::convergence_time; mean NEES), except the
///     mean NIS of each type, which is over every update, and the a priori metrics: ‖e‖ of each
///     block and the NEES just before every update (RMS, max, mean over the run's updates).
///     The metrics depend only on (campaign, seed, run), never on whether full-rate series are
///     kept (rerun) — a rerun reproduces a row bit for bit.
///  5. Aiding outages (ScenarioSpec::outages): an aiding epoch of a filter inside an outage of
///     its aiding delivers nothing (the source still produces its message, so its error
///     processes advance as without the outage). Every filter's drift over each outage k is
///     measured: ‖e‖ of each block at every IMU step from the outage's start until the
///     filter's first update at or after its end (the max), ‖e‖ and the NEES just before that
///     update (final, nees_end); NaN if the run ends first.
///
/// The covariance. At every aiding epoch of a filter — an update or not (an outage, an
/// invalid fix) — the pipeline brings its covariance to the epoch (Navigator::
/// flush_covariance, what an update does first), so the a priori P is current and an outage
/// does not change the covariance's schedule. Between aiding epochs P is current on the
/// covariance grid when the covariance period divides the aiding period; a record epoch that
/// is not an aiding epoch must lie on that grid (record_period_fits()), so recording never
/// touches a filter. Campaigns whose record epochs are all update epochs are unchanged.
///
/// The filters assume the IMU model of the *assumed* grade: white-noise PSDs from ARW/VRW;
/// biases as a random walk whose initial σ covers the turn-on bias, the flicker generator's
/// total variance and (gyro) the g-sensitivity; scale factors as random constants with the
/// grade's σ; all PSDs times the filter's process_noise_scale.
///
/// A diverging filter (nav::DivergenceError) ends the run as `diverged` at that time; any
/// other exception as `failed` with its message. Series stop at the last recorded epoch.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string_view>
#include <utility>
#include <string>
#include <vector>

#include "aircraft/flight.hpp"
#include "aircraft/truth.hpp"
#include "core/state_layout.hpp"
#include "analysis/consistency.hpp"
#include "core/time.hpp"
#include "engine/campaign.hpp"
#include "imu/error_model.hpp"
#include "nav/navigator.hpp"
#include "nav/strapdown.hpp"

namespace navmc::engine {

/// What a 6-DOF flight did, reduced to the per-run figures the results file keeps.
struct FlightSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool flown = false;                   ///< the truth came from a 6-DOF flight (false: kinematic, or it failed)
  double max_lateral_miss_m = kNaN;     ///< [m] max |lateral miss| over the waypoint passes (NaN: none passed)
  double max_vertical_miss_m = kNaN;    ///< [m] max |vertical miss| over them
  std::int64_t waypoints_passed = 0;    ///< [-]
  bool route_complete = false;          ///< every waypoint passed
  std::int64_t saturated_steps = 0;     ///< [-] dynamics steps with a control clipped to its range
  double trim_residual = kNaN;          ///< [-] WindTrim::residual, the steady state's cost at the start
};
FlightSummary summarize_flight(const aircraft::FlightResult& flight);

/// The true motion shared by runs (read-only once built).
struct BodyTruth {
  Ticks period = 0;                             ///< [ns] truth sample period (= IMU period)
  std::vector<aircraft::TruthSample> body;      ///< k = 0 … N (N periods)
  std::vector<ImuIncrement> egi_imu;       ///< true increments of the EGI IMU (at the body), N
  /// [m/s] vertical gust (body z) at each truth sample, N + 1 (6-DOF; empty: still air), the
  /// structural vibration's turbulence input (FlightResult::w_gust_mps).
  std::vector<double> w_gust_mps;
  /// The vertical gust's normalised forming-filter states at each truth sample, N + 1 (6-DOF;
  /// empty: still air): the truth of the radar filter's gust states.
  std::vector<std::array<double, 2>> w_gust_state;
  FlightSummary flight;                         ///< the 6-DOF flight's figures (flown = false otherwise)
};
struct SensorTruth {
  std::vector<earth::Pva> radar;                ///< the radar IMU's true PVA, k = 0 … N
  std::vector<ImuIncrement> radar_imu;     ///< its true increments, N
  /// The station's modal states at each sample, k = 0 … N (nav::NavigatorTruth::modal; empty
  /// without vibration).
  std::vector<std::array<double, 8>> modal;
};

/// The error configuration of one IMU as the world has it: its grade preset, with the
/// triad misalignment zeroed unless `spec.misalignment`. `field` names the grade in errors.
imu::ImuErrorConfig imu_errors(const ImuSpec& spec, const std::string& field);

/// Builds the body truth of a scenario: the kinematic trajectory, or the 6-DOF flight of
/// flight_config(scenario) with the turbulence stream of (seed, run) (the kinematic truth
/// ignores both). Throws ConfigError for an infeasible scenario, aircraft::f16::TrimError for
/// an untrimmable start, std::runtime_error for a flight that leaves the model's domain. If
/// `flight` is not null (6-DOF only) it receives the whole flight (log, passes, trim).
std::shared_ptr<const BodyTruth> make_body_truth(const ScenarioSpec& scenario, std::uint64_t seed = 0,
                                                 std::uint64_t run = 0, aircraft::FlightResult* flight = nullptr);
/// The radar IMU's truth: the body truth through the radar's true mount (lever arm and
/// mounting), plus, when `truth_sensors.radar_vibration` is not "off", the structural vibration
/// at the station (a translation added to the lever arm, a small rotation composed with the
/// mounting, its velocity added to the sensor's; models/aircraft/vibration.hpp), drawn from the
/// run's vibration stream (seed, run) and driven at each truth sample by the body truth's
/// vertical gust (StructuralVibration::step(w_gust); zero in still air). The increments come
/// from the inverse INS of that PVA sequence, so inverse INS then strapdown reproduces it
/// (vibration included).
std::shared_ptr<const SensorTruth> make_sensor_truth(const BodyTruth& body, const SensorSpec& truth_sensors,
                                                     std::uint64_t seed = 0, std::uint64_t run = 0);

enum class RunStatus : std::uint8_t { ok = 0, diverged = 1, failed = 2 };
const char* to_string(RunStatus s);

/// Number of record epochs, one every `record_period`, in `duration` (the first at
/// `record_period`).
std::int64_t record_epochs(Ticks duration, Ticks record_period);

/// The scale-factor convergence of one block of a filter's layout (one result per state).
struct BlockConvergence {
  std::string block;                                 ///< "s_a", "s_g"
  double threshold = 0.0;                            ///< [block unit] the campaign's threshold
  std::vector<analysis::ConvergenceResult> axes;     ///< one per state of the block
};
/// The blocks whose convergence a campaign measures, with their thresholds (AnalysisSpec):
/// the accelerometer and gyro scale factors.
std::vector<std::pair<std::string, double>> convergence_thresholds(const AnalysisSpec& a);

/// One quantity of a navigator's state as a rerun file holds its truth and estimate.
struct StateQuantity {
  const char* name;
  int size;
  const char* unit;  ///< UDUNITS
};
/// The columns of FilterRun::Full::truth and ::estimate: geodetic latitude, longitude and
/// height, the Earth-relative velocity (NED), the 3-2-1 Euler attitude (roll, pitch, yaw) of
/// the IMU's body axes, and the IMU errors the filter estimates (bias and scale factor of
/// the accelerometers and gyros; the truth's are the world's current values).
inline constexpr std::array<StateQuantity, 9> kStateQuantities = {{{"latitude", 1, "rad"},
                                                                   {"longitude", 1, "rad"},
                                                                   {"height", 1, "m"},
                                                                   {"velocity", 3, "m/s"},
                                                                   {"attitude", 3, "rad"},
                                                                   {"b_a", 3, "m/s2"},
                                                                   {"b_g", 3, "rad/s"},
                                                                   {"s_a", 3, "1"},
                                                                   {"s_g", 3, "1"}}};
inline constexpr int kStateColumns = 21;
/// The kStateColumns values of a navigator state, appended to `to`.
void append_state_columns(std::vector<double>& to, const nav::InsState& x);

/// The recorded history and the metrics of one filter in one run, laid out as its
/// navigator's state layout and measurement types say (n states, B blocks, T types).
struct FilterRun {
  std::string name;                          ///< the navigator's name ("egi", "radar")
  StateLayout layout;
  std::vector<MeasurementTypeInfo> types;

  std::int64_t epochs = 0;          ///< record epochs planned (the campaign's grid)
  std::int64_t recorded = 0;        ///< record epochs reached (< epochs if the run ended early)
  std::vector<double> error;        ///< (recorded × n) estimate − truth, error-state coordinates
  std::vector<double> sigma;        ///< (recorded × n) 1σ from P
  std::vector<double> nees;         ///< (recorded) full-state NEES
  /// (recorded) NEES of the 21 inertial error states alone (pos … s_g: their marginal, the
  /// navigator's other states' share of P_ii included); = nees where the layout has no others
  std::vector<double> nees_inertial;
  std::vector<double> nees_block;   ///< (recorded × B) NEES per block
  std::vector<double> nis;          ///< (recorded × T) NIS per measurement type at that epoch (NaN if none)
  std::vector<std::uint8_t> aided;  ///< (recorded) 1 if the filter was updated at that epoch

  // Metrics (NaN when the run did not end ok).
  std::vector<analysis::BlockErrorStats> blocks;  ///< B
  double nees_mean = 0.0;                         ///< over the record epochs
  double nees_inertial_mean = 0.0;                ///< over the record epochs
  std::vector<double> nees_block_mean;            ///< B
  std::vector<double> nis_mean;                   ///< T, over every update of that type (NaN if none)
  std::vector<std::int64_t> nis_count;            ///< T, updates of that type (applied)
  /// T, updates of that type its gate skipped (a tightly coupled EGI's per-satellite exclusion)
  std::vector<std::int64_t> rejected_count;
  std::vector<BlockConvergence> convergence;      ///< the layout's blocks of convergence_thresholds()
  /// [s] AnalysisSpec::attitude_at_s (A times; empty without an "att" block), and the attitude
  /// error δψ (NED rotation vector: north and east tilt, heading) and its 1σ at each of them
  /// (A × 3) [rad]; NaN at a time the run did not reach.
  std::vector<double> attitude_at_s, attitude_at_error, attitude_at_sigma;
  // A priori: just before each update, over every update of the run.
  std::vector<double> rms_prior;  ///< B [block unit] √(mean over updates of ‖e_block‖²)
  std::vector<double> max_prior;  ///< B [block unit] max over updates of ‖e_block‖
  double nees_prior_mean = 0.0;   ///< [-] mean over the record epochs with an update of the full NEES just before it
  /// The drift over one aiding outage (ScenarioSpec::outages; NaN: not reached).
  struct OutageDrift {
    std::vector<double> final;  ///< B [block unit] ‖e_block‖ just before the first update at or after its end
    std::vector<double> max;    ///< B [block unit] max ‖e_block‖ over every IMU step from its start to then
    double nees_end = 0.0;      ///< [-] the full NEES just before that update
  };
  std::vector<OutageDrift> outages;  ///< one per outage of the campaign, in file order

  /// Full-rate history (rerun only): every aiding epoch (updated or not), with what a
  /// diagnosis needs besides the errors: the truth and the estimate at each of those epochs,
  /// and every update's innovation with its covariance.
  struct Full {
    std::vector<double> t_s, error, sigma, nees, nees_inertial, nees_block, nis;  ///< as above, one row per aiding epoch
    std::vector<std::uint8_t> aided;
    /// (rows × kStateColumns) the navigator's truth and its solution (after that epoch's
    /// update), in the columns of kStateQuantities.
    std::vector<double> truth, estimate;
    /// Every update of one measurement type, in time order (U of them).
    struct Innovations {
      std::vector<double> t_s;  ///< (U) [s]
      std::vector<double> nu;   ///< (U × dim) [type unit] the innovation
      std::vector<double> S;    ///< (U × dim × dim) [type unit²] its covariance, row-major
      std::vector<double> nis;  ///< (U) [-] νᵀ S⁻¹ ν
      std::vector<std::uint8_t> rejected;  ///< (U) 1: refused (outside its gate), the filter stopped there
    };
    std::vector<Innovations> innovations;  ///< one per measurement type
  };
  std::unique_ptr<Full> full;

  int states() const { return layout.dim(); }
  int num_blocks() const { return layout.num_blocks(); }
  int num_types() const { return static_cast<int>(types.size()); }
};

/// A FilterRun laid out for a navigator (its name, layout and measurement types), with the
/// convergence blocks of `analysis` that its layout has, `outages` outage drifts, every metric
/// NaN and no history.
FilterRun make_filter_run(const std::string& name, const StateLayout& layout,
                          std::span<const MeasurementTypeInfo> types, const AnalysisSpec& analysis,
                          std::size_t outages);

struct RunResult {
  std::uint64_t run = 0;
  RunStatus status = RunStatus::ok;
  std::string reason;                 ///< empty when ok
  double end_time_s = 0.0;            ///< [s] simulated time reached (the divergence time if diverged)
  double wall_time_s = 0.0;           ///< [s] wall-clock cost of the run
  std::vector<SampledValue> sample;   ///< the sampled dispersions
  /// Every navigator of the run, in the order the pipeline runs them (an EGI filter before
  /// the radar filter it aids).
  std::vector<FilterRun> filters;
  const FilterRun* find_filter(std::string_view name) const;
  /// The filter of that name; throws std::out_of_range if the run has none.
  const FilterRun& filter(std::string_view name) const;
  /// The loosely coupled EGI's GNSS receiver over the run (zero otherwise).
  struct GnssStats {
    std::int64_t fixes = 0;           ///< [-] epochs with a solution
    std::int64_t outages = 0;         ///< [-] epochs without one (fewer than 4 satellites)
    double mean_satellites = 0.0;     ///< [-] satellites used, mean over the solutions (NaN: none; 0: not modelled)
    double mean_pdop = 0.0;           ///< [-] PDOP, mean over the solutions (NaN: none; 0: not modelled)
  } gnss;
  /// What the radar filter was aided with: the EGI output (statistical, or the EGI filter's
  /// estimate) against the body truth at every output, the aiding error the radar filter
  /// sees. RMS of the 3-D position error [m], velocity error [m/s] and attitude error angle
  /// [rad] over the outputs of the run (NaN: none reached, or the run did not end ok).
  struct EgiOutputStats {
    std::int64_t outputs = 0;  ///< [-] EGI outputs the radar filter was updated with
    double pos_rms_m = std::numeric_limits<double>::quiet_NaN();
    double vel_rms_mps = std::numeric_limits<double>::quiet_NaN();
    double att_rms_rad = std::numeric_limits<double>::quiet_NaN();
  } egi_output;
  /// The 6-DOF flight of the run (flown = false with the kinematic truth, or when the flight
  /// itself failed). Kept when the filter diverges: it is the truth's, not the filter's.
  FlightSummary flight;
};

/// Truth a runner may share between runs; null members are built per run.
struct SharedTruth {
  std::shared_ptr<const BodyTruth> body;
  std::shared_ptr<const SensorTruth> sensors;
  /// Not empty if the truth every run shares could not be built (e.g. the 6-DOF flight left
  /// the model's domain): every run then fails with this reason.
  std::string failure;
};

struct RunOptions {
  bool full_rate = false;  ///< keep FilterRun::full (every update)
};

/// Runs one run of `campaign`: samples its dispersions (from `sampler`), applies them, and
/// simulates. Never throws for a run's own failure (status and reason say it); throws only
/// for a run index out of range.
RunResult run_one(const Campaign& campaign, const DispersionSampler& sampler, std::uint64_t run,
                  const SharedTruth& shared, const RunOptions& options = {});

/// The same with a given setup (no sampling); `sample` is copied into the result.
RunResult run_setup(const Campaign& campaign, const RunSetup& setup, std::vector<SampledValue> sample,
                    std::uint64_t run, const SharedTruth& shared, const RunOptions& options = {});

/// The truth a campaign can share (built here; empty members where dispersions or the
/// turbulence change it). Never throws for the truth's own failure (see SharedTruth::failure).
SharedTruth make_shared_truth(const Campaign& campaign);

}  // namespace navmc::engine
