#include "nav/measurement.hpp"

#include "core/attitude.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

earth::Lla lever_arm_position(const earth::Pva& p, const Vec3& lever_b) {
  const Vec3 r_e = earth::ecef_from_lla(p.pos) + earth::C_n_e(p.pos.lat, p.pos.lon) * (p.q_b_n * lever_b);
  return earth::lla_from_ecef(r_e);
}

Vec3 lever_arm_velocity(const earth::Pva& p, const Vec3& omega_ib_b, const Vec3& lever_b) {
  const Mat3 C = p.q_b_n.toRotationMatrix();
  const Vec3 w_eb = omega_ib_b - C.transpose() * earth::omega_ie_n(p.pos.lat);
  return p.v_eb_n + C * w_eb.cross(lever_b);
}

Vec3 PositionAtLeverArm::innovation3(const InsState& x) const {
  return earth::ned_offset(lever_arm_position(x.pva, lever_b_), z_);
}

void PositionAtLeverArm::linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const {
  const Mat3 C = x.pva.q_b_n.toRotationMatrix();
  nu = innovation3(x);
  H.setZero();
  H.block<3, 3>(0, kIdxP) = -Mat3::Identity();
  H.block<3, 3>(0, kIdxPsi) = att::skew(C * lever_b_);
}

Vec3 VelocityAtLeverArm::innovation3(const InsState& x) const {
  return z_n_ - lever_arm_velocity(x.pva, x.omega_ib_b, lever_b_);
}

void VelocityAtLeverArm::linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const {
  const Mat3 C = x.pva.q_b_n.toRotationMatrix();
  const Vec3& w_ib = own_rate_ ? omega_lin_b_ : x.omega_ib_b;
  const Vec3 w_eb = w_ib - C.transpose() * earth::omega_ie_n(x.pva.pos.lat);
  nu = innovation3(x);
  H.setZero();
  H.block<3, 3>(0, kIdxV) = -Mat3::Identity();
  H.block<3, 3>(0, kIdxPsi) = att::skew(C * w_eb.cross(lever_b_));
  const Mat3 ClX = C * att::skew(lever_b_);
  H.block<3, 3>(0, kIdxBg) = -ClX;
  H.block<3, 3>(0, kIdxSg) = -ClX * w_ib.asDiagonal();
}

Vec3 AttitudeOfMountedUnit::innovation3(const InsState& x) const {
  return att::rotvec_from_quat(z_ * (x.pva.q_b_n * q_m_b_).conjugate());
}

void AttitudeOfMountedUnit::linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const {
  nu = innovation3(x);
  H.setZero();
  H.block<3, 3>(0, kIdxPsi) = -Mat3::Identity();
}

}  // namespace navmc::nav
