#pragma once
/// @file coarse_alignment.hpp
/// Analytic coarse alignment of a stationary strapdown INS: the attitude C_b_n from the IMU
/// increments summed over an averaging interval, by levelling (roll and pitch from the mean
/// specific force) and gyrocompassing (heading from the mean angular rate resolved in the
/// levelled frame), with the first-order error covariance of the result predicted from the
/// IMU's errors over the interval, and a verdict on whether gyrocompassing is possible.
///
/// References: Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
/// Systems*, 2nd ed. (2013), §5.6.2 (levelling and gyrocompassing of a stationary INS);
/// Titterton & Weston, *Strapdown Inertial Navigation Technology*, 2nd ed. (2004), §10.2
/// (alignment on a fixed platform, its error limits); Britting, *Inertial Navigation Systems
/// Analysis* (1971) (analytic self-alignment and its error sensitivities).
///
/// ## Measurements
/// A unit at rest on the Earth senses f_ib_b = −C_n_b g_n and ω_ib_b = C_n_b ω_ie_n
/// (ω_en = 0 at zero velocity). Over the interval of length T the means are
///   f̄ = ΣΔv_ib_b / T,  ω̄ = ΣΔθ_ib_b / T
/// (the body does not turn relative to the Earth, so both are constant in body axes and the
/// sums carry no rotation or sculling terms).
///
/// ## Levelling (Groves §5.6.2)
///   φ = atan2(−f̄_y, −f̄_z),   θ = atan2(f̄_x, √(f̄_y² + f̄_z²)),   C_b_L = R_y(θ) R_x(φ),
/// which turns −f̄ onto the down axis of the levelled frame L (L is the local frame up to a
/// rotation about its vertical). The vertical of L is the plumb line of normal gravity,
/// g_n = [g_N, 0, g_D]: off the ellipsoid g_N ≈ −8e-9 h sin 2L m/s² tilts it from the
/// ellipsoid normal by β = atan2(g_N, g_D) (1e-7 rad at 100 m) about the east axis, which the
/// attitude keeps exactly: C_b_n = R_y(β) R_z(ψ_L) C_b_L.
///
/// ## Gyrocompassing (Groves §5.6.2; Titterton & Weston §10.2)
/// The mean rate resolved in L, ω_L = C_b_L ω̄, has the horizontal components
/// Ω cos L [cos ψ_L, −sin ψ_L] (to the β rotation); its vertical component Ω sin L carries no
/// heading information and is not used. So
///   ψ_L = atan2(−ω_L,y, ω_L,x),
/// which turns the measured horizontal rate onto north.
///
/// ## Errors (error_state.hpp convention: δψ estimate minus truth, Ĉ_b_n = exp([δψ×]) C_b_n)
/// Let δf_n = C_b_n δf̄_b and δω_n = C_b_n δω̄_b be the errors of the measured means resolved
/// in NED. Levelling makes Ĉ_b_n f̂ parallel to −g_n; to first order the horizontal part of
/// −δψ × g_n + δf_n = 0 must vanish, so with g = |g_n|
///   δψ_N = −δf_E / g,   δψ_E = +δf_N / g                                      (eq. 1)
/// (a north accelerometer error tilts the estimate about east by +δf_N/g: it reads as a
/// pitch error +b_x/g for a north-pointing body; an east error gives a roll error −b_y/g).
/// Gyrocompassing makes the east component of Ĉ_b_n ω̂ vanish: δψ × ω_ie_n + δω_n has no
/// east part, Ω(δψ_D cos L + δψ_N sin L) + δω_E = 0, so
///   δψ_D = −δω_E / (Ω cos L) − tan L δψ_N = −δω_E / (Ω cos L) + tan L δf_E / g     (eq. 2)
/// (an east gyro error turns the measured rate east of north; taking it for north puts the
/// heading estimate west: a negative heading error). The level errors enter the heading
/// through the vertical Earth rate, by tan L.
/// With an external heading ψ_ext (its error δh) the yaw of Ĉ_b_n is ψ_ext; the yaw of
/// exp([δψ×])C is ψ + δψ_D + tan θ (cos ψ δψ_N + sin ψ δψ_E), so
///   δψ_D = δh − tan θ (cos ψ δψ_N + sin ψ δψ_E).                              (eq. 3)
/// Eq. 1–3 are written for β = 0; the code sets them up in the plumb-line frame l (z_l along
/// g_n, y_l east), where they hold exactly to first order (Ω cos L, −Ω sin L replaced by the
/// components of ω_ie in l), and rotates the map to NED: with β ~ 1e-7 the difference is of
/// that relative order, below anything a test of the statistics could see.
/// The covariance is P = A Σ Aᵀ with A the map of eq. 1–3 and Σ = blockdiag(C P_f Cᵀ,
/// C P_ω Cᵀ, σ_h²), P_f, P_ω the covariances of the measured means' errors:
/// AlignmentSensorErrors plus the white noise N²/T. The attitude used to resolve them is the
/// estimate (equal to first order). The approximation holds while the errors are small:
/// δf ≪ g and δω ≪ Ω cos L; the second is what fails for a poor gyro, hence the verdict.
///
/// ## Verdict
/// Gyrocompassing is accepted when the predicted heading 1σ (eq. 2) is at most
/// CoarseAlignmentConfig::max_heading_sigma_rad. Otherwise (a gyro whose errors are
/// comparable to Ω cos L, or a site near a pole) the heading is not determined by it, and
/// the result says so and why; an external heading, when supplied, is used instead.
///
/// Allocation: coarse_align() works on fixed-size Eigen types and allocates nothing (error
/// messages are built only when it throws).

