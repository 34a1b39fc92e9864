#pragma once
/// @file navigators.hpp
/// The two navigation systems under analysis, each a Navigator (navigator.hpp) over an
/// estimator of the 21-state inertial error model (extended or unscented, chosen by
/// InsFilterConfig::type, estimators.hpp):
///  - EgiLooselyCoupled (paper §2.3, eq. 26): the EGI's IMU aided by GNSS position and
///    velocity fixes at the antenna, through the antenna lever arm.
///  - RadarNavigator (paper §2.4, eq. 27–29): the radar's IMU aided by the EGI's position,
///    velocity and attitude, through the lever arm from the radar IMU to the EGI reference
///    point and the mounting rotation between the two units. R is the EGI's reported
///    covariance times an inflation factor. With the EGI's errors as states (augmented,
///    schmidt) and a filter EGI that reports its error transition (EgiOutput::has_cross),
///    the states move with it between outputs: a_k = F a_{k−1} + w, F = C P_{k−1}⁻¹, Var w =
///    P_k − F Cᵀ (the best linear predictor of the EGI's error from its previous one, exact for
///    its own linearized model), starting from its P at the first.
/// The lever arms and mountings here are the filters' own assumptions, configured apart from
/// the truth's (a campaign disperses the truth and keeps these nominal).

#include <memory>
#include <vector>

#include "nav/egi_statistical.hpp"
#include "nav/fix_source.hpp"
#include "nav/ins_estimator.hpp"
#include "nav/navigator.hpp"

namespace navmc::nav {

/// What the inertial navigators share: their estimator, their layout (the 21 inertial error
/// states, then any aiding-error states), their records.
class InsNavigator : public Navigator {
 public:
  const std::string& name() const override { return name_; }
  const StateLayout& layout() const override { return layout_; }
  std::span<const MeasurementTypeInfo> measurement_types() const override { return types_; }
  void propagate(const ImuIncrement& measured) override { estimator_->propagate(measured); }
  void flush_covariance() override { estimator_->flush_covariance(); }
  Ticks time() const override { return estimator_->time(); }
  const InsState& solution() const override { return estimator_->state(); }
  Eigen::Ref<const Eigen::MatrixXd> covariance() const override;
  void error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const override;
  const InsEstimator& estimator() const { return *estimator_; }
  bool hand_over_output_errors(EgiOutput::HandOverMat& P, EgiOutput::HandOverMat& C) override {
    return estimator_->hand_over_output_errors(P, C);
  }

 protected:
  InsNavigator(std::string name, std::vector<MeasurementTypeInfo> types, const InsFilterConfig& filter,
               const earth::Pva& initial, Ticks t0, Ticks imu_period);
  /// The filter configuration with the aiding-error groups `assumption` implies for the
  /// measurement types `types` (one per type, in `quantities` order; none unless augmented
  /// or schmidt). Throws ConfigError naming `<prefix>.…`.
  static InsFilterConfig with_aiding_errors(InsFilterConfig filter, const AidingErrorAssumption& assumption,
                                            const std::vector<MeasurementTypeInfo>& types,
                                            const std::vector<AidingQuantity>& quantities, const std::string& prefix);
  /// Updates with measurement type `type` into the next record.
  void update_with(int type, const MeasurementModel& model, const Mat3& R);
  /// The same with any R (model.dim() square) and the update's options (UpdateOptions).
  void update_with(int type, const MeasurementModel& model, const Eigen::Ref<const Eigen::MatrixXd>& R,
                   const UpdateOptions& options);
  InsEstimator& mutable_estimator() { return *estimator_; }
  /// The aiding-error group of measurement type `type` (if it has one) takes the steady-state
  /// σ `sigma` per axis (InsEstimator::follow_reported_sigma): its correlated error follows the
  /// source's reported σ. Axes with σ ≤ 0 keep theirs.
  void follow_reported_sigma(int type, const Vec3& sigma);
  /// Every aiding-error state restarts from its prior (InsEstimator::reset_aiding_error).
  void restart_aiding_errors();
  /// Starts a message: no records yet.
  void begin_message() { used_ = 0; }
  /// True the first time at this epoch (predict()'s work is then to do), false after.
  bool begin_prediction() {
    if (predicted_at_ == time()) return false;
    predicted_at_ = time();
    return true;
  }
  std::span<const InnovationRecord> records() const { return {records_.data(), static_cast<std::size_t>(used_)}; }

