// Dryden turbulence (models/aircraft/dryden.hpp): scale lengths and intensities against the
// MIL-F-8785C formulas and Figure 7, and the generated gusts against the specification's
// spectra: variance, Welch PSD, autocorrelation; reproducibility, zero when off, validation,
// no allocation per step.
//
// Statistics are honest in the sense of ../shared/design/STYLE.md: one seed fixed once, run
// lengths fixed, every bound derived from the sampling distribution of its estimator and
// stated where it is checked:
//  - sample variance s² of a zero-mean Gaussian process sampled N times:
//    Var(s²)/σ⁴ ≈ (2/N) Σ_m ρ_m² (continuous limit 2τ/T for a Gauss–Markov u, 5τ/(4T) for
//    the second-order v, w; i.e. N_eff = T/τ for a variance, T/(2τ) for a mean);
//  - sample autocorrelation r_k: Bartlett's formula with the analytic ρ;
//  - Welch PSD with K Hann segments at 50 % overlap: each bin ~ Φ χ²_ν/ν, and a band mean
//    of B bins the same with ν from the known bin-to-bin and segment-to-segment correlations
//    of the Hann window.
// kSigmas = 4.5 for Gaussian bounds and a 1e-4 two-sided χ² probability per band keep the
// chance that a correct model fails any of the checks below ~0.1 %.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/quadrature/exp_sinh.hpp>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <vector>

#include "aircraft/dryden.hpp"
#include "core/error.hpp"
#include "allocation_counter.hpp"  // this program counts its heap allocations
#include "test_support.hpp"


namespace navmc::aircraft {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSeed = 19801105;  // MIL-F-8785C's date, 5 Nov 1980; fixed once
constexpr double kSigmas = 4.5;             // Gaussian bound for the statistical checks (file notes)
constexpr double kIssueVarianceBound = 0.10;  // the issue's bound: sample σ² within 10 % of σ²
constexpr double kFormulaTol = 1e-12;       // relative; a transcription check, rounding only

// The seed paper's case: 10,000 ft, moderate, V = 150 m/s (τ_u = 533.4/150 = 3.56 s).
constexpr double kPaperH_m = 10000.0 * kFoot_m;
constexpr double kPaperV_mps = 150.0;

DrydenConfig moderate() {
  DrydenConfig c;
  c.level = DrydenConfig::Level::moderate;
  return c;
}

// ============================ 1. scale lengths and intensities ============================

TEST(DrydenScales, PaperCase10000ftModerate) {
  // Figure 7, 1e-3 row: 10.1 ft/s at 7500 ft, 8.0 at 15000 ft → 9.4 ft/s at 10000 ft.
  const Vec3 sigma = dryden_intensities_mps(moderate(), kPaperH_m);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sigma[i], 9.4 * kFoot_m, kFormulaTol * 9.4 * kFoot_m);
  EXPECT_NEAR(sigma[0], 2.865, 1e-3);  // [m/s] the paper's "2.9 m/s"
  const Vec3 L = dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, kPaperH_m);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(L[i], 1750.0 * kFoot_m);  // 533.4 m
  const Vec3 L1797 = dryden_scale_lengths_m(DrydenConfig::Spec::mil_hdbk_1797, kPaperH_m);
  EXPECT_DOUBLE_EQ(L1797[0], 1750.0 * kFoot_m);
  EXPECT_DOUBLE_EQ(L1797[1], 875.0 * kFoot_m);
  EXPECT_DOUBLE_EQ(L1797[2], 875.0 * kFoot_m);
  EXPECT_DOUBLE_EQ(dryden_low_altitude_weight(kPaperH_m), 0.0);
}

