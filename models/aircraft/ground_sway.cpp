#include "aircraft/ground_sway.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <numbers>

#include "core/attitude.hpp"
#include "core/error.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {
namespace {

constexpr double kMaxAbsLat_rad = 89.9 * units::kDeg_rad;
constexpr double kMaxParkingTilt_rad = 45.0 * units::kDeg_rad;
constexpr double kMinHeight_m = -1000.0, kMaxHeight_m = 10000.0;
constexpr double kMaxRotation_rad = 0.01;   // per-axis mode shape: sway, not manoeuvre
constexpr double kMaxTranslation_m = 0.1;   // per-axis mode shape
constexpr double kMinCornerRatio = 2.0;

using Mat4 = Eigen::Matrix4d;
using Vec4 = Eigen::Vector4d;

/// F with F Fᵀ = Q for a symmetric positive semi-definite Q (eigenvalues below zero from
/// rounding taken as zero).
Mat4 psd_factor(const Mat4& Q) {
  const Eigen::SelfAdjointEigenSolver<Mat4> es(0.5 * (Q + Q.transpose()));
  const Vec4 d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal();
}

/// The right Jacobian of SO(3) at θ: for C = C0 exp([θ×]), Ċ = C [(J_r θ̇)×].
Mat3 right_jacobian(const Vec3& theta) {
  const double a2 = theta.squaredNorm();
  const Mat3 K = att::skew(theta);
  if (a2 < 1e-8) {  // |θ| < 1e-4 rad: series, truncation < a⁴/120 ≈ 1e-18
    return Mat3::Identity() - (0.5 - a2 / 24.0) * K + (1.0 / 6.0 - a2 / 120.0) * K * K;
  }
  const double a = std::sqrt(a2);
  return Mat3::Identity() - (1.0 - std::cos(a)) / a2 * K + (a - std::sin(a)) / (a2 * a) * K * K;
}

}  // namespace

SwayModes SwayModes::engine_running() {
  SwayModes m;
  m.num_modes = 3;
  m.modes[0] = {12.0, 0.03, Vec3(0.0, 10e-6, 0.0), Vec3(0.0, 0.0, 40e-6)};
  m.modes[1] = {18.0, 0.03, Vec3(3e-6, 0.0, 6e-6), Vec3(0.0, 15e-6, 0.0)};
  m.modes[2] = {25.0, 0.04, Vec3(2e-6, 2e-6, 0.0), Vec3(3e-6, 0.0, 5e-6)};
  return m;
}

SwayModes SwayModes::gusty_wind() {
  SwayModes m;
  m.num_modes = 3;
  m.modes[0] = {1.5, 0.08, Vec3(40e-6, 0.0, 0.0), Vec3(0.0, 0.5e-3, 0.0)};
  m.modes[1] = {1.9, 0.08, Vec3(0.0, 20e-6, 0.0), Vec3(0.05e-3, 0.0, 0.3e-3)};
  m.modes[2] = {0.8, 0.06, Vec3(0.0, 0.0, 10e-6), Vec3(0.1e-3, 0.2e-3, 0.0)};
  return m;
}

Vec3 SwayModes::rotation_rms_rad() const {
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < num_modes; ++i) v += modes[static_cast<std::size_t>(i)].rotation_rad.cwiseAbs2();
  return v.cwiseSqrt();
}

Vec3 SwayModes::translation_rms_m() const {
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < num_modes; ++i) v += modes[static_cast<std::size_t>(i)].translation_m.cwiseAbs2();
  return v.cwiseSqrt();
}

void SwayModes::validate(const std::string& prefix, double dt_s) const {
  require(num_modes >= 0 && num_modes <= kMaxModes, prefix + ".num_modes", num_modes, "must be in [0, 4]");
  require(std::isfinite(forcing_corner_ratio) && forcing_corner_ratio >= kMinCornerRatio,
          prefix + ".forcing_corner_ratio", forcing_corner_ratio,
          "must be finite and >= 2 (the forcing's corner above the mode)");
  const double nyquist_hz = 0.5 / dt_s;
  for (int i = 0; i < num_modes; ++i) {
    const SwayMode& m = modes[static_cast<std::size_t>(i)];
    const std::string f = prefix + ".modes[" + std::to_string(i) + "].";
    require(std::isfinite(m.frequency_hz) && m.frequency_hz > 0.0 && m.frequency_hz < nyquist_hz, f + "frequency_hz",
            m.frequency_hz,
            ("must be > 0 and below the Nyquist frequency " + to_error_string(nyquist_hz) + " Hz of the sample rate")
                .c_str());
    require(std::isfinite(m.damping_ratio) && m.damping_ratio > 0.0 && m.damping_ratio < 1.0, f + "damping_ratio",
            m.damping_ratio, "must be in (0, 1)");
    require(m.rotation_rad.allFinite() && m.rotation_rad.cwiseAbs().maxCoeff() <= kMaxRotation_rad,
            f + "rotation_rad", m.rotation_rad.cwiseAbs().maxCoeff(),
            "components must be finite and at most 0.01 rad (sway, not manoeuvre)");
    require(m.translation_m.allFinite() && m.translation_m.cwiseAbs().maxCoeff() <= kMaxTranslation_m,
            f + "translation_m", m.translation_m.cwiseAbs().maxCoeff(),
            "components must be finite and at most 0.1 m (sway, not motion)");
  }
}

