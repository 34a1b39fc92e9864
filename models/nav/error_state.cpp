#include "nav/error_state.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "earth/earth.hpp"
#include "earth/wgs84.hpp"

namespace navmc::nav {

void SensorStateConfig::validate(const std::string& p) const {
  require(std::isfinite(sigma) && sigma >= 0.0, p + ".sigma", sigma, "must be finite and >= 0");
  if (model == SensorStateModel::random_walk) {
    require(std::isfinite(psd) && psd >= 0.0, p + ".psd", psd, "must be finite and >= 0");
  }
  if (model == SensorStateModel::gauss_markov) {
    require(std::isfinite(tau_s) && tau_s > 0.0, p + ".tau_s", tau_s, "must be positive for a Gauss-Markov state");
  }
}

namespace {

using att::skew;

/// The geometry of the point, evaluated once: trigonometry, radii and the frame rates.
struct Geometry {
  double L, h, sL, cL, tL, rn, re;
  Vec3 w_ie, w_en;
  explicit Geometry(const earth::Pva& x) : L(x.pos.lat), h(x.pos.h) {
    sL = std::sin(L);
    cL = std::cos(L);
    tL = sL / cL;
    const earth::Radii R = earth::radii_from_sin(sL);
    rn = R.meridian + h;
    re = R.transverse + h;
    const Vec3& v = x.v_eb_n;
    w_ie = Vec3(wgs84::kOmegaIE_rps * cL, 0.0, -wgs84::kOmegaIE_rps * sL);
    w_en = Vec3(v.y() / re, -v.x() / rn, -v.y() * tL / re);  // Groves eq. 5.44
  }
};

struct Partials {
  Mat3 dwie_dp = Mat3::Zero();  ///< ∂ω_ie/∂δp
  Mat3 dwen_dp = Mat3::Zero();  ///< ∂ω_en/∂δp
  Mat3 dwen_dv = Mat3::Zero();  ///< ∂ω_en/∂δv
  Mat3 dg_dp = Mat3::Zero();    ///< ∂g/∂δp
};

Partials partials(const Geometry& g, const Vec3& v) {
  Partials d;
  const double W = wgs84::kOmegaIE_rps;
  const double rn = g.rn, re = g.re;
  // δlat = δp_N / rn, δh = −δp_D.
  d.dwie_dp.col(0) = Vec3(-W * g.sL, 0.0, -W * g.cL) / rn;
  d.dwen_dp.col(0) = Vec3(0.0, 0.0, -v.y() / (re * g.cL * g.cL)) / rn;
  d.dwen_dp.col(2) = Vec3(v.y() / (re * re), -v.x() / (rn * rn), -v.y() * g.tL / (re * re));  // −∂/∂h
  d.dwen_dv.col(0) = Vec3(0.0, -1.0 / rn, 0.0);
  d.dwen_dv.col(1) = Vec3(1.0 / re, 0.0, -g.tL / re);
  // Gravity gradient by central differences of the normal-gravity model (1 m and its
  // latitude equivalent: the model is smooth, truncation ~1e-14 m/s² per m).
  const double dlat = 1.0 / rn;
  d.dg_dp.col(0) = (earth::gravity_n(g.L + dlat, g.h) - earth::gravity_n(g.L - dlat, g.h)) / 2.0;
  d.dg_dp.col(2) = -(earth::gravity_n(g.L, g.h + 1.0) - earth::gravity_n(g.L, g.h - 1.0)) / 2.0;
  return d;
}

}  // namespace

StateMat error_dynamics(const DynamicsPoint& x, const ProcessNoise& m) {
  StateMat F = StateMat::Zero();
  const Geometry g(x.pva);
  const Vec3& v = x.pva.v_eb_n;
  const Partials d = partials(g, v);
  const double rn = g.rn, re = g.re, tL = g.tL;
  const Vec3& w_ie = g.w_ie;
  const Vec3& w_en = g.w_en;
  const Mat3& C = x.C_b_n;
  const Vec3 f_n = C * x.f_ib_b;

  // Position: δṗ = δv + transport of the NED-metre error.
  Mat3 Fpp = Mat3::Zero();
  Fpp(0, 0) = -v.z() / rn;
  Fpp(0, 2) = v.x() / rn;
  Fpp(1, 0) = v.y() * tL / rn;
  Fpp(1, 1) = -(v.z() / re + v.x() * tL / rn);
  Fpp(1, 2) = v.y() / re;
  F.block<3, 3>(kIdxP, kIdxP) = Fpp;
  F.block<3, 3>(kIdxP, kIdxV) = Mat3::Identity();

  // Velocity.
  F.block<3, 3>(kIdxV, kIdxP) = d.dg_dp + skew(v) * (2.0 * d.dwie_dp + d.dwen_dp);
  F.block<3, 3>(kIdxV, kIdxV) = -skew(2.0 * w_ie + w_en) + skew(v) * d.dwen_dv;
  F.block<3, 3>(kIdxV, kIdxPsi) = -skew(f_n);
  const Vec3 ka = (Vec3::Ones() + x.s_a).cwiseInverse();
  F.block<3, 3>(kIdxV, kIdxBa) = -C * ka.asDiagonal();
  F.block<3, 3>(kIdxV, kIdxSa) = -C * x.f_ib_b.cwiseProduct(ka).asDiagonal();

  // Attitude.
  F.block<3, 3>(kIdxPsi, kIdxP) = -(d.dwie_dp + d.dwen_dp);
  F.block<3, 3>(kIdxPsi, kIdxV) = -d.dwen_dv;
  F.block<3, 3>(kIdxPsi, kIdxPsi) = -skew(w_ie + w_en);
  const Vec3 kg = (Vec3::Ones() + x.s_g).cwiseInverse();
  F.block<3, 3>(kIdxPsi, kIdxBg) = -C * kg.asDiagonal();
  F.block<3, 3>(kIdxPsi, kIdxSg) = -C * x.omega_ib_b.cwiseProduct(kg).asDiagonal();

  // Sensor states.
  for (int i = 0; i < 3; ++i) {
    F(kIdxBa + i, kIdxBa + i) = m.accel_bias.f_diag();
    F(kIdxBg + i, kIdxBg + i) = m.gyro_bias.f_diag();
    F(kIdxSa + i, kIdxSa + i) = m.accel_scale.f_diag();
    F(kIdxSg + i, kIdxSg + i) = m.gyro_scale.f_diag();
  }
  return F;
}

StateMat process_noise_density(const DynamicsPoint& x, const ProcessNoise& m) {
  StateMat Q = StateMat::Zero();
  const Mat3& C = x.C_b_n;
  const Vec3 ka = (Vec3::Ones() + x.s_a).cwiseInverse();
  const Vec3 kg = (Vec3::Ones() + x.s_g).cwiseInverse();
  Q.block<3, 3>(kIdxV, kIdxV) = m.accel_psd * C * ka.cwiseAbs2().asDiagonal() * C.transpose();
  Q.block<3, 3>(kIdxPsi, kIdxPsi) = m.gyro_psd * C * kg.cwiseAbs2().asDiagonal() * C.transpose();
  for (int i = 0; i < 3; ++i) {
    Q(kIdxBa + i, kIdxBa + i) = m.accel_bias.q_psd();
    Q(kIdxBg + i, kIdxBg + i) = m.gyro_bias.q_psd();
    Q(kIdxSa + i, kIdxSa + i) = m.accel_scale.q_psd();
    Q(kIdxSg + i, kIdxSg + i) = m.gyro_scale.q_psd();
  }
  return Q;
}

void discretize(const StateMat& F, const StateMat& Q, double dt, StateMat& Phi, StateMat& Qd) {
  const StateMat Fdt = F * dt;
  Phi = StateMat::Identity() + Fdt + 0.5 * Fdt * Fdt;
  const StateMat FQ = F * Q;
  Qd = Q * dt + 0.5 * (FQ + FQ.transpose()) * (dt * dt) + (FQ * F.transpose()) * (dt * dt * dt / 3.0);
}

void propagate_covariance(const StateMat& F, const StateMat& Q, double T, StateMat& P, StateMat* Phi) {
  constexpr int n = 9, s = 12;
  using MatN = Eigen::Matrix<double, n, n>;
  using MatNS = Eigen::Matrix<double, n, s>;
  using VecS = Eigen::Matrix<double, s, 1>;
  const MatN Fn = F.topLeftCorner<n, n>();
  const MatNS Fs = F.topRightCorner<n, s>();
  const VecS fd = F.bottomRightCorner<s, s>().diagonal();
  const MatN Qn = Q.topLeftCorner<n, n>();
  const VecS qs = Q.bottomRightCorner<s, s>().diagonal();
  const double T2 = T * T, T3 = T2 * T;

  // Φ = [[A, B], [0, diag(D)]]
  const MatN FnFn = Fn.lazyProduct(Fn);  // lazy: coefficient-based at these fixed sizes, no GEMM packing
  const MatN A = MatN::Identity() + Fn * T + 0.5 * T2 * FnFn;
  const MatNS FsFd = Fs * fd.asDiagonal();
  const MatNS B = Fs * T + 0.5 * T2 * (Fn.lazyProduct(Fs) + FsFd);
  const VecS D = VecS::Ones() + fd * T + 0.5 * T2 * fd.cwiseAbs2();

  // Q_d blocks
  const MatN FnQn = Fn.lazyProduct(Qn);
  const MatNS FsQs = Fs * qs.asDiagonal();
  const MatN Qd_nn = Qn * T + 0.5 * T2 * (FnQn + FnQn.transpose()) +
                     (T3 / 3.0) * (FnQn.lazyProduct(Fn.transpose()) + FsQs.lazyProduct(Fs.transpose()));
  const MatNS Qd_ns = 0.5 * T2 * FsQs + (T3 / 3.0) * (FsQs * fd.asDiagonal());
  const VecS Qd_ss = qs * T + T2 * fd.cwiseProduct(qs) + (T3 / 3.0) * fd.cwiseAbs2().cwiseProduct(qs);

  // Φ P Φᵀ by blocks
  const MatN Pnn = P.topLeftCorner<n, n>();
  const MatNS Pns = P.topRightCorner<n, s>();
  const Eigen::Matrix<double, s, s> Pss = P.bottomRightCorner<s, s>();
  const MatNS Y = A.lazyProduct(Pns);
  const MatNS U = Y + B.lazyProduct(Pss);
  const MatN APnn = A.lazyProduct(Pnn);
  const MatN Pnn_new =
      APnn.lazyProduct(A.transpose()) + U.lazyProduct(B.transpose()) + B.lazyProduct(Y.transpose()) + Qd_nn;
  const MatNS Pns_new = U * D.asDiagonal() + Qd_ns;
  Eigen::Matrix<double, s, s> Pss_new = D.asDiagonal() * Pss * D.asDiagonal();
  Pss_new.diagonal() += Qd_ss;
  if (Phi) {
    Phi->setZero();
    Phi->topLeftCorner<n, n>() = A;
    Phi->topRightCorner<n, s>() = B;
    Phi->bottomRightCorner<s, s>().diagonal() = D;
  }
  P.topLeftCorner<n, n>() = Pnn_new;
  P.topRightCorner<n, s>() = Pns_new;
  P.bottomLeftCorner<s, n>() = Pns_new.transpose();
  P.bottomRightCorner<s, s>() = Pss_new;
}

Vec3 position_error_n(const earth::Lla& est, const earth::Lla& truth) {
  double dlon = est.lon - truth.lon;
  dlon = std::remainder(dlon, 2.0 * std::numbers::pi);
  return earth::ned_from_lla_delta(est, est.lat - truth.lat, dlon, est.h - truth.h);
}

Vec3 attitude_error_n(const Quat& q_est, const Quat& q_true) {
  return att::rotvec_from_quat(q_est * q_true.conjugate());
}

}  // namespace navmc::nav