 private:
  std::string name_;
  std::vector<MeasurementTypeInfo> types_;
  std::unique_ptr<InsEstimator> estimator_;
  StateLayout layout_;
  /// Per aiding-error group of a measurement type: its first state and what it is the error of.
  std::vector<std::pair<int, AidingQuantity>> aided_;
  std::vector<int> group_offset_of_type_;  ///< measurement type → its group's first state (−1: none)
  mutable Eigen::MatrixXd full_P_;              ///< the covariance with aiding-error states (sized once)
  std::vector<InnovationRecord> records_;  ///< one per type, reused every message
  int used_ = 0;
  Ticks predicted_at_ = -1;  ///< the epoch of the last predict() (-1: none)
};

struct EgiLooselyCoupledConfig {
  InsFilterConfig filter;
  Vec3 antenna_lever_arm_b = Vec3::Zero();  ///< [m] GNSS antenna from the EGI IMU, EGI body axes (assumed)
  double r_inflation = 1.0;                 ///< [-] R = inflation × the fix's reported covariance
  /// The receiver's correlated fix errors (errors[position], errors[velocity]; attitude unused).
  AidingErrorAssumption gnss_errors;
  void validate(Ticks imu_period) const;
};

class EgiLooselyCoupled final : public InsNavigator {
 public:
  /// Measurement types, in record order.
  enum Type : int { gnss_position = 0, gnss_velocity = 1 };
  EgiLooselyCoupled(const EgiLooselyCoupledConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);
  static std::vector<MeasurementTypeInfo> types();
  /// Position and velocity updates from one GnssFix (none when the fix is invalid: an outage).
  std::span<const InnovationRecord> update(const AidingMessage& message) override;
  /// The fix-error states' σ follow the fix's reported σ; a new satellite set restarts them.
  void predict(const AidingMessage& message) override;

 private:
  EgiLooselyCoupledConfig cfg_;
  std::uint64_t satellites_ = 0;  ///< the PRNs of the last fix (GnssFix::satellites)
  double r_pos_, r_vel_;  ///< R factors (r_inflation × the aiding-error model's)
  double share_;          ///< √(1 − white fraction): the reported σ's correlated share (augmented, schmidt; else 0)
};

/// The radar station's structural modes as states, forced by the vertical gust where the
/// turbulence drives them. The white model (RadarNavigatorConfig::vibration_cov_s) overstates
/// the modes at the filter's bandwidth — a unit-RMS mode's spectrum at low frequency is 4ζ/ω,
/// 0.0027 s at 7 Hz, against the white model's update interval of 0.02 s — and misses the
/// gust's share altogether: a mode with the gust forcing gain G bends by G w_g/ω² under the
/// gust's slow content (Dryden vertical, τ = L_w/V ≈ 2.7 s above 2000 ft at 200 m/s), an
/// attitude error correlated over seconds that does not average out between updates.
///
/// Model (continuous, exact discretisation). Each mode is a damped oscillator in normalised
/// coordinates y = (η, η̇/ω), driven by white noise of the intensity 4ζω³ that gives η a unit
/// RMS (aircraft/vibration.hpp) and by the gust:
///     η̇ = ω ν,   ν̇ = −ω η − 2ζω ν + (u + G w_g)/ω,
/// with the gust from its own forming filter (aircraft/dryden.hpp, Eq. 5) as two more states
/// x = (x1, x2): x1 a unit Gauss–Markov process of time constant τ, x2 x1 through 1/(1 + τ s),
/// w_g = σ_w (√3 x1 + (1 − √3) x2)/√2. Over an interval T the transition Φ = e^{AT} and the
/// process noise Q = ∫₀ᵀ e^{As} W e^{Aᵀs} ds come from one matrix exponential (Van Loan,
/// "Computing integrals involving the matrix exponential", IEEE TAC 23, 1978), recomputed
/// only when T changes or τ = L_w/V (V: the estimate's speed) moves by more than 1 %; the
/// prior is the stationary covariance (A P + P Aᵀ + W = 0; without the gust, I).
///
/// Measurements. Mode i moves the predicted EGI point by C g_i η (g_i = T_i + R_i × l, its
/// translation and its rotation carried over the lever arm l to the EGI) and turns the station
/// by C R_i η (C: the station's axes to NED), so the position and attitude updates take
/// H_a = +C g_i and +C R_i on η_i. The predicted velocity carries the translation's rate
/// C T_i η̇ at the update's instant, but the rotation's through the gyros' rate, their mean over
/// the last IMU interval Δ, η̄̇ = (η(t) − η(t − Δ))/Δ: half an interval late (0.22 rad of phase
/// at 7 Hz for Δ = 10 ms; over the nose's lever arm the rotation's and the translation's rates
/// nearly cancel at 9 Hz, so the lag is larger than what is left). With the whole station
/// model's back-propagation η(t − Δ) = [e^{−AΔ} x(t)]_η (the gust's states included: a mode
/// held deflected by the gust is not moving; the interval's process noise left out), the
/// velocity update takes H_a = +C T_i ω_i on ν_i plus C (R_i × l) e_ηᵀ (I − e^{−AΔ})/Δ over the
/// station's states. The states'
/// truth is the vibration's own modal coordinates and the turbulence's w-block
/// (DrydenTurbulence::w_state(); exact above 2000 ft AGL, where the turbulence frame is the body's).
struct StationMode {
  double omega_rps = 0.0;              ///< [rad/s] ω
  double zeta = 0.0;                   ///< [-] ζ in (0, 1)
  Vec3 displacement_s = Vec3::Zero();  ///< [m] g: the predicted EGI point's offset per unit η, station axes
  Vec3 rotation_s = Vec3::Zero();      ///< [rad] R: the station's rotation per unit η, station axes
  double gust_gain = 0.0;              ///< [1/(m·s)] G: modal forcing per m/s of vertical gust
};
struct StationModes {
  static constexpr int kMaxModes = 4;
  /// The most states of the model: the gust's two and two per mode.
  static constexpr int kMaxStates = 2 + 2 * kMaxModes;
  int count = 0;  ///< 0: no mode states
  std::array<StationMode, kMaxModes> modes{};
  double sigma_w_mps = 0.0;  ///< [m/s] σ_w of the vertical gust (0: no gust states)
  double length_w_m = 0.0;   ///< [m] its forming filter's length L_w (τ = L_w/V)
  /// With gust states: σ_w > 0 and some mode forced by it.
  bool gust() const;
  /// Throws ConfigError naming `modes[i].<field>` or `modes.<field>`.
  void validate() const;
};

/// The continuous model of the station's states (StationModes; the gust's two first when
/// modes.gust()) for the forming filter's τ = tau_s: ẋ = A x + w, E[w(t) w(s)ᵀ] = W δ(t − s).
void station_model(const StationModes& modes, double tau_s, Eigen::MatrixXd& A, Eigen::MatrixXd& W);
/// Over T: Φ = e^{AT} and Q = ∫₀ᵀ e^{As} W e^{Aᵀs} ds, from exp([[−A, W], [0, Aᵀ]] T) = [[·, Φ⁻¹Q],
/// [0, Φᵀ]] (Van Loan 1978).
void discretize_van_loan(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W, double T, Eigen::MatrixXd& Phi,
                         Eigen::MatrixXd& Q);
/// The stationary covariance P of ẋ = A x + w (A stable): A P + P Aᵀ + W = 0, solved as
/// (I ⊗ A + A ⊗ I) vec P = −vec W.
Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W);