Quat GroundSwayConfig::q_p_n() const { return att::quat_from_euler({roll_rad, pitch_rad, heading_rad}); }

Vec3 GroundSwayConfig::rotation_rms_rad() const {
  return (engine.rotation_rms_rad().cwiseAbs2() + gust.rotation_rms_rad().cwiseAbs2()).cwiseSqrt();
}

Vec3 GroundSwayConfig::translation_rms_m() const {
  return (engine.translation_rms_m().cwiseAbs2() + gust.translation_rms_m().cwiseAbs2()).cwiseSqrt();
}

void GroundSwayConfig::validate(double dt_s) const {
  require(std::isfinite(dt_s) && dt_s > 0.0, "period_ns", dt_s * 1e9, "must be > 0");
  require(std::isfinite(rest.lat) && std::abs(rest.lat) <= kMaxAbsLat_rad, "rest.lat", rest.lat,
          "must be within 89.9 deg of the equator (the NED frame of a swaying point stays defined)");
  require(std::isfinite(rest.lon), "rest.lon", rest.lon, "must be finite");
  require(std::isfinite(rest.h) && rest.h >= kMinHeight_m && rest.h <= kMaxHeight_m, "rest.h", rest.h,
          "must be in [-1000, 10000] m (a point on the ground)");
  require(std::isfinite(heading_rad), "heading_rad", heading_rad, "must be finite");
  require(std::isfinite(pitch_rad) && std::abs(pitch_rad) <= kMaxParkingTilt_rad, "pitch_rad", pitch_rad,
          "must be within 45 deg (a parking attitude, far from gimbal lock)");
  require(std::isfinite(roll_rad) && std::abs(roll_rad) <= kMaxParkingTilt_rad, "roll_rad", roll_rad,
          "must be within 45 deg (a parking attitude)");
  engine.validate("engine", dt_s);
  gust.validate("gust", dt_s);
}

GroundSway::GroundSway(const GroundSwayConfig& cfg, Ticks period, std::uint64_t seed, std::uint64_t run,
                       std::uint32_t instance)
    : cfg_(cfg),
      period_(period),
      dt_s_(to_seconds(period)),
      engine_stream_({seed, run, StreamSource::vibration, instance}),
      gust_stream_({seed, run, StreamSource::wind, instance}) {
  require(period > 0, "period_ns", period, "must be > 0");
  cfg_.validate(dt_s_);
  C_p_n0_ = att::dcm_from_quat(cfg_.q_p_n());
  C_n0_e_ = earth::C_n_e(cfg_.rest.lat, cfg_.rest.lon);
  const earth::Radii r0 = earth::radii(cfg_.rest.lat);
  rn0_ = r0.meridian + cfg_.rest.h;
  re0_cos0_ = (r0.transverse + cfg_.rest.h) * std::cos(cfg_.rest.lat);
  init_family(cfg_.engine, engine_stream_, engine_);
  init_family(cfg_.gust, gust_stream_, gust_);
}

void GroundSway::init_family(const SwayModes& fam, RandomStream& stream,
                             std::array<Mode, SwayModes::kMaxModes>& modes) {
  for (int i = 0; i < fam.num_modes; ++i) {
    const SwayMode& sm = fam.modes[static_cast<std::size_t>(i)];
    Mode& m = modes[static_cast<std::size_t>(i)];
    m.omega = 2.0 * std::numbers::pi * sm.frequency_hz;
    m.zeta = sm.damping_ratio;
    m.R = sm.rotation_rad;
    m.T = sm.translation_m;
    const double w = m.omega, wf = fam.forcing_corner_ratio * w;
    // x = [ω η, η̇, u/ω, u̇/(ω ω_f)]: ẋ = A x + B w, B = e_3 for now (scaled below).
    Mat4 A;
    A << 0.0, w, 0.0, 0.0,                   //
        -w, -2.0 * m.zeta * w, w, 0.0,       //
        0.0, 0.0, 0.0, wf,                   //
        0.0, 0.0, -wf, -2.0 * wf;
    // Stationary covariance: (I ⊗ A + A ⊗ I) vec P = −vec(B Bᵀ) (column-major vec).
    Eigen::Matrix<double, 16, 16> K = Eigen::Matrix<double, 16, 16>::Zero();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) {
          K(4 * c + r, 4 * c + k) += A(r, k);  // (A P)(r, c) = Σ_k A(r, k) P(k, c)
          K(4 * c + r, 4 * k + r) += A(c, k);  // (P Aᵀ)(r, c) = Σ_k P(r, k) A(c, k)
        }
    Eigen::Matrix<double, 16, 1> rhs = Eigen::Matrix<double, 16, 1>::Zero();
    rhs(15) = -1.0;  // −(B Bᵀ)(3, 3)
    const Eigen::Matrix<double, 16, 1> vecP = K.fullPivLu().solve(rhs);
    Mat4 P = Eigen::Map<const Mat4>(vecP.data());
    P = 0.5 * (P + P.transpose());
    // Scale the forcing so that Var η = P(0, 0)/ω² = 1.
    P *= w * w / P(0, 0);
    m.Phi = (A * dt_s_).exp();
    m.F = psd_factor(P - m.Phi * P * m.Phi.transpose());
    const Mat4 L = psd_factor(P);
    Vec4 n;
    for (int j = 0; j < 4; ++j) n(j) = stream.normal();
    m.x = L * n;
  }
}

