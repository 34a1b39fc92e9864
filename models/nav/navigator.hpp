#pragma once
/// @file navigator.hpp
/// A navigation system under analysis, as the run pipeline, the analysis and the results
/// writer see it: it propagates on the increments of its IMU, updates on aiding messages
/// (returning one innovation record per measurement it used), and reports its error state's
/// layout, its aiding measurement types, its covariance and its error against the truth in
/// its own error-state coordinates. The pipeline iterates the navigators a factory built
/// (engine/navigator_factory.hpp); nothing downstream knows a filter's size or its types.

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "messages/messages.hpp"
#include "core/state_layout.hpp"
#include "nav/aiding_error.hpp"
#include "nav/measurement.hpp"
#include "nav/nav_state.hpp"

namespace navmc::nav {

/// What a navigator may be aided by.
using AidingMessage = std::variant<GnssFix, EgiOutput, GnssObservationEpoch>;

/// What the truth says of a GNSS receiver at its latest epoch: the truth of a tightly
/// coupled filter's clock and range-error states (gnss/measurements.hpp).
struct ReceiverTruth {
  double clock_bias_m = 0.0;     ///< [m] c·dT
  double clock_drift_mps = 0.0;  ///< [m/s] c·dṪ
  double rate_common_mps = 0.0;  ///< [m/s] the pseudorange-rate error common to every satellite
  /// [m] the Gauss–Markov pseudorange residual of each PRN (index 1 … kMaxGnssChannels), tracked or not.
  std::array<double, kMaxGnssChannels + 1> range_error_m{};
  /// [-] the unit-variance multipath process of each PRN (its error is σ_mp / sin(el) times this).
  std::array<double, kMaxGnssChannels + 1> multipath{};
};

/// What the truth says about a navigator's states (errors are taken against it): its IMU's
/// true state, and the error of its aiding source's latest message — what aiding-error
/// states (aiding_error.hpp) estimate.
struct NavigatorTruth {
  InsState ins;
  /// Indexed by AidingQuantity: the message's position error (NED offset from the truth, m),
  /// velocity error (m/s) and attitude error (NED rotation vector, rad), each z ⊟ truth.
  std::array<Vec3, 3> aiding_error{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  /// The aiding filter EGI's sensor errors at its latest output, estimate − truth of its
  /// accelerometer and gyro biases and scale factors (EGI body axes; m/s², rad/s, 1, 1): the
  /// truth of a radar filter's `egi_ba_err`, `egi_bg_err`, `egi_sa_err`, `egi_sg_err`.
  std::array<Vec3, 4> aiding_sensor_error{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  /// The receiver's truth (a tightly coupled navigator's; null for the others).
  const ReceiverTruth* receiver = nullptr;
  /// The vertical gust's normalised forming-filter states at this epoch (the radar filter's
  /// gust states, StationModes; zero in still air).
  std::array<double, 2> gust_state{0.0, 0.0};
  /// The station's modal coordinates (η_i, η̇_i/ω_i) per mode of its vibration (the radar
  /// filter's mode states, StationModes; zero without vibration).
  std::array<double, 8> modal{};
};

class Navigator {
 public:
  virtual ~Navigator() = default;

  /// Its name in result files ("egi", "radar").
  virtual const std::string& name() const = 0;
  virtual const StateLayout& layout() const = 0;
  virtual std::span<const MeasurementTypeInfo> measurement_types() const = 0;

  /// One interval of its IMU (the measured increments).
  virtual void propagate(const ImuIncrement& measured) = 0;
  /// The updates one aiding message gives (none for an invalid fix); the records stay valid
  /// until the next update. Throws ConfigError for a message of a kind it does not take.
  /// Does predict(message) first unless it was done for this message.
  virtual std::span<const InnovationRecord> update(const AidingMessage& message) = 0;
  /// What the message itself brings forward before its measurements are used: the aiding-error
  /// states moved to it (the EGI's reported error transition, the station's modes, the fix
  /// errors' σ and restart): after it, estimate and covariance are the message's a priori,
  /// against the truth of its epoch. Calling it again before update() changes nothing. Throws
  /// what update() throws for the same reasons (DivergenceError, ConfigError).
  virtual void predict(const AidingMessage& message) { (void)message; }

  /// Brings its covariance (and an unscented filter's estimate, which moves with it) to the
  /// current time, as update() does first: its estimator propagates P at its own rate and at
  /// every update, so between those P may lag the estimate. Calling it just before update()
  /// changes nothing; calling it at every aiding epoch (an update or not) keeps the
  /// covariance's schedule the same through an aiding outage.
  virtual void flush_covariance() = 0;

  virtual Ticks time() const = 0;
  /// The navigation solution (position, velocity, attitude and the sensor estimates).
  virtual const InsState& solution() const = 0;
  /// Its error-state covariance (layout().dim() square).
  virtual Eigen::Ref<const Eigen::MatrixXd> covariance() const = 0;
  /// Its error against the truth (layout().dim() rows): estimate ⊟ truth.
  virtual void error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const = 0;

  /// Its output as an aiding source (an EGI's navigation message): the solution with the 1σ
  /// of its position, velocity and attitude blocks.
  /// A filter that tracks its output errors (InsFilterConfig::track_output_errors) adds
  /// their covariance and their cross-covariance with its previous output's (EgiOutput::P, C).
  EgiOutput output();
  /// P and C of the kEgiHandOverErrors hand-over errors for output() (false: not tracked), the covariance
  /// brought to now first (InsEstimator::hand_over_output_errors); starts the next output's
  /// cross-covariance from now.
  virtual bool hand_over_output_errors(EgiOutput::HandOverMat& P, EgiOutput::HandOverMat& C) {
    (void)P;
    (void)C;
    return false;
  }
};

}  // namespace navmc::nav
