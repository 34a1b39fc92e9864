#include "nav/sensor_mount.hpp"

#include <cmath>

#include "core/attitude.hpp"
#include "core/error.hpp"

namespace navmc::nav {
namespace {

constexpr double kMaxLeverArm_m = 1000.0;   // a point on the airframe, not a distant site
constexpr double kUnitQuatTol = 1e-9;       // | |q| − 1 | allowed for a mounting rotation

Vec3 omega_in_n(const earth::Pva& p) { return earth::omega_ie_n(p.pos.lat) + earth::omega_en_n(p.pos, p.v_eb_n); }

}  // namespace

void SensorMount::validate(const std::string& name) const {
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(lever_arm_b[i]) && std::abs(lever_arm_b[i]) < kMaxLeverArm_m,
            name + ".lever_arm_b[" + std::to_string(i) + "]", lever_arm_b[i],
            "must be finite and shorter than 1000 m");
  }
  const double n = q_s_b.norm();
  require(std::isfinite(n) && std::abs(n - 1.0) <= kUnitQuatTol, name + ".q_s_b", n,
          "must be a unit quaternion (norm 1 to 1e-9)");
}

Vec3 omega_eb_b(const earth::Pva& body, const Vec3& omega_nb_b) {
  return omega_nb_b + body.q_b_n.conjugate() * earth::omega_en_n(body.pos, body.v_eb_n);
}

earth::Pva sensor_pva(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m) {
  earth::Pva s;
  if (m.lever_arm_b.isZero(0.0)) {
    s.pos = body.pos;
    s.v_eb_n = body.v_eb_n;
    s.q_b_n = (body.q_b_n * m.q_s_b).normalized();
    return s;
  }
  const Mat3 C_n_e_b = earth::C_n_e(body.pos.lat, body.pos.lon);
  const Vec3 l_n = body.q_b_n * m.lever_arm_b;                           // C_b_n l_b
  // Position, exact through ECEF: r_es_e = r_eb_e + C_n_e C_b_n l_b.
  s.pos = earth::lla_from_ecef(earth::ecef_from_lla(body.pos) + C_n_e_b * l_n);
  // Velocity in n(b): v_eb_n + C_b_n (ω_eb_b × l_b).
  const Vec3 v_nb = body.v_eb_n + body.q_b_n * omega_eb_b(body, omega_nb_b).cross(m.lever_arm_b);
  // n(b) → n(s): C_n(b)_n(s) = C_e_n(s) C_n_e(b), a rotation of ~|l|/R.
  const Mat3 C_nb_ns = earth::C_e_n(s.pos.lat, s.pos.lon) * C_n_e_b;
  s.v_eb_n = C_nb_ns * v_nb;
  s.q_b_n = (att::quat_from_dcm(C_nb_ns) * body.q_b_n * m.q_s_b).normalized();
  return s;
}

Vec3 sensor_omega_nb(const earth::Pva& body, const Vec3& omega_nb_b, const SensorMount& m,
                     const earth::Pva& sensor) {
  const Vec3 omega_ib_b = omega_nb_b + body.q_b_n.conjugate() * omega_in_n(body);
  return m.q_s_b.conjugate() * omega_ib_b - sensor.q_b_n.conjugate() * omega_in_n(sensor);
}

}  // namespace navmc::nav
