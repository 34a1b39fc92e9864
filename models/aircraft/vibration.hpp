#pragma once
/// @file vibration.hpp
/// Structural vibration at a sensor station (the radar IMU in the nose cone, paper §2.5 and
/// Fig. 10): a sum of lightly damped structural modes, each a second-order oscillator in its
/// modal coordinate η_i,
///     η̈_i + 2 ζ_i ω_i η̇_i + ω_i² η_i = u_i(t),
/// whose motion at the station is a translation d = Σ η_i T_i [m] and a small rotation
/// θ = Σ η_i R_i [rad] (body axes). The centre of gravity does not vibrate (the EGI there sees
/// the rigid body only).
///
/// Excitation: u_i is held constant over each truth step (zero-order hold) and is the sum of
///  - a random forcing, white from step to step, scaled so that the stationary RMS of η_i is 1:
///    T_i and R_i are then directly the RMS translation and rotation of mode i at the station
///    (what a flight-test vibration survey reports). The equivalent continuous forcing PSD is
///    reported (forcing_psd(), q_i = 4 ζ_i ω_i³ for unit RMS, Crandall & Mark, *Random
///    Vibration in Mechanical Systems*, 1963, the SDOF response to white noise);
///  - optionally turbulence: turbulence_gain_i × the vertical gust velocity w_g [m/s] (a
///    buffeting input; its contribution adds to the random one).
///
/// Discretization (exact for a zero-order-hold input): x = [η, η̇], x_{k+1} = Φ x_k + Γ u_k with
/// Φ = e^{A dt} and Γ = A⁻¹(Φ − I) B in closed form for 0 < ζ < 1 (Meirovitch, *Elements of
/// Vibration Analysis*, 2nd ed., 1986, §1.10). The random part's per-step variance is chosen by
/// solving the discrete Lyapunov equation P = Φ P Φᵀ + s² Γ Γᵀ for unit Var η, so the RMS is exact
/// at any ω dt below Nyquist (not only for ω dt ≪ 1). The modal acceleration at a sample is
/// η̈ = u − 2ζω η̇ − ω² η (the held input makes it defined), so the station's acceleration and
/// angular rate are available for the inverse INS.
///
/// Random numbers: one normal per mode per step from StreamSource::vibration, in mode order,
/// whatever the configuration; no allocation per step (at most kMaxModes modes).

#include <array>
#include <cstdint>
#include <string>

#include "core/random.hpp"
#include "core/types.hpp"

namespace navmc::aircraft {

struct StructuralMode {
  double frequency_hz = 0.0;   ///< [Hz] natural frequency ω/2π
  double damping_ratio = 0.0;  ///< [-] ζ, in (0, 1)
  Vec3 translation_m = Vec3::Zero();   ///< [m] RMS translation at the station, body axes (per unit η)
  Vec3 rotation_rad = Vec3::Zero();    ///< [rad] RMS rotation at the station, body axes (per unit η)
  double turbulence_gain = 0.0;        ///< [1/(m·s)] modal forcing per m/s of vertical gust (0 = none)
};

struct VibrationConfig {
  static constexpr int kMaxModes = 4;
  int num_modes = 0;                             ///< 0 = no vibration (the output is exactly zero)
  std::array<StructuralMode, kMaxModes> modes{};
  bool random_forcing = true;                    ///< the unit-RMS random excitation (off: turbulence only)

  /// A nose-cone preset for a fighter (assumption, not from the paper, whose Fig. 10 shows the
  /// displacement but gives no numbers): first fuselage vertical bending at 7 Hz (ζ 0.03,
  /// 1.5 mm RMS vertical, 0.3 mrad pitch; also forced by the vertical gust with the gain
  /// 0.5 ω² per m/s, a 1 m/s gust's quasi-static load bending it by 0.75 mm), lateral bending at 9 Hz (ζ 0.03, 1 mm, 0.2 mrad yaw),
  /// a radome/local mode at 23 Hz (ζ 0.05, 0.3 mm vertical).
  static VibrationConfig nose_preset();
  /// Throws ConfigError naming `modes[i].<field>` unless 0 <= num_modes <= kMaxModes, each
  /// frequency is finite, > 0 and below the Nyquist frequency 1/(2 dt), ζ in (0, 1), and the
  /// shapes and gain are finite.
  void validate(double dt_s) const;
};

/// The station's vibration at one truth sample (body axes).
struct VibrationSample {
  Vec3 d_m = Vec3::Zero();          ///< [m] translation
  Vec3 v_mps = Vec3::Zero();        ///< [m/s] its rate
  Vec3 a_mps2 = Vec3::Zero();       ///< [m/s²] its second derivative
  Vec3 theta_rad = Vec3::Zero();    ///< [rad] small rotation (rotation vector)
  Vec3 omega_rps = Vec3::Zero();    ///< [rad/s] its rate
  std::array<double, VibrationConfig::kMaxModes> eta{};      ///< [-] each mode's coordinate η_i
  std::array<double, VibrationConfig::kMaxModes> eta_dot{};  ///< [1/s] its rate
};

class StructuralVibration {
 public:
  /// Validates `cfg` for the step dt_s. The modal states start from their stationary
  /// distribution (two normals per mode, drawn here), so the vibration is stationary from t = 0.
  StructuralVibration(const VibrationConfig& cfg, double dt_s, std::uint64_t seed, std::uint64_t run,
                      std::uint32_t instance = 1);

  /// The sample at the current time, then one step of dt with the vertical gust w_g [m/s]
  /// held over it. Draws exactly num_modes normals (none for the stationary start, which is
  /// drawn at construction).
  VibrationSample step(double w_gust_mps = 0.0);

  /// [1/s³] the intensity q (E[u(t) u(s)] = q δ(t − s)) of the continuous white forcing that
  /// gives mode i a unit RMS: 4 ζ ω³. The held discrete forcing matches it at frequencies well
  /// below Nyquist.
  double forcing_psd(int i) const;
  const VibrationConfig& config() const { return cfg_; }

 private:
  struct Mode {
    double omega = 0.0, zeta = 0.0;
    double phi[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
    double gamma[2] = {0.0, 0.0};
    double sigma_u = 0.0;   ///< [1/s²] per-step standard deviation of the held random input
    double eta = 0.0, eta_dot = 0.0;
  };
  VibrationConfig cfg_;
  double dt_s_;
  RandomStream stream_;
  std::array<Mode, VibrationConfig::kMaxModes> m_{};
};

}  // namespace navmc::aircraft