struct RadarNavigatorConfig {
  InsFilterConfig filter;
  Vec3 lever_arm_to_egi_s = Vec3::Zero();  ///< [m] EGI reference point from the radar IMU, radar axes (assumed)
  Quat q_egi_s = Quat::Identity();         ///< [-] EGI axes → radar IMU axes (assumed mounting)
  double r_inflation = 1.0;                ///< [-] R = inflation × the EGI's reported covariance
  bool use_attitude = true;                ///< aid with the EGI attitude (eq. 27, third row)
  /// Aid with the EGI position (eq. 27, first row). Without it the filter is matched on
  /// velocity (and attitude if used): the transfer alignment of Kain & Cloutier (1989), in which
  /// the heading is seen only through the horizontal specific force (δv̇ = −[f_n×] δψ) and the
  /// lever arm's rotation rate, not through the lever arm's offset. EGI-error states
  /// (augmented, schmidt) need it.
  bool use_position = true;
  /// The EGI's correlated output errors (position, velocity, attitude).
  AidingErrorAssumption egi_errors;
  /// The structural vibration the filter assumes at its station, as the covariance its
  /// motion against the rigid lever-arm prediction adds to the position, velocity and
  /// attitude measurements (radar axes; all zero: none). With modal coordinates η_i of unit
  /// RMS, mode i moves the predicted EGI point by η_i g_i, g_i = T_i + R_i × l (its translation
  /// T_i at the station, its rotation R_i carried over the lever arm l to the EGI), at the rate
  /// η̇_i g_i (RMS ω_i), and turns the IMU by η_i R_i: Σ_pos = Σ g gᵀ, Σ_vel = Σ ω² g gᵀ,
  /// Σ_att = Σ R Rᵀ. Rotated into NED with the estimate's attitude at each update and added
  /// to R as white noise: at the EGI rate the modes (7–23 Hz) decorrelate within a few
  /// samples and average out.
  std::array<Mat3, 3> vibration_cov_s{Mat3::Zero(), Mat3::Zero(), Mat3::Zero()};
  /// [rad²/s²] the variance of the white gyro noise in one IMU interval's rate (gyro PSD / dt),
  /// which the predicted velocity of the EGI point carries over the lever arm l: the velocity
  /// measurement's R gets C [l×] (σ² I) [l×]ᵀ Cᵀ (0: not added).
  double rate_noise_var = 0.0;
  /// With an EGI that hands over its errors (EgiOutput::has_cross) and Gauss–Markov EGI-error
  /// states (augmented, schmidt): also the EGI's sensor errors as states, its accelerometer and
  /// gyro biases and scale factors (blocks `egi_ba_err`, `egi_bg_err`, `egi_sa_err`,
  /// `egi_sg_err`, after the EGI-error blocks; measured by nothing). They move the EGI's
  /// navigation errors between its outputs through the reported transition: without them the
  /// output errors are taken for a Markov sequence they are not, and the filter grows
  /// optimistic in the tilt and the horizontal accelerometer biases.
  bool egi_sensor_states = false;
  /// The structural modes as states (blocks `radar_gust`, 2 states, when the gust forces them,
  /// then `radar_modes`, 2 per mode; none unless modes.count > 0; extended filter only):
  /// vibration_cov_s must then be zero.
  StationModes modes;
  void validate(Ticks imu_period) const;
};

