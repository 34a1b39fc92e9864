#pragma once
/// @file ground_sway.hpp
/// The truth of a parked aircraft: a reference point (the IMU's) at rest at a geodetic position,
/// a parked attitude (heading, and the small roll and pitch of the parking spot), and base sway
/// about that rest: small rotations and displacements from
///  - engine-excited structural modes (running engines: 12–25 Hz, µrad, tens of µm), and
///  - gust-excited rigid-body modes of the aircraft on its landing gear (0.2–2 Hz, tens of
///    µrad, tenths of a mm).
/// It is a static-scenario truth source for ground alignment (nav/coarse_alignment.hpp): a
/// TruthSample sequence that the inverse INS (nav/inverse_ins.hpp) turns into IMU increments.
///
/// ## Modes
/// Each mode i is a lightly damped oscillator in its modal coordinate η_i,
///     η̈_i + 2 ζ_i ω_i η̇_i + ω_i² η_i = u_i,
/// forced by band-limited noise: u_i is white noise through a critically damped second-order
/// low-pass of corner ω_f = r ω_i (r = SwayModes::forcing_corner_ratio),
///     ü_i + 2 ω_f u̇_i + ω_f² u_i = ω_f² q_i w,   w unit white noise.
/// With r >= 2 the corner lies above the mode, so the forcing is broadband to it (its spectrum
/// changes by < 2ζ relative across the mode's half-power band, 2ζf wide) and the response is the
/// narrow band the mode filters out of the load (engine noise, turbulence at the ground), not
/// the forcing's own low-frequency content. Unlike a white, held or first-order forcing it makes
/// the motion three times continuously differentiable: the acceleration η̈ = u − 2ζωη̇ − ω²η
/// has a continuous rate, every field of the truth is the derivative of another, and the
/// motion's content above the mode falls as f⁻⁴ in acceleration (what a sampled strapdown
/// cannot resolve: see the position closure in tests/aircraft/ground_sway_test.cpp).
/// q_i is chosen so that the stationary RMS of η_i is 1: the mode shapes are then directly the
/// RMS rotation R_i [rad] and translation T_i [m] of mode i (parked body axes, signed: the sign
/// sets the phase between axes).
///
/// Discretization, exact for any period dt: the state x = [ω η, η̇, u/ω, u̇/(ω ω_f)] (scaled so
/// that the matrix exponential is well conditioned) advances as x_{k+1} = Φ x_k + F ν_k,
/// Φ = e^{A dt}, F Fᵀ = Q_d = P∞ − Φ P∞ Φᵀ with P∞ the stationary covariance
/// (A P∞ + P∞ Aᵀ + B Bᵀ = 0; Van Loan, IEEE TAC 23 (1978), the identity aircraft/dryden.hpp
/// uses), ν_k four unit normals.
/// The samples therefore have exactly the joint law of the continuous process at the sample
/// instants; the state starts from its stationary law, so the sway is stationary from t = 0.
///
/// ## Truth
/// With θ = Σ η_i R_i, d = Σ η_i T_i (parked body axes p), C_p_n0 the parked attitude in the
/// NED frame n0 of the rest point, and d_n0 = C_p_n0 d:
///   position   lla_plus_ned(rest, d_n0)  (curvilinear small offset, Groves eq. 2.119; its
///              second-order error d²/R < 1e-12 m for mm displacements)
///   v_eb_n     its exact time derivative: ḋ_n0 scaled by (R_N + h)/(R_N0 + h0) north and
///              (R_E + h) cos L / ((R_E0 + h0) cos L0) east (Groves eq. 5.56 inverted)
///   a_eb_n     the same scaling of d̈_n0 (the scale factors' own rates, ~v/R, add < 1e-11 m/s²)
///   C_b_n      C_n0_n C_p_n0 exp([θ×]),  C_n0_n = C_e_n(position) C_n_e(rest): the body turns
///              relative to the Earth by the sway only
///   omega_nb_b J_r(θ) θ̇ − C_n_b ω_en_n, J_r the right Jacobian of SO(3)
///              (J_r = I − (1 − cos a)/a² [θ×] + (a − sin a)/a³ [θ×]², a = |θ|), ω_en_n the
///              transport rate of the position's motion (~1e-9 rad/s)
/// so that the truth.hpp relations give the specific force and angular rate of the swaying unit;
/// averaged over the sway, f_ib_b = −C_n_p g_n.
///
/// ## Default amplitudes (reasoned estimates for a fighter, not measurements)
/// Engine-excited (SwayModes::engine_running): fuselage vertical bending at the avionics bay
/// 12 Hz (ζ 0.03; 40 µm vertical, 10 µrad pitch: the slope of a 40 µm bending wave over a
/// ~15 m fuselage), lateral bending/torsion 18 Hz (ζ 0.03; 15 µm lateral, 6 µrad yaw, 3 µrad
/// roll), an equipment-rack mode 25 Hz (ζ 0.04; 5 µm vertical, 3 µm fore-aft, 2 µrad roll and
/// pitch). Their accelerations, (2πf)²·d ≈ 0.1–0.2 m/s² each, give ≈ 0.03 g RMS at the bay:
/// the order of a running aircraft's floor vibration at ground idle. The frequencies are kept
/// where the project's 100 Hz truth rate samples each mode at least 4 times a period and the
/// forcing corners (2f, forcing_corner_ratio 2) stay at or below its 50 Hz Nyquist frequency:
/// motion the samples cannot resolve makes a sampled strapdown's position wander from the truth
/// (random-walk-like; tests/aircraft/ground_sway_test.cpp: 20–70 µm after a minute at 100 Hz,
/// < 0.3 µm at 1 kHz, while attitude and velocity close to 1e-12 rad and 1e-8 m/s).
/// Gust-excited (SwayModes::gusty_wind): the aircraft on its gear, with the F-16 mass and
/// inertia of aircraft/f16_data.hpp (9 300 kg, J_x 12 900 kg m²) and an assumed vertical
/// stiffness of 4e5 N/m per main leg (oleo and tyre) on a 2.4 m track: roll stiffness
/// 2k(t/2)² ≈ 1.15e6 N m/rad, roll mode √(K/J_x) ≈ 9.4 rad/s = 1.5 Hz. A crosswind of 5 m/s
/// with 0.25 m/s RMS gusts on ~25 m² of side area (force coefficient ~1, centroid ~1.5 m above
/// the gear) gives a side force of ρVσ_u C S ≈ 38 N RMS and a roll moment of ≈ 57 N m, a
/// quasi-static roll of 5e-5 rad. Hence roll 1.5 Hz (ζ 0.08; 40 µrad, 0.5 mm lateral), pitch
/// and heave 1.9 Hz (ζ 0.08; 20 µrad pitch, 0.3 mm vertical, 0.05 mm fore-aft), yaw on the
/// tyres 0.8 Hz (ζ 0.06; 10 µrad yaw, 0.2 mm lateral, 0.1 mm fore-aft). Peaks reach ~3×RMS,
/// ~0.1 mrad. Gear damping ζ: lightly damped oleos and tyres (0.05–0.1).
///
/// ## Random numbers
/// Engine-excited modes draw from StreamSource::vibration, gust-excited modes from
/// StreamSource::wind, both of instance `instance` (default kGroundSwayInstance): 4 normals per
/// mode at construction (the stationary start) and 4 per mode per sample, in mode order, so
/// changing one family never changes the other's numbers. No allocation per sample.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "aircraft/truth.hpp"
#include "core/random.hpp"
#include "core/time.hpp"
#include "core/types.hpp"
#include "earth/earth.hpp"