TEST(DrydenScales, LowAltitude500ft) {
  const double h = 500.0 * kFoot_m;
  // Hand values: 0.177 + 0.000823·500 = 0.5885; L_u = 500/0.5885^1.2 = 944.657 ft;
  // σ_u/σ_w = 1/0.5885^0.4 = 1.236236; σ_w = 0.1 · 30 kt = 1.54333 m/s.
  const Vec3 L = dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, h);
  EXPECT_NEAR(L[0] / kFoot_m, 944.657, 1e-3);
  EXPECT_NEAR(L[1] / kFoot_m, 944.657, 1e-3);
  EXPECT_NEAR(L[2] / kFoot_m, 500.0, 1e-9);
  const Vec3 L1797 = dryden_scale_lengths_m(DrydenConfig::Spec::mil_hdbk_1797, h);
  EXPECT_NEAR(L1797[0] / kFoot_m, 944.657, 1e-3);
  EXPECT_NEAR(L1797[1] / kFoot_m, 944.657 / 2.0, 1e-3);
  EXPECT_NEAR(L1797[2] / kFoot_m, 250.0, 1e-9);
  const Vec3 s = dryden_intensities_mps(moderate(), h);
  EXPECT_NEAR(s[2], 0.1 * 30.0 * kKnot_mps, kFormulaTol);
  EXPECT_NEAR(s[0], 1.236236 * 0.1 * 30.0 * kKnot_mps, 1e-6);
  EXPECT_DOUBLE_EQ(s[0], s[1]);
  EXPECT_DOUBLE_EQ(dryden_low_altitude_weight(h), 1.0);
  // W20 by level: light 15 kt, severe 45 kt.
  DrydenConfig c = moderate();
  c.level = DrydenConfig::Level::light;
  EXPECT_NEAR(dryden_intensities_mps(c, h)[2], 1.5 * kKnot_mps, kFormulaTol);
  c.level = DrydenConfig::Level::severe;
  EXPECT_NEAR(dryden_intensities_mps(c, h)[2], 4.5 * kKnot_mps, kFormulaTol);
  c.wind_20ft_override_mps = 10.0;
  EXPECT_NEAR(dryden_intensities_mps(c, h)[2], 1.0, kFormulaTol);
}

TEST(DrydenScales, Blend1500ft) {
  // Halfway between the low-altitude values at 1000 ft (L = 1000 ft, σ = 0.1 W20 = 3 kt =
  // 5.06343 ft/s) and the high-altitude ones at 2000 ft (L = 1750 ft, σ = Figure 7 between
  // 9.6 at 1750 ft and 10.6 at 3750 ft: 9.725 ft/s).
  const double h = 1500.0 * kFoot_m;
  const Vec3 L = dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, h);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(L[i] / kFoot_m, 1375.0, 1e-6);
  const Vec3 s = dryden_intensities_mps(moderate(), h);
  const double expected_fps = 0.5 * (3.0 * kKnot_mps / kFoot_m + 9.725);  // 7.39421 ft/s
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s[i] / kFoot_m, expected_fps, 1e-6);
  EXPECT_DOUBLE_EQ(dryden_low_altitude_weight(h), 0.5);
}

TEST(DrydenScales, ContinuousAtTheRegimeEdges) {
  constexpr double kEdgeTol = 1e-6;  // relative change across ±1e-6 ft of an edge (slopes are O(1) per ft)
  for (double edge_ft : {1000.0, 2000.0}) {
    for (auto spec : {DrydenConfig::Spec::mil_f_8785c, DrydenConfig::Spec::mil_hdbk_1797}) {
      const Vec3 below = dryden_scale_lengths_m(spec, (edge_ft - 1e-6) * kFoot_m);
      const Vec3 above = dryden_scale_lengths_m(spec, (edge_ft + 1e-6) * kFoot_m);
      EXPECT_LT(((below - above).array() / below.array()).abs().maxCoeff(), kEdgeTol) << edge_ft;
    }
    const Vec3 below = dryden_intensities_mps(moderate(), (edge_ft - 1e-6) * kFoot_m);
    const Vec3 above = dryden_intensities_mps(moderate(), (edge_ft + 1e-6) * kFoot_m);
    EXPECT_LT(((below - above).array() / below.array()).abs().maxCoeff(), kEdgeTol) << edge_ft;
  }
}

TEST(DrydenScales, TableEdgesAndGroundClip) {
  using L = DrydenConfig::Level;
  // Figure 7 is held outside 500–80000 ft.
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::moderate, 100.0 * kFoot_m), 8.6 * kFoot_m);
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::severe, 80000.0 * kFoot_m), 5.1 * kFoot_m);
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::severe, 120000.0 * kFoot_m), 5.1 * kFoot_m);
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::moderate, 90000.0 * kFoot_m), 0.0);
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::light, 40000.0 * kFoot_m), 0.2 * kFoot_m);  // 0.4 → 0 over 35–45 kft
  EXPECT_DOUBLE_EQ(dryden_figure7_sigma_mps(L::off, 10000.0 * kFoot_m), 0.0);
  EXPECT_EQ(dryden_intensities_mps(moderate(), 90000.0 * kFoot_m), Vec3::Zero());
  // Below 10 ft (and below the ground) the low-altitude model is evaluated at 10 ft.
  const Vec3 L10 = dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, 10.0 * kFoot_m);
  EXPECT_NEAR(L10[2], 10.0 * kFoot_m, 1e-12);
  EXPECT_EQ(dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, 0.0), L10);
  EXPECT_EQ(dryden_scale_lengths_m(DrydenConfig::Spec::mil_f_8785c, -5.0), L10);
  EXPECT_EQ(dryden_intensities_mps(moderate(), -5.0), dryden_intensities_mps(moderate(), 10.0 * kFoot_m));
  // Level off is zero everywhere, overrides replace the spec's σ.
  EXPECT_EQ(dryden_intensities_mps(DrydenConfig{}, 500.0), Vec3::Zero());
  DrydenConfig c = moderate();
  c.sigma_override_mps = Vec3(1.0, 2.0, 3.0);
  EXPECT_EQ(dryden_intensities_mps(c, 100.0), Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(dryden_intensities_mps(c, 10000.0), Vec3(1.0, 2.0, 3.0));
}