class RadarNavigator final : public InsNavigator {
 public:
  enum Type : int { egi_position = 0, egi_velocity = 1, egi_attitude = 2 };
  RadarNavigator(const RadarNavigatorConfig& cfg, const earth::Pva& initial, Ticks t0, Ticks imu_period);
  static std::vector<MeasurementTypeInfo> types();
  /// The quantities its aiding-error groups are the errors of, one per type it updates with.
  static std::vector<AidingQuantity> quantities(bool use_attitude);
  /// Position, velocity and (optionally) attitude updates from one EgiOutput.
  std::span<const InnovationRecord> update(const AidingMessage& message) override;
  /// The EGI-error states moved by its reported transition (or their σ following its reported
  /// σ), and the station's modes brought to the epoch.
  void predict(const AidingMessage& message) override;
  /// The inertial and EGI-error states as InsNavigator scores them; the gust and mode states
  /// against NavigatorTruth::gust_state and NavigatorTruth::modal.
  void error_against(const NavigatorTruth& truth, Eigen::Ref<Eigen::VectorXd> e) const override;

 private:
  /// The EGI's error states follow its reported transition (EgiOutput::has_cross).
  void follow_egi_errors(const EgiOutput& egi);
  /// The gust and mode states to now (StationModes): their prior at the first message.
  void advance_station();
  /// [s] τ = L_w/V at the estimate's speed (StationModes).
  double station_tau_s() const;
  /// Φ and Q of the station's states over T, and the mean-rate rows, for τ = tau_s (StationModes).
  void tune_station(double T, double tau_s);
  /// The filter configuration with the gust and mode groups after the EGI-error groups.
  static InsFilterConfig with_station(InsFilterConfig filter, const StationModes& modes);
  /// ... and with the EGI's sensor-error groups right after the EGI-error groups (egi_sensor_states).
  static InsFilterConfig with_egi_sensors(InsFilterConfig filter, const RadarNavigatorConfig& cfg);

  RadarNavigatorConfig cfg_;
  double r_pos_, r_vel_, r_att_;  ///< R factors (r_inflation × the aiding-error model's)
  double share_;                  ///< √(1 − white fraction) (augmented, schmidt; else 0)
  using HandOver = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kEgiHandOverErrors,
                                 kEgiHandOverErrors>;
  /// The EGI's hand-over errors its EGI-error states follow, in their order (position, velocity
  /// (, attitude) (, its sensor errors)): indices into EgiOutput::P.
  std::array<int, kEgiHandOverErrors> followed_{};
  int n_followed_ = 0;
  int sensors0_ = -1;             ///< the first EGI sensor-error state among the aiding-error states (−1: none)
  HandOver prev_P_;               ///< the EGI's reported P of its previous output (has_cross)
  bool have_prev_ = false;
  bool vibration_;                ///< cfg_.vibration_cov_s not all zero
  using StationMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, StationModes::kMaxStates,
                                   StationModes::kMaxStates>;
  int station0_ = -1;             ///< the first gust or mode state among the aiding-error states (−1: none)
  int gust0_ = -1, modes0_ = -1;  ///< the first gust state, the first mode state (−1: none)
  int station_n_ = 0;             ///< their number
  Ticks station_t_ = 0;           ///< the time they are at
  bool station_started_ = false;
  double tuned_T_ = -1.0, tuned_tau_ = -1.0;  ///< what station_F_, station_Q_, station_mean_rate_ are for
  StationMat station_F_, station_Q_;
  double imu_dt_s_ = 0.0;         ///< [s] Δ, the IMU interval
  /// Per mode: e_ηᵀ (I − e^{−AΔ})/Δ over the station's states, the IMU interval's mean η̄̇.
  StationMat station_mean_rate_;
};

}  // namespace navmc::nav
