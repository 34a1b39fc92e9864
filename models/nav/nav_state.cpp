#include "nav/nav_state.hpp"

#include "core/attitude.hpp"
#include "earth/earth.hpp"

namespace navmc::nav {

InsState retract(const InsState& x, const StateVec& d) {
  InsState y = x;
  y.pva.pos = earth::lla_plus_ned(x.pva.pos, d.segment<3>(kIdxP));
  y.pva.v_eb_n = x.pva.v_eb_n + d.segment<3>(kIdxV);
  y.pva.q_b_n = (att::quat_from_rotvec(d.segment<3>(kIdxPsi)) * x.pva.q_b_n).normalized();
  y.b_a = x.b_a + d.segment<3>(kIdxBa);
  y.b_g = x.b_g + d.segment<3>(kIdxBg);
  y.s_a = x.s_a + d.segment<3>(kIdxSa);
  y.s_g = x.s_g + d.segment<3>(kIdxSg);
  return y;
}

StateVec local(const InsState& x, const InsState& y) {
  StateVec e;
  e.segment<3>(kIdxP) = position_error_n(x.pva.pos, y.pva.pos);
  e.segment<3>(kIdxV) = x.pva.v_eb_n - y.pva.v_eb_n;
  e.segment<3>(kIdxPsi) = attitude_error_n(x.pva.q_b_n, y.pva.q_b_n);
  e.segment<3>(kIdxBa) = x.b_a - y.b_a;
  e.segment<3>(kIdxBg) = x.b_g - y.b_g;
  e.segment<3>(kIdxSa) = x.s_a - y.s_a;
  e.segment<3>(kIdxSg) = x.s_g - y.s_g;
  return e;
}

}  // namespace navmc::nav