TEST(DrydenScales, BothSpecsGiveTheSameFilters) {
  // 1797 halves L_v, L_w and its filters use 2L_v, 2L_w: the filters are identical.
  for (double h_ft : {0.0, 10.0, 300.0, 999.0, 1000.0, 1234.5, 1999.0, 2000.0, 10000.0, 60000.0}) {
    EXPECT_EQ(dryden_filter_lengths_m(DrydenConfig::Spec::mil_f_8785c, h_ft * kFoot_m),
              dryden_filter_lengths_m(DrydenConfig::Spec::mil_hdbk_1797, h_ft * kFoot_m))
        << h_ft;
  }
}

// ============================== generated series and helpers ==============================

/// One run's output: u, v, w stored (float is plenty for statistics), Σx² for all six.
struct Series {
  std::vector<float> u, v, w;
  std::array<double, 6> sum_sq{};  // u v w p q r
  long long n = 0;
  double var(int i) const { return sum_sq[static_cast<std::size_t>(i)] / static_cast<double>(n); }
};

Series generate(const DrydenConfig& cfg, double V_mps, double h_m, double dt_s, long long n, bool store,
                std::uint64_t run = 0) {
  DrydenTurbulence turb(cfg, dt_s, kSeed, run);
  Series s;
  s.n = n;
  if (store) {
    s.u.reserve(static_cast<std::size_t>(n));
    s.v.reserve(static_cast<std::size_t>(n));
    s.w.reserve(static_cast<std::size_t>(n));
  }
  for (long long k = 0; k < n; ++k) {
    const DrydenGust g = turb.step(V_mps, h_m);
    for (int i = 0; i < 3; ++i) {
      s.sum_sq[static_cast<std::size_t>(i)] += g.v_gust_t_mps[i] * g.v_gust_t_mps[i];
      s.sum_sq[static_cast<std::size_t>(i + 3)] += g.omega_gust_t_rps[i] * g.omega_gust_t_rps[i];
    }
    if (store) {
      s.u.push_back(static_cast<float>(g.v_gust_t_mps[0]));
      s.v.push_back(static_cast<float>(g.v_gust_t_mps[1]));
      s.w.push_back(static_cast<float>(g.v_gust_t_mps[2]));
    }
  }
  return s;
}

// The paper case, dt = 0.05 s, N = 2^21 (T = 104858 s ≈ 29500 τ_u), generated once.
constexpr double kPaperDt_s = 0.05;
constexpr long long kPaperN = 1LL << 21;
const Series& paper_series() {
  static const Series s = generate(moderate(), kPaperV_mps, kPaperH_m, kPaperDt_s, kPaperN, true);
  return s;
}

// Analytic correlation functions (MIL-F-8785C spectra, Fourier-transformed).
double rho_u(double dt_lag, double tau) { return std::exp(-std::abs(dt_lag) / tau); }
double rho_w(double dt_lag, double tau) {
  const double x = std::abs(dt_lag) / tau;
  return (1.0 - 0.5 * x) * std::exp(-x);
}

/// Relative standard error of the sample variance: √((2/N) Σ_m ρ(m dt)²).
template <class Rho>
double variance_rel_se(Rho rho, double dt, long long n, double tau) {
  const long long M = static_cast<long long>(60.0 * tau / dt) + 1;
  double sum = 0.0;
  for (long long m = -M; m <= M; ++m) sum += std::pow(rho(static_cast<double>(m) * dt), 2);
  return std::sqrt(2.0 * sum / static_cast<double>(n));
}

