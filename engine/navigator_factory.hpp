#pragma once
/// @file navigator_factory.hpp
/// The one place a run's navigators are built from the campaign's settings: which filters
/// exist (the radar's always; the EGI's own filter when the EGI is loosely coupled), which
/// estimator each runs (`filters.<name>.type`, nav/estimators.hpp), their tuning from the
/// assumed IMU grade (see filter_config()), their assumed lever arms and mountings, their
/// initial errors (each from its own filter_init stream), which IMU drives each and what
/// aids it. The pipeline iterates what this builds; the results writer lays out its file
/// from navigator_plans(), which describes the same navigators without running anything.
///
/// The filters assume the IMU model of the *assumed* grade: white-noise PSDs from ARW/VRW;
/// biases as a random walk whose initial σ covers the turn-on bias, the flicker generator's
/// total variance and (gyro) the g-sensitivity; scale factors as random constants with the
/// grade's σ; all PSDs times the filter's process_noise_scale.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aircraft/vibration.hpp"
#include "core/state_layout.hpp"
#include "core/time.hpp"
#include "engine/campaign.hpp"
#include "nav/ins_estimator.hpp"
#include "nav/navigator.hpp"
#include "nav/navigators.hpp"
#include "nav/sensor_mount.hpp"

namespace navmc::engine {

/// The IMU whose increments drive a navigator.
enum class ImuSource : std::uint8_t { egi_imu, radar_imu };
/// What aids it.
enum class AidingSource : std::uint8_t {
  gnss,  ///< the EGI's GNSS fixes at the antenna (loosely coupled), or its receiver's observation epochs (tightly)
  egi,   ///< the EGI's navigation output (statistical, or the EGI navigator's)
};

/// A navigator of one run with its wiring.
/// [s] Per triad, the τ below which a filter takes its IMU's flicker components for noise
/// (FilterSpec::bias_truth_cut_s; 0: its bias states estimate the whole bias).
struct BiasCuts {
  double accel_s = 0.0;
  double gyro_s = 0.0;
};

struct NavigatorSlot {
  std::unique_ptr<nav::Navigator> navigator;
  ImuSource imu = ImuSource::radar_imu;
  AidingSource aiding = AidingSource::egi;
  Ticks aiding_period = 0;  ///< [ns] interval of its aiding messages
  /// Its bias states estimate its IMU's bias less the flicker components of shorter τ.
  BiasCuts bias_cuts;
};

/// What the results file needs to know of a navigator before any run.
struct NavigatorPlan {
  std::string name;
  StateLayout layout;
  std::vector<MeasurementTypeInfo> types;
  Ticks aiding_period = 0;  ///< [ns]
};

/// The navigators of one run of `setup` (a run of `campaign`: its receiver's satellites), in
/// the order they run (a navigator is aided only by those before it). `egi_truth0` and
/// `radar_truth0` are the true initial PVA of the EGI reference point and of the radar IMU.
/// Throws ConfigError for invalid settings.
std::vector<NavigatorSlot> make_navigators(const Campaign& campaign, const RunSetup& setup, std::uint64_t seed,
                                           std::uint64_t run,
                                           const earth::Pva& egi_truth0, const earth::Pva& radar_truth0,
                                           Ticks imu_period);

/// The navigators every run of `campaign` has (built for its nominal setup, or for `setup`:
/// a dispersed aiding rate changes a run's aiding period), in run order.
std::vector<NavigatorPlan> navigator_plans(const Campaign& campaign);
std::vector<NavigatorPlan> navigator_plans(const Campaign& campaign, const RunSetup& setup);

/// The covariance a structural vibration adds to the radar filter's position, velocity and
/// attitude measurements (nav::RadarNavigatorConfig::vibration_cov_s), in radar axes: its
/// modes (body axes) rotated by q_b_s, carried over the lever arm to the EGI.
std::array<Mat3, 3> vibration_measurement_covariance(const aircraft::VibrationConfig& v, const Quat& q_b_s,
                                                     const Vec3& lever_to_egi_s);
/// The periods of the lowest mode in the trailing window of the rates a vibrating unit's error
/// dynamics use (nav::InsFilterConfig::rate_window_s): a moving mean over W has zeros at k/W, so
/// four periods of the lowest mode cancel it and leave the nose preset's 9 and 23 Hz modes
/// below 3 % of their amplitude, while the rigid body's rates (manoeuvres over seconds) pass.
inline constexpr double kVibrationWindowPeriods = 4.0;
/// [s] kVibrationWindowPeriods periods of the lowest mode of `v` (0 without modes).
double vibration_rate_window_s(const aircraft::VibrationConfig& v);

/// The radar filter's mode states (nav::StationModes) of a vibration's modes: each mode's
/// shape (body axes) rotated by q_b_s, its translation carried with its rotation over the
/// lever arm to the EGI (g = T + R × l, as vibration_measurement_covariance()), its gust gain;
/// with `turbulence` on, σ_w and the forming-filter length L_w of its vertical gust at h_agl_m.
nav::StationModes station_modes(const aircraft::VibrationConfig& v, const Quat& q_b_s, const Vec3& lever_to_egi_s,
                                const aircraft::DrydenConfig& turbulence, double h_agl_m);


/// The radar IMU's mount (lever arm from the EGI reference point, mounting rotation) as a
/// sensor spec sets it: the truth's for its trajectory, the assumed one for its filter.
nav::SensorMount radar_mount(const SensorSpec& sensors);

/// A navigation filter's configuration: the IMU model of the grade it assumes (see the file
/// notes) and its tuning. `field` names the grade in errors.
nav::InsFilterConfig filter_config(const ImuSpec& assumed_imu, const FilterSpec& tuning, const std::string& field);

}  // namespace navmc::engine
