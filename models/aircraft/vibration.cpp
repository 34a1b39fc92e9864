#include "aircraft/vibration.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace navmc::aircraft {

/// [1/(m s)] Vertical-gust forcing of the first bending mode: 0.5 ω² per m/s, so that the
/// quasi-static gust load of a 1 m/s vertical gust bends the nose by 0.5 of the mode's random
/// RMS (0.75 mm) — an assumption like the rest of the preset.
constexpr double kNoseBendingGustGain = 0.5 * (2.0 * 3.14159265358979323846 * 7.0) * (2.0 * 3.14159265358979323846 * 7.0);

VibrationConfig VibrationConfig::nose_preset() {
  VibrationConfig c;
  c.num_modes = 3;
  c.modes[0] = {7.0, 0.03, Vec3(0.0, 0.0, 1.5e-3), Vec3(0.0, 0.3e-3, 0.0), kNoseBendingGustGain};
  c.modes[1] = {9.0, 0.03, Vec3(0.0, 1.0e-3, 0.0), Vec3(0.0, 0.0, 0.2e-3), 0.0};
  c.modes[2] = {23.0, 0.05, Vec3(0.0, 0.0, 0.3e-3), Vec3::Zero(), 0.0};
  return c;
}

void VibrationConfig::validate(double dt_s) const {
  require(std::isfinite(dt_s) && dt_s > 0.0, "dt_s", dt_s, "must be finite and > 0");
  require(num_modes >= 0 && num_modes <= kMaxModes, "num_modes", num_modes, "must be in [0, 4]");
  const double nyquist_hz = 0.5 / dt_s;
  for (int i = 0; i < num_modes; ++i) {
    const StructuralMode& m = modes[static_cast<std::size_t>(i)];
    const std::string f = "modes[" + std::to_string(i) + "].";
    require(std::isfinite(m.frequency_hz) && m.frequency_hz > 0.0 && m.frequency_hz < nyquist_hz,
            f + "frequency_hz", m.frequency_hz,
            ("must be > 0 and below the Nyquist frequency " + to_error_string(nyquist_hz) + " Hz of the truth rate").c_str());
    require(std::isfinite(m.damping_ratio) && m.damping_ratio > 0.0 && m.damping_ratio < 1.0, f + "damping_ratio",
            m.damping_ratio, "must be in (0, 1)");
    require(m.translation_m.allFinite(), f + "translation_m", m.translation_m.norm(), "must be finite");
    require(m.rotation_rad.allFinite(), f + "rotation_rad", m.rotation_rad.norm(), "must be finite");
    require(std::isfinite(m.turbulence_gain), f + "turbulence_gain", m.turbulence_gain, "must be finite");
  }
}

StructuralVibration::StructuralVibration(const VibrationConfig& cfg, double dt_s, std::uint64_t seed,
                                         std::uint64_t run, std::uint32_t instance)
    : cfg_((cfg.validate(dt_s), cfg)), dt_s_(dt_s), stream_({seed, run, StreamSource::vibration, instance}) {
  for (int i = 0; i < cfg_.num_modes; ++i) {
    const StructuralMode& sm = cfg_.modes[static_cast<std::size_t>(i)];
    Mode& m = m_[static_cast<std::size_t>(i)];
    m.omega = 2.0 * std::numbers::pi * sm.frequency_hz;
    m.zeta = sm.damping_ratio;
    const double w = m.omega, z = m.zeta, wd = w * std::sqrt(1.0 - z * z);
    const double e = std::exp(-z * w * dt_s), c = std::cos(wd * dt_s), s = std::sin(wd * dt_s);
    // Φ = e^{A dt}, A = [[0, 1], [−ω², −2ζω]].
    m.phi[0][0] = e * (c + z * w / wd * s);
    m.phi[0][1] = e * s / wd;
    m.phi[1][0] = -e * w * w / wd * s;
    m.phi[1][1] = e * (c - z * w / wd * s);
    // Γ = A⁻¹ (Φ − I) B, B = [0, 1]ᵀ, A⁻¹ = [[−2ζ/ω, −1/ω²], [1, 0]].
    const double g0 = m.phi[0][1], g1 = m.phi[1][1] - 1.0;
    m.gamma[0] = -2.0 * z / w * g0 - g1 / (w * w);
    m.gamma[1] = g0;
    // Stationary covariance for a unit per-step input variance: P = Φ P Φᵀ + Γ Γᵀ, solved as
    // (I − Φ ⊗ Φ) vec P = vec ΓΓᵀ; then the input σ that makes Var η = 1.
    Eigen::Matrix2d F;
    F << m.phi[0][0], m.phi[0][1], m.phi[1][0], m.phi[1][1];
    Eigen::Vector2d G(m.gamma[0], m.gamma[1]);
    Eigen::Matrix4d K = Eigen::Matrix4d::Identity();
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int cc = 0; cc < 2; ++cc)
          for (int d = 0; d < 2; ++d) K(2 * a + cc, 2 * b + d) -= F(a, b) * F(cc, d);
    const Eigen::Matrix2d GG = G * G.transpose();
    const Eigen::Vector4d vecP = K.partialPivLu().solve(Eigen::Vector4d(GG(0, 0), GG(0, 1), GG(1, 0), GG(1, 1)));
    Eigen::Matrix2d P;
    P << vecP(0), vecP(1), vecP(2), vecP(3);
    m.sigma_u = cfg_.random_forcing ? 1.0 / std::sqrt(P(0, 0)) : 0.0;
    P /= P(0, 0);  // unit Var η
    // Stationary start (two normals per mode, drawn whatever the forcing setting).
    const double n0 = stream_.normal(), n1 = stream_.normal();
    if (cfg_.random_forcing) {
      const Eigen::Matrix2d L = Eigen::LLT<Eigen::Matrix2d>(0.5 * (P + P.transpose())).matrixL();
      m.eta = L(0, 0) * n0;
      m.eta_dot = L(1, 0) * n0 + L(1, 1) * n1;
    }
  }
}

double StructuralVibration::forcing_psd(int i) const {
  const Mode& m = m_[static_cast<std::size_t>(i)];
  return 4.0 * m.zeta * m.omega * m.omega * m.omega;
}

VibrationSample StructuralVibration::step(double w_gust_mps) {
  VibrationSample out;
  for (int i = 0; i < cfg_.num_modes; ++i) {
    const StructuralMode& sm = cfg_.modes[static_cast<std::size_t>(i)];
    Mode& m = m_[static_cast<std::size_t>(i)];
    const double u = m.sigma_u * stream_.normal() + sm.turbulence_gain * w_gust_mps;  // held over the step
    const double eta_ddot = u - 2.0 * m.zeta * m.omega * m.eta_dot - m.omega * m.omega * m.eta;
    out.d_m += m.eta * sm.translation_m;
    out.v_mps += m.eta_dot * sm.translation_m;
    out.a_mps2 += eta_ddot * sm.translation_m;
    out.theta_rad += m.eta * sm.rotation_rad;
    out.omega_rps += m.eta_dot * sm.rotation_rad;
    out.eta[static_cast<std::size_t>(i)] = m.eta;
    out.eta_dot[static_cast<std::size_t>(i)] = m.eta_dot;
    const double eta = m.phi[0][0] * m.eta + m.phi[0][1] * m.eta_dot + m.gamma[0] * u;
    const double eta_dot = m.phi[1][0] * m.eta + m.phi[1][1] * m.eta_dot + m.gamma[1] * u;
    m.eta = eta;
    m.eta_dot = eta_dot;
  }
  return out;
}

}  // namespace navmc::aircraft