namespace navmc::aircraft {

/// The stream instance of the ground sway: instance 0 of StreamSource::wind is the flight's
/// Dryden turbulence and instance 1 of StreamSource::vibration the radar station's flight
/// vibration (engine/pipeline.cpp), so a run with a ground phase and a flight draws from
/// separate streams.
inline constexpr std::uint32_t kGroundSwayInstance = 2;

/// One lightly damped mode of the parked airframe.
struct SwayMode {
  double frequency_hz = 0.0;             ///< [Hz] natural frequency ω/2π, below the Nyquist frequency
  double damping_ratio = 0.0;            ///< [-] ζ, in (0, 1)
  Vec3 rotation_rad = Vec3::Zero();      ///< [rad] RMS rotation per parked body axis (signed mode shape)
  Vec3 translation_m = Vec3::Zero();     ///< [m] RMS displacement of the reference point, parked body axes (signed)
};

/// The modes one excitation drives.
struct SwayModes {
  static constexpr int kMaxModes = 4;
  int num_modes = 0;                        ///< [-] 0 = none (the family contributes exactly zero)
  std::array<SwayMode, kMaxModes> modes{};
  double forcing_corner_ratio = 2.0;        ///< [-] corner of the forcing spectrum / mode frequency, >= 2

  /// Running engines (see the file notes): 12, 18 and 25 Hz.
  static SwayModes engine_running();
  /// Gusty crosswind on the gear (see the file notes): 1.5, 1.9 and 0.8 Hz.
  static SwayModes gusty_wind();
  /// [rad] RMS rotation per parked axis, √Σ R_i² (the modes are independent).
  Vec3 rotation_rms_rad() const;
  /// [m] RMS displacement per parked axis, √Σ T_i².
  Vec3 translation_rms_m() const;
  /// Throws ConfigError naming `prefix.modes[i].<field>` or `prefix.<field>` (see GroundSwayConfig).
  void validate(const std::string& prefix, double dt_s) const;
};

struct GroundSwayConfig {
  earth::Lla rest;              ///< [rad, rad, m] geodetic position of the reference point at rest
  double heading_rad = 0.0;     ///< [rad] parked yaw (3-2-1), from north, east positive
  double pitch_rad = 0.0;       ///< [rad] parked pitch (slope of the parking spot)
  double roll_rad = 0.0;        ///< [rad] parked roll
  SwayModes engine = SwayModes::engine_running();  ///< engine-excited modes (StreamSource::vibration)
  SwayModes gust = SwayModes::gusty_wind();        ///< gust-excited modes (StreamSource::wind)