#include <optional>
#include <string>

#include "core/attitude.hpp"
#include "core/types.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "messages/messages.hpp"

namespace navmc::nav {

/// The IMU increments summed over the averaging interval.
struct AlignmentSums {
  Vec3 dv_ib_b = Vec3::Zero();      ///< [m/s] ΣΔv_ib_b
  Vec3 dtheta_ib_b = Vec3::Zero();  ///< [rad] ΣΔθ_ib_b
  double duration_s = 0.0;          ///< [s] T, the interval the sums cover

  /// Adds one sample interval of length dt_s [s] (plain sums: over 10⁵ samples their relative
  /// rounding, ~1e-11, is far below any sensor error).
  void add(const ImuIncrement& inc, double dt_s) {
    dv_ib_b += inc.dv_ib_b;
    dtheta_ib_b += inc.dtheta_ib_b;
    duration_s += dt_s;
  }
};

/// What the prediction knows of the IMU's errors over the interval: the covariance of the
/// errors of the interval means f̄, ω̄ (body axes) other than white noise, and the white
/// noise densities. The engine derives the first from its IMU model (biases over the
/// interval, scale factor, misalignment and cross-coupling acting on f_ib_b and ω_ib_b,
/// g-sensitivity). Base motion adds here too: for a sway mode of rotation shape R, translation
/// shape D, angular frequency ω and correlation time ≪ T, 2RRᵀ/T² to the rate (its net rotation
/// over T), 2ω²DDᵀ/T² to the specific force (its net velocity change) and its mean tilt θ̄
/// through δf = f × θ̄ (base_motion_errors() in tests/nav/coarse_alignment_test.cpp).
struct AlignmentSensorErrors {
  Mat3 accel_cov_b = Mat3::Zero();  ///< [m²/s⁴] covariance of the mean specific-force error, white noise excluded
  Mat3 gyro_cov_b = Mat3::Zero();   ///< [rad²/s²] covariance of the mean angular-rate error, white noise excluded
  double accel_noise_density = 0.0; ///< [m/s/√s] VRW per axis (the mean's σ is VRW/√T)
  double gyro_noise_density = 0.0;  ///< [rad/√s] ARW per axis (the mean's σ is ARW/√T)

