// Structural vibration at the radar IMU station (models/aircraft/vibration.hpp): the exact
// zero-order-hold discretization against a fine RK4 integration of the modal equation, the
// stationary RMS equal to the configured one, the lag-one autocorrelation of the discrete
// process, the static response to a steady gust, reproducibility and bad settings.
//
// Statistics: one fixed key per check. The sample variance of a correlated sequence of duration
// T has a relative standard error of about √(2 τ_c / T), τ_c = 1/(ζω) the envelope time.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "aircraft/vibration.hpp"
#include "core/error.hpp"

namespace navmc::aircraft {
namespace {

constexpr double kDt_s = 0.01;  // the truth rate of the paper case, 100 Hz

VibrationConfig one_mode(double f_hz, double zeta) {
  VibrationConfig c;
  c.num_modes = 1;
  c.modes[0] = {f_hz, zeta, Vec3(1.0, 0.0, 0.0), Vec3(0.0, 1.0, 0.0), 0.0};
  return c;
}

TEST(StructuralVibration, OneStepEqualsTheModalEquationIntegratedWithTheHeldInput) {
  // GIVEN a 7 Hz, ζ 0.03 mode at 100 Hz (ω dt = 0.44: far from the small-step regime)
  StructuralVibration v(one_mode(7.0, 0.03), kDt_s, 1, 0);
  const double w = 2.0 * std::numbers::pi * 7.0, z = 0.03;
  VibrationSample a = v.step();
  for (int k = 0; k < 50; ++k) {
    const VibrationSample b = v.step();
    // The input held over [t_k, t_k+1), recovered from the sample's acceleration.
    const double eta = a.d_m.x(), eta_dot = a.v_mps.x();
    const double u = a.a_mps2.x() + 2.0 * z * w * eta_dot + w * w * eta;
    // WHEN the modal equation is integrated by RK4 in 1000 substeps with that input
    double x0 = eta, x1 = eta_dot;
    const int n = 1000;
    const double h = kDt_s / n;
    const auto f = [&](double p, double q) { return std::pair{q, u - 2.0 * z * w * q - w * w * p}; };
    for (int i = 0; i < n; ++i) {
      const auto [k1a, k1b] = f(x0, x1);
      const auto [k2a, k2b] = f(x0 + 0.5 * h * k1a, x1 + 0.5 * h * k1b);
      const auto [k3a, k3b] = f(x0 + 0.5 * h * k2a, x1 + 0.5 * h * k2b);
      const auto [k4a, k4b] = f(x0 + h * k3a, x1 + h * k3b);
      x0 += h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a);
      x1 += h / 6.0 * (k1b + 2 * k2b + 2 * k3b + k4b);
    }
    // THEN the next sample is that state (RK4 error ~1e-14 relative at this substep)
    EXPECT_NEAR(b.d_m.x(), x0, 1e-12 * (1.0 + std::abs(x0)));
    EXPECT_NEAR(b.v_mps.x(), x1, 1e-10 * (1.0 + std::abs(x1)));
    // AND the rotation follows the same modal coordinate
    EXPECT_EQ(b.theta_rad.y(), b.d_m.x());
    EXPECT_EQ(b.omega_rps.y(), b.v_mps.x());
    a = b;
  }
}

TEST(StructuralVibration, StationaryRmsAndLagOneCorrelationAreTheConfiguredOnes) {
  for (const double f_hz : {2.0, 7.0, 23.0}) {
    const double zeta = 0.03, w = 2.0 * std::numbers::pi * f_hz;
    StructuralVibration v(one_mode(f_hz, zeta), kDt_s, 7, static_cast<std::uint64_t>(f_hz));
    // 20,000 s: with τ_c = 1/(ζω) the variance's relative standard error is √(2 τ_c/T)
    // (0.0073 at 7 Hz, 0.013 at 2 Hz); 4.5 of those.
    constexpr int kSteps = 2'000'000;
    double s00 = 0.0, s01 = 0.0, prev = 0.0;
    for (int k = 0; k < kSteps; ++k) {
      const double eta = v.step().d_m.x();
      s00 += eta * eta;
      if (k > 0) s01 += eta * prev;
      prev = eta;
    }
    const double var = s00 / kSteps, r1 = s01 / (kSteps - 1) / var;
    const double se = std::sqrt(2.0 / (zeta * w * kSteps * kDt_s));
    EXPECT_NEAR(var, 1.0, 4.5 * se) << f_hz << " Hz";
    // Lag one of the sampled oscillator ≈ cos(ω_d dt) e^{−ζ ω dt} for light damping.
    const double wd = w * std::sqrt(1.0 - zeta * zeta);
    const double r1_cont = std::exp(-zeta * w * kDt_s) * (std::cos(wd * kDt_s) + zeta * w / wd * std::sin(wd * kDt_s));
    std::printf("%5.1f Hz: var %.4f (se %.4f), lag-1 corr %.4f (continuous-forcing value %.4f)\n", f_hz, var, se, r1,
                r1_cont);
    EXPECT_NEAR(r1, r1_cont, 0.02 + 5.0 * se) << f_hz << " Hz";
    EXPECT_NEAR(v.forcing_psd(0), 4.0 * zeta * w * w * w, 1e-9 * w * w * w);
  }
}

TEST(StructuralVibration, SteadyGustGivesTheStaticModalDeflection) {
  // Turbulence only: a constant vertical gust W with gain g settles to η = g W / ω².
  VibrationConfig c = one_mode(7.0, 0.05);
  c.random_forcing = false;
  c.modes[0].turbulence_gain = 2.0;
  StructuralVibration v(c, kDt_s, 1, 0);
  VibrationSample s;
  for (int k = 0; k < 5000; ++k) s = v.step(3.0);  // 50 s ≫ 1/(ζω) = 0.45 s
  const double w = 2.0 * std::numbers::pi * 7.0;
  EXPECT_NEAR(s.d_m.x(), 2.0 * 3.0 / (w * w), 1e-12);
  EXPECT_NEAR(s.v_mps.x(), 0.0, 1e-12);
}

TEST(StructuralVibration, OffIsExactlyZeroAndTheSameKeyGivesTheSameMotion) {
  StructuralVibration off(VibrationConfig{}, kDt_s, 1, 0);
  for (int k = 0; k < 10; ++k) {
    const VibrationSample s = off.step(5.0);
    EXPECT_EQ(s.d_m, Vec3::Zero());
    EXPECT_EQ(s.omega_rps, Vec3::Zero());
  }
  StructuralVibration a(VibrationConfig::nose_preset(), kDt_s, 3, 4), b(VibrationConfig::nose_preset(), kDt_s, 3, 4),
      c(VibrationConfig::nose_preset(), kDt_s, 3, 5);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const VibrationSample sa = a.step(), sb = b.step(), sc = c.step();
    EXPECT_EQ(sa.d_m, sb.d_m);
    EXPECT_EQ(sa.a_mps2, sb.a_mps2);
    differs = differs || sa.d_m != sc.d_m;
  }
  EXPECT_TRUE(differs);
}

TEST(StructuralVibration, BadSettingsNameTheField) {
  VibrationConfig c = one_mode(60.0, 0.03);  // above the 50 Hz Nyquist frequency of 100 Hz
  try {
    StructuralVibration v(c, kDt_s, 1, 0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "modes[0].frequency_hz");
  }
  c = one_mode(7.0, 1.0);
  try {
    StructuralVibration v(c, kDt_s, 1, 0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "modes[0].damping_ratio");
  }
}

}  // namespace
}  // namespace navmc::aircraft