// One-sided spectra of MIL-F-8785C (Eq. 1–3 of the header, transcribed from DRYDEN.md), in
// temporal frequency ω [rad/s]: Φ(ω) = Φ(Ω = ω/V)/V.
double phi_u(double omega, double sigma, double L, double V) {
  const double Om = omega / V;
  return sigma * sigma * (2.0 * L / kPi) / (1.0 + std::pow(L * Om, 2)) / V;
}
double phi_vw(double omega, double sigma, double L, double V) {
  const double Om = omega / V;
  const double x = std::pow(L * Om, 2);
  return sigma * sigma * (L / kPi) * (1.0 + 3.0 * x) / std::pow(1.0 + x, 2) / V;
}

// ==================================== 2. variance ====================================

struct VarianceCase {
  const char* name;
  double V_mps, h_m, dt_s;
  long long n;
};

void check_variances(const VarianceCase& c, const Series& s) {
  const DrydenConfig cfg = moderate();
  const Vec3 sigma = dryden_intensities_mps(cfg, c.h_m);
  const Vec3 L = dryden_filter_lengths_m(cfg.spec, c.h_m);
  const double b = cfg.wingspan_m;
  const double V = c.V_mps;
  // Specified σ² of the rotary gusts: the spectra integrated numerically (independent of
  // the closed form in the model).
  boost::math::quadrature::exp_sinh<double> integrator;
  const double var_p = integrator.integrate([&](double om) {
    return sigma[2] * sigma[2] / (V * L[2]) * 0.8 * std::cbrt(kPi * L[2] / (4.0 * b)) /
           (1.0 + std::pow(4.0 * b * om / (kPi * V), 2));
  });
  const double var_q = integrator.integrate([&](double om) {
    return std::pow(om / V, 2) / (1.0 + std::pow(4.0 * b * om / (kPi * V), 2)) * phi_vw(om, sigma[2], L[2], V);
  });
  const double var_r = integrator.integrate([&](double om) {
    return std::pow(om / V, 2) / (1.0 + std::pow(3.0 * b * om / (kPi * V), 2)) * phi_vw(om, sigma[1], L[1], V);
  });
  const std::array<double, 6> specified = {sigma[0] * sigma[0], sigma[1] * sigma[1], sigma[2] * sigma[2],
                                           var_p, var_q, var_r};
  const std::array<double, 3> taus = {L[0] / V, L[1] / V, L[2] / V};
  const char* names[6] = {"u", "v", "w", "p", "q", "r"};
  for (int i = 0; i < 6; ++i) {
    const double ratio = s.var(i) / specified[static_cast<std::size_t>(i)];
    double se = std::numeric_limits<double>::quiet_NaN();
    if (i == 0) se = variance_rel_se([&](double t) { return rho_u(t, taus[0]); }, c.dt_s, c.n, taus[0]);
    if (i == 1 || i == 2) {
      const double tau = taus[static_cast<std::size_t>(i)];
      se = variance_rel_se([&](double t) { return rho_w(t, tau); }, c.dt_s, c.n, tau);
    }
    std::printf("[%s] %s: sample var / specified = %.4f (specified σ = %.4g), rel. SE %.4f\n", c.name, names[i],
                ratio, std::sqrt(specified[static_cast<std::size_t>(i)]), se);
    EXPECT_LT(std::abs(ratio - 1.0), kIssueVarianceBound) << c.name << " " << names[i];
    if (i < 3) {
      EXPECT_LT(std::abs(ratio - 1.0), kSigmas * se) << c.name << " " << names[i];
    }
  }
}

TEST(DrydenVariance, PaperCaseLongRun) {
  // 29500 τ_u: rel. SE of s²_u = √(2τ/T) = 0.8 %, so 4.5 SE = 3.7 % is tighter than the
  // issue's 10 %. dt = 0.05 s is comparable to τ_q = 4b/(πV) = 0.078 s: the exact
  // discretisation keeps the rotary variances right even there.
  check_variances({"paper 10 kft", kPaperV_mps, kPaperH_m, kPaperDt_s, kPaperN}, paper_series());
}

TEST(DrydenVariance, LowAltitude500ft) {
  // L_u = 288 m, L_w = 152 m at V = 70 m/s: τ_u = 4.1 s, τ_w = 2.2 s; T = 2^20 · 0.02 s ≈ 5100 τ_u.
  const VarianceCase c{"500 ft", 70.0, 500.0 * kFoot_m, 0.02, 1LL << 20};
  check_variances(c, generate(moderate(), c.V_mps, c.h_m, c.dt_s, c.n, false));
}

TEST(DrydenVariance, CoarseStepIsStillExact) {
  // dt = 2 s: 0.56 τ_u, 26 τ_q. An Euler/"Milspec" recursion is badly off here; the exact
  // discretisation is not (its samples are the continuous process at the sample instants).
  const VarianceCase c{"dt 2 s", kPaperV_mps, kPaperH_m, 2.0, 1LL << 18};
  check_variances(c, generate(moderate(), c.V_mps, c.h_m, c.dt_s, c.n, false));
}

