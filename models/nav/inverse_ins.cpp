#include "nav/inverse_ins.hpp"

#include "core/attitude.hpp"

namespace navmc::nav {

namespace {

/// (I + [c×])⁻¹ b in closed form: (I + [c×])⁻¹ = (I − [c×] + c cᵀ) / (1 + |c|²), which
/// follows from [c×]² = c cᵀ − |c|² I (every matrix this algorithm inverts has that form).
Vec3 solve_i_plus_skew(const Vec3& c, const Vec3& b) {
  return (b - c.cross(b) + c.dot(b) * c) / (1.0 + c.squaredNorm());
}

}  // namespace

InverseIns::InverseIns(const StrapdownConfig& cfg, const earth::Pva& initial)
    : coning_sculling_(cfg.coning_sculling), mirror_(make_strapdown_state(initial)) {}

ImuIncrement InverseIns::step(const earth::Pva& next_in, double dt) {
  earth::Pva next = next_in;
  next.q_b_n.normalize();
  const StrapdownState& s = mirror_;
  const ImuIncrement& prev = s.prev_increment;
  const EpochTerms e1 = epoch_terms(next);
  ImuIncrement inc;

  // Attitude: exp(φ) = q(k)^-1 ⊗ exp(ζ) ⊗ q(k+1).
  const Vec3 zeta = 0.5 * (s.now.omega_in_n + e1.omega_in_n) * dt;
  const Vec3 phi = att::rotvec_from_quat(s.pva.q_b_n.conjugate() * att::quat_from_rotvec(zeta) * next.q_b_n);
  if (coning_sculling_) {
    inc.dtheta_ib_b = solve_i_plus_skew(prev.dtheta_ib_b / 12.0, phi);
  } else {
    inc.dtheta_ib_b = phi;
  }

  // Velocity: Δv_sf_n, back to b(k), then undo rotation compensation and sculling.
  const Vec3 zeta_v = detail::velocity_frame_rotation(s, dt);
  const Vec3 dv_sf_n = next.v_eb_n - s.pva.v_eb_n - detail::gravity_coriolis_mid(s) * dt;
  const Vec3 dv_sf_n0 = solve_i_plus_skew(-0.5 * zeta_v, dv_sf_n);
  Vec3 rhs = s.pva.q_b_n.conjugate() * dv_sf_n0;
  Vec3 c = 0.5 * inc.dtheta_ib_b;
  if (coning_sculling_) {
    c += prev.dtheta_ib_b / 12.0;
    rhs -= prev.dv_ib_b.cross(inc.dtheta_ib_b) / 12.0;
  }
  inc.dv_ib_b = solve_i_plus_skew(c, rhs);

  advance_history(mirror_, next, e1, inc);
  return inc;
}

std::vector<ImuIncrement> inverse_ins(const StrapdownConfig& cfg,
                                           const std::vector<earth::Pva>& truth, double dt) {
  std::vector<ImuIncrement> out;
  if (truth.size() < 2) return out;
  out.reserve(truth.size() - 1);
  InverseIns inv(cfg, truth.front());
  for (std::size_t k = 1; k < truth.size(); ++k) out.push_back(inv.step(truth[k], dt));
  return out;
}

}  // namespace navmc::nav