void GroundSway::add_family(int n, std::array<Mode, SwayModes::kMaxModes>& modes, RandomStream& stream) {
  for (int i = 0; i < n; ++i) {
    Mode& m = modes[static_cast<std::size_t>(i)];
    const double w = m.omega;
    const double eta = m.x(0) / w, eta_dot = m.x(1), u = w * m.x(2);
    const double eta_ddot = u - 2.0 * m.zeta * w * eta_dot - w * w * eta;
    sway_.theta_rad += eta * m.R;
    sway_.theta_dot_rps += eta_dot * m.R;
    sway_.d_m += eta * m.T;
    sway_.d_dot_mps += eta_dot * m.T;
    sway_.d_ddot_mps2 += eta_ddot * m.T;
    Vec4 nu;
    for (int j = 0; j < 4; ++j) nu(j) = stream.normal();
    m.x = m.Phi * m.x + m.F * nu;
  }
}

TruthSample GroundSway::next() {
  sway_ = SwayState{};
  add_family(cfg_.engine.num_modes, engine_, engine_stream_);
  add_family(cfg_.gust.num_modes, gust_, gust_stream_);

  TruthSample s;
  s.t = t_;
  t_ += period_;
  const Vec3 d_n0 = C_p_n0_ * sway_.d_m;
  earth::Pva& pva = s.pva;
  pva.pos = earth::lla_plus_ned(cfg_.rest, d_n0);
  // The exact rate of the curvilinear position: d(lat)/dt = ḋ_N/(R_N0 + h0), so
  // v_N = (R_N + h) d(lat)/dt; likewise east; v_D = ḋ_D.
  const earth::Radii r = earth::radii(pva.pos.lat);
  const Vec3 k((r.meridian + pva.pos.h) / rn0_, (r.transverse + pva.pos.h) * std::cos(pva.pos.lat) / re0_cos0_, 1.0);
  pva.v_eb_n = k.cwiseProduct(C_p_n0_ * sway_.d_dot_mps);
  s.a_eb_n = k.cwiseProduct(C_p_n0_ * sway_.d_ddot_mps2);
  // Attitude: the parked frame turned by θ, relative to the Earth; resolved in the NED frame at
  // the displaced position.
  Mat3 C_n0_n = Mat3::Identity();
  if (pva.pos.lat != cfg_.rest.lat || pva.pos.lon != cfg_.rest.lon) {
    C_n0_n = earth::C_e_n(pva.pos.lat, pva.pos.lon) * C_n0_e_;
  }
  const Mat3 C_b_n = C_n0_n * C_p_n0_ * att::dcm_from_rotvec(sway_.theta_rad);
  pva.q_b_n = att::quat_from_dcm(C_b_n);
  s.omega_nb_b = right_jacobian(sway_.theta_rad) * sway_.theta_dot_rps -
                 C_b_n.transpose() * earth::omega_en_n(pva.pos, pva.v_eb_n);
  return s;
}

std::vector<TruthSample> ground_sway_truth(const GroundSwayConfig& cfg, Ticks period, Ticks duration,
                                           std::uint64_t seed, std::uint64_t run, std::uint32_t instance) {
  require(period > 0, "period_ns", period, "must be > 0");
  require(duration >= 0 && duration % period == 0, "duration_ns", duration,
          "must be a non-negative whole number of periods");
  GroundSway sway(cfg, period, seed, run, instance);
  std::vector<TruthSample> out;
  out.reserve(static_cast<std::size_t>(duration / period) + 1);
  for (Ticks t = 0; t <= duration; t += period) out.push_back(sway.next());
  return out;
}

}  // namespace navmc::aircraft