// ======================================= 3. PSD =======================================

void fft_inplace(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * kPi / static_cast<double>(len);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> x = a[i + k];
        const std::complex<double> y = a[i + k + len / 2] * w;
        a[i + k] = x + y;
        a[i + k + len / 2] = x - y;
        w *= wl;
      }
    }
  }
}

/// Welch estimate of the one-sided PSD per rad/s at ω_k = 2πk/(N_seg dt), k = 0..N_seg/2:
/// Φ̂_k = dt/(π Σw²) · mean over segments |Σ w_n x_n e^{−2πikn/N_seg}|², periodic Hann
/// window, 50 % overlap, no detrending (the process mean is zero). Returns the segment count.
int welch(const std::vector<float>& x, std::size_t nseg, double dt, std::vector<double>& psd) {
  std::vector<double> win(nseg);
  double sum_w2 = 0.0;
  for (std::size_t n = 0; n < nseg; ++n) {
    win[n] = 0.5 * (1.0 - std::cos(2.0 * kPi * static_cast<double>(n) / static_cast<double>(nseg)));
    sum_w2 += win[n] * win[n];
  }
  psd.assign(nseg / 2 + 1, 0.0);
  std::vector<std::complex<double>> buf(nseg);
  int segments = 0;
  for (std::size_t start = 0; start + nseg <= x.size(); start += nseg / 2) {
    for (std::size_t n = 0; n < nseg; ++n) buf[n] = win[n] * static_cast<double>(x[start + n]);
    fft_inplace(buf);
    for (std::size_t k = 0; k <= nseg / 2; ++k) psd[k] += std::norm(buf[k]);
    ++segments;
  }
  for (double& p : psd) p *= dt / (kPi * sum_w2 * segments);
  return segments;
}

TEST(DrydenPsd, WelchMatchesFormingFilterSpectra) {
  const Series& s = paper_series();
  const DrydenConfig cfg = moderate();
  const Vec3 sigma = dryden_intensities_mps(cfg, kPaperH_m);
  const Vec3 L = dryden_filter_lengths_m(cfg.spec, kPaperH_m);
  const double V = kPaperV_mps;
  const double dt = kPaperDt_s;
  const std::size_t nseg = 16384;  // 819 s ≈ 230 τ; Δω = 0.0077 rad/s, the corner V/L = 0.28 rad/s is bin 37
  const double d_omega = 2.0 * kPi / (static_cast<double>(nseg) * dt);
  const double omega_s = 2.0 * kPi / dt;
  // Hann-window correlations (white-noise values, locally flat spectrum): between the powers
  // of bins 1 and 2 apart, and between the periodograms of segments overlapping by 50 %.
  constexpr double kBin1 = 4.0 / 9.0, kBin2 = 1.0 / 36.0, kOverlap = 1.0 / 9.0;
  constexpr double kBandAlpha = 1e-4;  // two-sided χ² probability per band
  // The Hann window smooths the spectrum over ~1/3 bin² (variance): relative bias ≈ 1/k² on
  // a ω^−2 slope at bin k; every band starts above bin 10, so < 1 %, allowed on top of the
  // χ² band.
  constexpr double kHannBias = 0.01;
  const std::vector<double> centres = {0.1, 0.3, 1.0, 3.0, 10.0};  // [rad/s]; Nyquist/4 = 15.7 rad/s
  const char* names[3] = {"u", "v", "w"};
  const std::vector<float>* series[3] = {&s.u, &s.v, &s.w};
  for (int c = 0; c < 3; ++c) {
    std::vector<double> psd;
    const int K = welch(*series[c], nseg, dt, psd);
    const double nu_bin = 2.0 * K / (1.0 + 2.0 * (K - 1.0) / K * kOverlap);
    double worst = 0.0;
    for (double centre : centres) {
      const double lo = centre / 1.25, hi = centre * 1.25;
      double sum_ratio = 0.0;
      int B = 0;
      for (std::size_t k = 1; k < psd.size(); ++k) {
        const double om = static_cast<double>(k) * d_omega;
        if (om < lo || om > hi) continue;
        // The sampled sequence's spectrum: the continuous one folded at Nyquist.
        double expected = 0.0;
        for (int m = -400; m <= 400; ++m) {
          const double f = std::abs(om + m * omega_s);
          expected += (c == 0) ? phi_u(f, sigma[0], L[0], V) : phi_vw(f, sigma[c], L[c], V);
        }
        sum_ratio += psd[k] / expected;
        ++B;
      }
      ASSERT_GE(B, 3);
      ASSERT_GE(lo / d_omega, 10.0);
      const double ratio = sum_ratio / B;
      const double var_units = B + 2.0 * (B - 1) * kBin1 + 2.0 * std::max(B - 2, 0) * kBin2;
      const double nu = nu_bin * B * B / var_units;
      const boost::math::chi_squared chi(nu);
      const double r_lo = boost::math::quantile(chi, kBandAlpha / 2) / nu * (1.0 - kHannBias);
      const double r_hi = boost::math::quantile(chi, 1.0 - kBandAlpha / 2) / nu * (1.0 + kHannBias);
      std::printf("PSD %s: band %.2f rad/s (%d bins, K = %d): Welch / Φ = %.4f, allowed [%.4f, %.4f]\n",
                  names[c], centre, B, K, ratio, r_lo, r_hi);
      EXPECT_GT(ratio, r_lo) << names[c] << " " << centre;
      EXPECT_LT(ratio, r_hi) << names[c] << " " << centre;
      worst = std::max(worst, std::abs(ratio - 1.0));
    }
    std::printf("PSD %s: max |band ratio − 1| = %.4f\n", names[c], worst);
  }
}