  /// Per-axis independent biases of 1σ accel_bias_sigma [m/s²], gyro_bias_sigma [rad/s], and
  /// white noise of the densities VRW [m/s/√s], ARW [rad/√s].
  static AlignmentSensorErrors from_sigmas(double accel_bias_sigma_mps2, double gyro_bias_sigma_radps,
                                           double vrw_mps_per_rts, double arw_rad_per_rts);
  /// Throws ConfigError naming `prefix.field` unless the matrices are finite, symmetric and
  /// have a non-negative diagonal, and the densities are finite and >= 0.
  void validate(const std::string& prefix) const;
};

/// A heading from outside the INS (magnetic, stored from the last shutdown, surveyed).
struct ExternalHeading {
  double heading_rad = 0.0;  ///< [rad] yaw of C_b_n (3-2-1), from north, east positive
  double sigma_rad = 0.0;    ///< [rad] its 1σ error, > 0
};

enum class HeadingPolicy {
  gyrocompass_else_external,  ///< gyrocompass when accepted, else the external heading if one is given
  external_only,              ///< do not gyrocompass; take the external heading
};

/// Where the heading of the result comes from.
enum class HeadingSource {
  gyrocompass,  ///< from the mean angular rate
  external,     ///< the supplied ExternalHeading
  none,         ///< not determined: the attitude is levelled only (see CoarseAlignment)
};

/// The verdict on gyrocompassing.
enum class GyrocompassStatus {
  accepted,                  ///< the predicted heading σ is within the limit
  sigma_above_limit,         ///< the predicted heading σ exceeds max_heading_sigma_rad
  no_horizontal_earth_rate,  ///< |cos L| < kMinCosLatitude: at a pole, no horizontal Earth rate
  not_attempted,             ///< HeadingPolicy::external_only
  not_levelled,              ///< no level reference (see CoarseAlignment::levelled)
};
/// A short English reason for the status (static storage: no allocation).
const char* to_string(GyrocompassStatus s);
const char* to_string(HeadingSource s);

/// [-] below this |cos L| the site is taken as a pole (within ~6 µm of it).
inline constexpr double kMinCosLatitude = 1e-12;

struct CoarseAlignmentConfig {
  /// [rad] largest predicted heading 1σ at which gyrocompassing is accepted (+∞ accepts any).
  /// 5°: the 3σ heading error then stays within 15°, where the small-angle error model of the
  /// prediction (and of an extended-Kalman fine alignment) holds to ~2 %.
  double max_heading_sigma_rad = 5.0 * units::kDeg_rad;
  HeadingPolicy heading_policy = HeadingPolicy::gyrocompass_else_external;
  /// [-] the levelling needs |f̄| >= this × |g_n|; below it the unit is not at rest on the
  /// Earth (or its accelerometers have failed) and nothing is determined. 0.5: far outside any
  /// grade's scale-factor and bias errors (consumer 5 %, 9 mg).
  double min_specific_force_ratio = 0.5;

  /// Throws ConfigError naming the field unless max_heading_sigma_rad > 0 (not NaN) and
  /// min_specific_force_ratio is in (0, 1).
  void validate() const;
};

/// The result of a coarse alignment.
struct CoarseAlignment {
  /// false: |f̄| below min_specific_force_ratio |g_n|; then nothing is determined: the attitude
  /// is the identity and P is NaN.
  bool levelled = false;
  HeadingSource heading_source = HeadingSource::none;
  GyrocompassStatus gyrocompass = GyrocompassStatus::not_levelled;
  /// Attitude body → NED. With heading_source none it is the levelled attitude with the
  /// levelled frame's heading ψ_L = 0 (a yaw of ≈ 0): roll and pitch are determined, the
  /// heading is not.
  Mat3 C_b_n = Mat3::Identity();
  Quat q_b_n = Quat::Identity();  ///< [-] the same as a quaternion
  att::Euler321 euler;            ///< [rad] the same as 3-2-1 Euler angles
  /// [rad²] predicted covariance of δψ_n (NED rotation-vector error, estimate minus truth).
  /// With heading_source none the level block is resolved in the yaw-0 frame of C_b_n, and
  /// the heading variance is π²/3 (a heading uniform on the circle) with zero correlations.
  Mat3 P_psi_n = Mat3::Zero();
  /// [rad] predicted 1σ of the gyrocompass heading error δψ_D (eq. 2), whether it was used or
  /// not (+∞ at a pole). Compare with max_heading_sigma_rad.
  double gyrocompass_sigma_rad = 0.0;
  double horizontal_earth_rate_radps = 0.0;  ///< [rad/s] Ω cos L at the site
  double gravity_mps2 = 0.0;                 ///< [m/s²] |g_n| at the site
  /// [m/s²] |f̄| − |g_n|: at rest, the accelerometers' errors along the vertical.
  double specific_force_mismatch_mps2 = 0.0;
  Vec3 f_ib_b = Vec3::Zero();      ///< [m/s²] mean specific force f̄
  Vec3 omega_ib_b = Vec3::Zero();  ///< [rad/s] mean angular rate ω̄

  bool heading_determined() const { return heading_source != HeadingSource::none; }
};

/// Coarse alignment from the sums over the interval at the site `site` (geodetic latitude and
/// height; the longitude does not enter). `external`, when given, is used as the heading
/// source if gyrocompassing is not accepted or the policy says external_only. Throws
/// ConfigError (naming "sums.duration_s", "sums.dv_ib_b", "sums.dtheta_ib_b", "site.lat",
/// "site.h", "errors.<field>", "external.<field>" or the config field) for inputs that break
/// a rule; a unit that cannot be levelled or gyrocompassed is a result, not an error.
CoarseAlignment coarse_align(const AlignmentSums& sums, const earth::Lla& site, const AlignmentSensorErrors& errors,
                             const CoarseAlignmentConfig& cfg = {},
                             const std::optional<ExternalHeading>& external = std::nullopt);

}  // namespace navmc::nav
