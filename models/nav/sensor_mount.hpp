#pragma once
/// @file sensor_mount.hpp
/// Where a sensor sits on a rigid body and how it is turned: the lever arm and the mounting
/// rotation, and the sensor's true position, velocity, attitude and angular rate from the
/// body's (the reference point's) truth.
///
/// The body b is rigid; the sensor frame s is fixed in it, its origin at the lever arm l_b
/// from the body origin, its axes turned by q_s_b (sensor axes → body axes). Then
/// (the rigid-body lever-arm relations, e.g. Groves 2nd ed. ch. 2 and ch. 14, written with the
/// Earth-relative body rate):
///
///   r_es_e = r_eb_e + C_n_e C_b_n l_b                                   (exact, through ECEF)
///   v_es_e = C_n_e [ v_eb_n + C_b_n (ω_eb_b × l_b) ],  ω_eb_b = ω_nb_b + C_n_b ω_en_n
///   C_s_n  = C_b_n C_s_b                               (q_s_n = q_b_n ⊗ q_s_b)
///   ω_is_s = C_b_s ω_ib_b,  ω_ib_b = ω_nb_b + C_n_b ω_in_n               (one rigid body)
///
/// with ω_en_n, ω_in_n and C_n_e at the body's position and velocity.
///
/// Frames of the result: the NED frame at the sensor, n(s), differs from the body's, n(b), by
/// a rotation of about |l|/R ≈ 1e-6 rad for a 6 m lever arm (R ≈ 6.4e6 m). sensor_pva()
/// returns an earth::Pva that is consistent in the sense of that struct: its velocity and its
/// attitude are both resolved in, and relative to, the NED frame at the sensor's own position,
///   v_es_n(s) = C_e_n(s) C_n_e(b) [v_eb_n + C_b_n (ω_eb_b × l_b)],
///   q_s_n(s)  = q_n(b)_n(s) ⊗ q_b_n ⊗ q_s_b,   C_n(b)_n(s) = C_e_n(s) C_n_e(b),
/// so that it can feed the inverse INS (nav/inverse_ins.hpp) of a sensor's own IMU and
/// is the exact time derivative of the sensor's position. In the body's NED frame the
/// attitude is exactly q_b_n ⊗ q_s_b; the two differ by that ~|l|/R rotation.
///
/// The paper's lever-arm terms (§2.4, eq. 28–29) are the measurement model's approximations
/// of these: eq. 28 maps C_b_n l_b into (lat, lon, h) with the curvilinear small-offset map,
/// and eq. 29, C_b_n[(ω_ib_b − C_n_b ω_in_n) × l_b] = C_b_n(ω_nb_b × l_b), leaves out the
/// transport rate ω_en (|ω_en|·|l| ≈ 3e-5 rad/s · 6 m ≈ 2e-4 m/s at 200 m/s). The truth here
/// keeps every term; the filters decide what they neglect.

#include <string>

#include "core/types.hpp"
#include "earth/pva.hpp"

namespace navmc::nav {

struct SensorMount {
  Vec3 lever_arm_b = Vec3::Zero();  ///< [m] sensor origin relative to the body (reference) origin, in body axes
  Quat q_s_b = Quat::Identity();    ///< [-] sensor axes → body axes (mounting rotation): x_b = q_s_b * x_s

  /// Throws ConfigError naming `<name>.lever_arm_b[i]` or `<name>.q_s_b` unless the lever
  /// arm is finite and shorter than 1 km (a point on the airframe) and q_s_b is a unit
  /// quaternion to 1e-9.
  void validate(const std::string& name = "mount") const;
};

/// [rad/s] The body's angular rate relative to the Earth, body axes:
/// ω_eb_b = ω_nb_b + C_n_b ω_en_n(body position, v_eb_n).
Vec3 omega_eb_b(const earth::Pva& body, const Vec3& omega_nb_b);

/// The sensor's true position, velocity and attitude (see the file notes for the frames:
/// velocity and attitude relative to the NED frame at the sensor). `omega_nb_b` [rad/s] is
/// the body's rate relative to NED in body axes at the same epoch (TruthSample::omega_nb_b).
/// A zero lever arm returns the body's position and velocity bit for bit and the attitude
/// q_b_n ⊗ q_s_b.
earth::Pva sensor_pva(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m);

/// The same for a station that also moves relative to the rigid body (structural vibration):
/// displaced by d_b [m], turned by the small rotation vector theta_b [rad] (applied after the
/// mounting, body axes) and moving at v_b [m/s] (body axes, the rate of d_b). The lever arm
/// becomes l_b + d_b, the mounting exp(theta_b) ⊗ q_s_b, and C_b_n v_b adds to the velocity.
earth::Pva sensor_pva(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m, const Vec3& d_b,
                      const Vec3& theta_b, const Vec3& v_b);

/// [rad/s] The sensor frame's rate relative to the NED frame at the sensor, sensor axes:
/// ω_ns_s = C_b_s ω_ib_b − C_n_s ω_in_n(sensor), with ω_ib_b = ω_nb_b + C_n_b ω_in_n(body).
/// `sensor` is sensor_pva(body, omega_nb_b, m) (passed in so that it is computed once).
Vec3 sensor_omega_nb(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m,
                     const earth::Pva& sensor);

}  // namespace navmc::nav