// ================================== 4. autocorrelation ==================================

/// Bartlett's approximation to the standard deviation of the sample autocorrelation at lag k.
template <class Rho>
double bartlett_sd(Rho rho, long long k, long long n, long long M) {
  double sum = 0.0;
  const double rk = rho(k);
  for (long long m = -M; m <= M; ++m) {
    const double rm = rho(m);
    sum += rm * rm + rho(m + k) * rho(m - k) - 4.0 * rk * rm * rho(m - k) + 2.0 * rk * rk * rm * rm;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

double sample_acf(const std::vector<float>& x, long long k) {
  double num = 0.0, den = 0.0;
  const long long n = static_cast<long long>(x.size());
  for (long long i = 0; i < n; ++i) den += static_cast<double>(x[i]) * x[i];
  for (long long i = 0; i + k < n; ++i) num += static_cast<double>(x[i]) * x[i + k];
  return (num / static_cast<double>(n - k)) / (den / static_cast<double>(n));
}

TEST(DrydenAutocorrelation, MatchesTheSpecifiedCorrelationFunctions) {
  const Series& s = paper_series();
  const Vec3 L = dryden_filter_lengths_m(DrydenConfig::Spec::mil_f_8785c, kPaperH_m);
  const double tau = L[0] / kPaperV_mps;  // the same for u, v, w at 10,000 ft
  const long long M = static_cast<long long>(40.0 * tau / kPaperDt_s);
  const char* names[3] = {"u", "v", "w"};
  const std::vector<float>* series[3] = {&s.u, &s.v, &s.w};
  for (int c = 0; c < 3; ++c) {
    double worst = 0.0;
    for (double lag_tau : {0.25, 0.5, 1.0, 2.0, 3.0}) {
      const long long k = std::llround(lag_tau * tau / kPaperDt_s);
      const auto rho = [&](long long m) {
        const double t = static_cast<double>(m) * kPaperDt_s;
        return c == 0 ? rho_u(t, tau) : rho_w(t, tau);
      };
      const double r = sample_acf(*series[c], k);
      const double sd = bartlett_sd(rho, k, kPaperN, M);
      std::printf("ACF %s at %.2f τ: sample %.4f, analytic %.4f, error %+.4f (Bartlett sd %.4f)\n", names[c],
                  lag_tau, r, rho(k), r - rho(k), sd);
      EXPECT_LT(std::abs(r - rho(k)), kSigmas * sd) << names[c] << " lag " << lag_tau << " τ";
      worst = std::max(worst, std::abs(r - rho(k)));
    }
    std::printf("ACF %s: max |error| = %.4f\n", names[c], worst);
  }
}

// ============================ 5. reproducibility, off, validation ============================

std::vector<DrydenGust> climb(const DrydenConfig& cfg, std::uint64_t run, std::uint32_t instance, int n,
                              std::uint64_t* words = nullptr) {
  DrydenTurbulence t(cfg, 0.01, kSeed, run, instance);
  std::vector<DrydenGust> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    // Through all three regimes, V changing every step.
    const double h = 10.0 + 4000.0 * k / n;
    const double V = 80.0 + 100.0 * k / n;
    out.push_back(t.step(V, h));
  }
  if (words) *words = t.stream().words_drawn();
  return out;
}

bool identical(const std::vector<DrydenGust>& a, const std::vector<DrydenGust>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].v_gust_t_mps != b[i].v_gust_t_mps || a[i].omega_gust_t_rps != b[i].omega_gust_t_rps) return false;
  }
  return true;
}