  /// The parked attitude C_p_n as a quaternion (body at rest → NED at the rest point).
  Quat q_p_n() const;
  /// [rad] RMS rotation per parked axis of both families together.
  Vec3 rotation_rms_rad() const;
  /// [m] RMS displacement per parked axis of both families together.
  Vec3 translation_rms_m() const;

  /// Throws ConfigError naming the field, its value and the rule unless: dt_s > 0;
  /// |rest.lat| <= 89.9° (the NED frame of a swaying point stays defined), rest.lon finite,
  /// rest.h in [−1000, 10000] m (a point on the ground); heading finite, |pitch|, |roll| <= 45°
  /// (a parking attitude, far from gimbal lock); per family (`engine.`, `gust.`) num_modes in
  /// [0, 4], forcing_corner_ratio finite and >= 2, each mode's frequency finite, > 0 and below
  /// the Nyquist frequency 1/(2 dt_s), damping_ratio in (0, 1), |rotation_rad| components
  /// <= 0.01 rad and |translation_m| components <= 0.1 m (sway, not motion).
  void validate(double dt_s) const;
};

/// The sway of the last sample, in parked body axes (what the truth is built from).
struct SwayState {
  Vec3 theta_rad = Vec3::Zero();     ///< [rad] rotation vector of the body from its parked attitude
  Vec3 theta_dot_rps = Vec3::Zero(); ///< [rad/s] its time derivative
  Vec3 d_m = Vec3::Zero();           ///< [m] displacement of the reference point
  Vec3 d_dot_mps = Vec3::Zero();     ///< [m/s]
  Vec3 d_ddot_mps2 = Vec3::Zero();   ///< [m/s²]
};

class GroundSway {
 public:
  /// Validates `cfg` for the period and draws the stationary start of every mode.
  GroundSway(const GroundSwayConfig& cfg, Ticks period, std::uint64_t seed, std::uint64_t run,
             std::uint32_t instance = kGroundSwayInstance);

  /// The truth at the current time (t = k·period), then one period on.
  TruthSample next();
  /// The sway behind the last next().
  const SwayState& sway() const { return sway_; }
  const GroundSwayConfig& config() const { return cfg_; }

 private:
  struct Mode {
    double omega = 0.0, zeta = 0.0;
    Eigen::Matrix4d Phi = Eigen::Matrix4d::Identity();  ///< transition of x = [ω η, η̇, u/ω, u̇/(ω ω_f)] over one period
    Eigen::Matrix4d F = Eigen::Matrix4d::Zero();        ///< F Fᵀ = Q_d
    Eigen::Vector4d x = Eigen::Vector4d::Zero();        ///< the state at the current time
    Vec3 R = Vec3::Zero(), T = Vec3::Zero();
  };
  void init_family(const SwayModes& fam, RandomStream& stream, std::array<Mode, SwayModes::kMaxModes>& modes);
  void add_family(int n, std::array<Mode, SwayModes::kMaxModes>& modes, RandomStream& stream);

  GroundSwayConfig cfg_;
  Ticks period_;
  double dt_s_;
  Ticks t_ = 0;
  RandomStream engine_stream_, gust_stream_;
  std::array<Mode, SwayModes::kMaxModes> engine_{}, gust_{};
  SwayState sway_;
  // Fixed geometry of the rest point.
  Mat3 C_p_n0_ = Mat3::Identity();
  Mat3 C_n0_e_ = Mat3::Identity();
  double rn0_ = 0.0, re0_cos0_ = 0.0;  ///< [m] R_N0 + h0 and (R_E0 + h0) cos L0
};

/// The truth at t = 0, period, …, duration (duration / period + 1 samples; duration must be a
/// non-negative whole number of periods, else ConfigError("duration_ns")).
std::vector<TruthSample> ground_sway_truth(const GroundSwayConfig& cfg, Ticks period, Ticks duration,
                                           std::uint64_t seed, std::uint64_t run,
                                           std::uint32_t instance = kGroundSwayInstance);

}  // namespace navmc::aircraft