TEST(DrydenReproducibility, SameKeySameSequenceOtherKeysDiffer) {
  const auto a = climb(moderate(), 3, 0, 5000);
  EXPECT_TRUE(identical(a, climb(moderate(), 3, 0, 5000)));
  EXPECT_FALSE(identical(a, climb(moderate(), 4, 0, 5000)));  // another run
  EXPECT_FALSE(identical(a, climb(moderate(), 3, 1, 5000)));  // another instance
  DrydenConfig c1797 = moderate();
  c1797.spec = DrydenConfig::Spec::mil_hdbk_1797;
  EXPECT_TRUE(identical(a, climb(c1797, 3, 0, 5000)));  // same filters (file notes of dryden.hpp)
}

TEST(DrydenReproducibility, OffIsExactlyZeroAndDrawsTheSameNumbers) {
  std::uint64_t words_off = 0, words_severe = 0, words_override = 0;
  const auto off = climb(DrydenConfig{}, 3, 0, 5000, &words_off);
  for (const DrydenGust& g : off) {
    ASSERT_EQ(g.v_gust_t_mps, Vec3::Zero());
    ASSERT_EQ(g.omega_gust_t_rps, Vec3::Zero());
  }
  DrydenConfig severe = moderate();
  severe.level = DrydenConfig::Level::severe;
  climb(severe, 3, 0, 5000, &words_severe);
  DrydenConfig over = moderate();
  over.sigma_override_mps = Vec3(1.0, 0.0, 2.0);
  over.retune_relative_tolerance = 0.0;
  climb(over, 3, 0, 5000, &words_override);
  EXPECT_EQ(words_off, words_severe);
  EXPECT_EQ(words_off, words_override);
  // Exactly kNormalsPerStep normals per step: the same words as drawing them directly.
  RandomStream ref(StreamKey{kSeed, 3, StreamSource::wind, 0});
  for (int i = 0; i < 5000 * DrydenTurbulence::kNormalsPerStep; ++i) ref.normal();
  EXPECT_EQ(words_off, ref.words_drawn());
}

TEST(DrydenValidation, RejectsBadValuesNamingTheField) {
  const auto field_of = [](DrydenConfig c) {
    return test::expect_config_error([&] { c.validate(); }).field();
  };
  DrydenConfig c = moderate();
  c.wingspan_m = -1.0;
  EXPECT_EQ(field_of(c), "dryden.wingspan_m");
  c.wingspan_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(field_of(c), "dryden.wingspan_m");
  c = moderate();
  c.sigma_override_mps = Vec3(1.0, -0.5, 1.0);
  EXPECT_EQ(field_of(c), "dryden.sigma_override_mps[1]");
  c.sigma_override_mps = Vec3(1.0, 1.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(field_of(c), "dryden.sigma_override_mps[2]");
  c = moderate();
  c.wind_20ft_override_mps = -3.0;
  EXPECT_EQ(field_of(c), "dryden.wind_20ft_override_mps");
  c = moderate();
  c.retune_relative_tolerance = 0.5;
  EXPECT_EQ(field_of(c), "dryden.retune_relative_tolerance");
  c = moderate();
  c.min_airspeed_mps = 0.0;
  EXPECT_EQ(field_of(c), "dryden.min_airspeed_mps");
  c = moderate();
  c.level = static_cast<DrydenConfig::Level>(7);
  EXPECT_EQ(field_of(c), "dryden.level");
  EXPECT_NO_THROW(moderate().validate());
  EXPECT_EQ(test::expect_config_error([] { DrydenTurbulence(moderate(), 0.0, 1, 0); }).field(), "dryden.dt_s");
  c = moderate();
  c.wingspan_m = 0.0;
  EXPECT_EQ(test::expect_config_error([&] { DrydenTurbulence(c, 0.01, 1, 0); }).field(), "dryden.wingspan_m");
  DrydenTurbulence t(moderate(), 0.01, 1, 0);
  EXPECT_EQ(test::expect_config_error([&] { t.step(std::numeric_limits<double>::quiet_NaN(), 100.0); }).field(),
            "dryden.step.airspeed_mps");
  EXPECT_EQ(test::expect_config_error([&] { t.step(100.0, std::numeric_limits<double>::infinity()); }).field(),
            "dryden.step.h_agl_m");
}

// ============================ varying parameters, frames ============================

TEST(DrydenVaryingParameters, VarianceIsExactRightAfterAChange) {
  // GIVEN 20000 independent runs at 10,000 ft and 100 m/s for 30 steps
  // WHEN V jumps to 220 m/s and h to 300 m (low altitude: other L, σ, τ) at step 31
  // THEN the ensemble variance of u, v, w at that very step is σ(300 m)² (the normalised
  // states' covariance does not depend on τ; σ is applied at the output).
  constexpr int kRuns = 20000;
  const double se = std::sqrt(2.0 / kRuns);  // independent samples: rel. SE of s² = √(2/N) = 1 %
  const Vec3 sigma2 = dryden_intensities_mps(moderate(), 300.0).array().square();
  Vec3 sum_sq = Vec3::Zero();
  for (int r = 0; r < kRuns; ++r) {
    DrydenTurbulence t(moderate(), 0.01, kSeed, static_cast<std::uint64_t>(r));
    for (int k = 0; k < 30; ++k) t.step(100.0, kPaperH_m);
    const DrydenGust g = t.step(220.0, 300.0);
    sum_sq += g.v_gust_t_mps.array().square().matrix();
  }
  for (int i = 0; i < 3; ++i) {
    const double ratio = sum_sq[i] / kRuns / sigma2[i];
    std::printf("after the change: var/σ² [%d] = %.4f (rel. SE %.4f)\n", i, ratio, se);
    EXPECT_LT(std::abs(ratio - 1.0), kSigmas * se) << i;
  }
}

TEST(DrydenVaryingParameters, RetunesOnlyBeyondTheTolerance) {
  // Default tolerance 1e-3 on every time constant (τ ∝ 1/V at high altitude).
  DrydenTurbulence t(moderate(), 0.01, kSeed, 0);
  t.step(150.0, kPaperH_m);
  EXPECT_EQ(t.retune_count(), 1u);
  t.step(150.1, kPaperH_m);  // τ changes by 0.067 %: coefficients kept
  EXPECT_EQ(t.retune_count(), 1u);
  t.step(150.2, kPaperH_m);  // 0.133 % from the τ in use: recomputed
  EXPECT_EQ(t.retune_count(), 2u);
  t.step(150.2, 9000.0);     // another altitude above 2000 ft: same L, no retune (σ applied at the output)
  EXPECT_EQ(t.retune_count(), 2u);
}

TEST(DrydenFrames, LowAltitudeGustsRotateFromMeanWindAxes) {
  constexpr double kRotTol = 1e-12;  // rounding of sin/cos
  // Mean wind blowing toward the east, aircraft level heading north (C_n_b = I): a gust
  // along the wind (u_g) is along body y (right wing); v_g (right of the wind: south) is −x.
  const Vec3 ux = gust_to_body(Vec3(1, 0, 0), 1.0, Mat3::Identity(), kPi / 2);
  EXPECT_LT((ux - Vec3(0, 1, 0)).norm(), kRotTol);
  const Vec3 vy = gust_to_body(Vec3(0, 1, 0), 1.0, Mat3::Identity(), kPi / 2);
  EXPECT_LT((vy - Vec3(-1, 0, 0)).norm(), kRotTol);
  // Above 2000 ft (weight 0) the components are already body axes.
  EXPECT_EQ(gust_to_body(Vec3(1, 2, 3), 0.0, Mat3::Identity(), kPi / 2), Vec3(1, 2, 3));
  // Halfway: the mean of the two.
  const Vec3 half = gust_to_body(Vec3(1, 0, 0), 0.5, Mat3::Identity(), kPi / 2);
  EXPECT_LT((half - Vec3(0.5, 0.5, 0)).norm(), kRotTol);
}

// ================================= 6. no allocation per step =================================

TEST(DrydenAllocation, NoAllocationPerStepEvenWhenRetuningEveryStep) {
  DrydenConfig c = moderate();
  c.retune_relative_tolerance = 0.0;  // recompute the coefficients at every step
  DrydenTurbulence t(c, 0.01, kSeed, 0);
  t.step(100.0, 100.0);
  const long long before = navmc::test::allocations();
  double acc = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const DrydenGust g = t.step(100.0 + 0.01 * k, 100.0 + 0.5 * k);
    acc += g.v_gust_t_mps[0] + g.omega_gust_t_rps[1];
  }
  EXPECT_EQ(navmc::test::allocations() - before, 0);
  EXPECT_GE(t.retune_count(), 10000u);
  EXPECT_TRUE(std::isfinite(acc));
}

}  // namespace
}  // namespace navmc::aircraft
