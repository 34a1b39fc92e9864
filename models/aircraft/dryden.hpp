#pragma once
/// @file dryden.hpp
/// Dryden continuous random turbulence (MIL-F-8785C §3.7.2; MIL-HDBK-1797 / 1797B): scale
/// lengths and intensities against altitude and severity, and a sampled gust generator with
/// the linear velocity gusts u_g, v_g, w_g and the rotary gusts p_g, q_g, r_g.
///
/// References
///  - MIL-F-8785C, *Flying Qualities of Piloted Airplanes*, 5 Nov 1980, §3.7.2 (continuous
///    random turbulence), §3.7.2.1 (scale lengths), §3.7.2.2 (intensities), Figure 7
///    (medium/high-altitude σ against altitude and probability of exceedance).
///  - MIL-HDBK-1797 (1997) and 1797B (2012): the same turbulence, with L_v and L_w defined
///    as half of 8785C's (the forming filters carry 2L_v, 2L_w instead).
///  - MathWorks Aerospace Blockset, "Dryden Wind Turbulence Model (Continuous)": the forming
///    filters and the 1000–2000 ft interpolation.
///  - J. Yeager, *Implementation and Testing of Turbulence Models for the F18-HARV
///    Simulation*, NASA CR-1998-206937; JSBSim FGWinds.cpp (Figure 7 as a table).
///  - C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23
///    (1978); for the exact discrete process noise, the Lyapunov identity below.
///  - ../shared/data/wind/DRYDEN.md: the facts collected for this project.
///
/// ## Spectra and forming filters (MIL-F-8785C form)
/// Frozen field: temporal frequency ω = V Ω, V = true airspeed. One-sided spectra with
/// ∫₀^∞ Φ(ω) dω = σ² (Φ(ω) = Φ(Ω)/V):
///
///     (Eq. 1) Φ_u(ω) = σ_u² (2L_u/(πV)) / (1 + (L_u ω/V)²)
///     (Eq. 2) Φ_v(ω) = σ_v² (L_v/(πV)) (1 + 3(L_v ω/V)²) / (1 + (L_v ω/V)²)²   (w: L_w, σ_w)
///     (Eq. 3) Φ_p(ω) = σ_w²/(V L_w) · 0.8 (π L_w/(4b))^(1/3) / (1 + (4bω/(πV))²)
///
/// produced by the forming filters, τ = L/V, b = wing span:
///
///     (Eq. 4) H_u(s) = σ_u √(2τ_u/π) / (1 + τ_u s)
///     (Eq. 5) H_v(s) = σ_v √(τ_v/π) (1 + √3 τ_v s) / (1 + τ_v s)²           (w alike)
///     (Eq. 6) H_p(s) = σ_w √(0.8/V) (π/(4b))^(1/6) L_w^(−1/3) / (1 + τ_p s),  τ_p = 4b/(πV)
///     (Eq. 7) H_q(s) = +(s/V) / (1 + τ_q s) · H_w(s),                         τ_q = 4b/(πV)
///     (Eq. 8) H_r(s) = −(s/V) / (1 + τ_r s) · H_v(s),                         τ_r = 3b/(πV)
///
/// **Sign variant (Eq. 7–8):** q_g ≈ +∂w_g/∂x and r_g ≈ −∂v_g/∂x (with the frozen field,
/// ∂/∂x = (1/V) d/dt), the gust-gradient reading of MIL-F-8785C's ± / ∓ pair. The
/// specifications also list the opposite signs; a caller wanting them negates q_g or r_g.
/// The rotary gusts are the equivalent angular velocities of the air; how they enter the
/// aerodynamic rates (p − p_g, ...) is the airframe model's business.
///
/// **Noise convention.** The filters of Eq. 4–8 give the stated σ when driven by white noise
/// of unit *one-sided* PSD per rad/s, i.e. intensity π (E[n(t)n(t')] = π δ(t − t')); as a
/// sampled sequence that is variance π/dt per sample. Internally each filter is realised
/// with the σ (and √(1/π)) factored out: a *normalised* state-space model driven by
/// unit-intensity white noise whose output has unit stationary variance, multiplied by the
/// current σ at the output. The two are the same process.
///
/// ## Exact discretisation
/// Every component is a linear time-invariant system ẋ = A x + B n (for the current V, h),
/// sampled every dt with the exact transition and the exact discrete process noise:
///
///     (Eq. 9)  x_{k+1} = Φ x_k + F ν_k,   Φ = e^{A dt},   F Fᵀ = Q_d,   ν_k ~ N(0, I)
///     (Eq. 10) Q_d = ∫₀^dt e^{Aσ} B Bᵀ e^{Aᵀσ} dσ = P∞ − Φ P∞ Φᵀ,   A P∞ + P∞ Aᵀ + B Bᵀ = 0
///
/// so the samples have exactly the joint distribution of the continuous process at the
/// sample instants: the stationary variance is exactly σ², the autocorrelation at lag k dt is
/// exactly the continuous one, and the spectrum of the samples is the continuous Φ(ω) folded
/// at the Nyquist frequency (aliasing is a property of sampling, not an approximation of the
/// recursion). This holds for any dt, even dt > τ_q. The components:
///  - u (1 state): unit Gauss–Markov, x_{k+1} = e^{−dt/τ_u} x_k + √(1 − e^{−2dt/τ_u}) ν.
///  - v with r (3 states, ξ = [x1, x2, z]): x1 is a unit Gauss–Markov of time constant τ_v,
///    x2 is x1 through 1/(1 + τ_v s); since (1 + √3 τ s)/(1 + τ s)² = √3/(1 + τ s) +
///    (1 − √3)/(1 + τ s)², ṽ = (√3 x1 + (1 − √3) x2)/√2 has unit variance and the spectrum
///    of Eq. 2 (P∞ of (x1, x2) is [[1, ½], [½, ½]] whatever τ_v). z is ṽ through
///    1/(1 + τ_r s), and s/(1 + τ_r s) = (1 − 1/(1 + τ_r s))/τ_r gives Eq. 8 as
///    r_g = −σ_v (π/(3b)) (ṽ − z)  (V τ_r = 3b/π).
///  - w with q (3 states): the same with τ_w and τ_q; q_g = +σ_w (π/(4b)) (w̃ − z).
///  - p (1 state): unit Gauss–Markov of τ_p, p_g = σ_p p̃ with the variance of Eq. 3,
///    σ_p² = σ_w² · 0.8 π² (π/(4b))^(1/3) / (8 b L_w^(2/3))  (independent of V).
/// Φ of each 3-state block is computed by scaling and squaring a Taylor series (fixed size,
/// no allocation), P∞ by back substitution (A is lower triangular), Q_d by Eq. 10 and F by
/// an LDLᵀ factorisation that drops pivots below 1e-13 of the largest (the near-singular
/// directions of a chain sampled at dt ≪ τ carry ~(dt/τ)^5 of the variance).
///
/// **Varying V and h.** σ is applied at the output, so a change of σ (altitude) takes effect
/// exactly at that step. The normalised states of u, v, w (x1, x2) have a stationary
/// covariance that does not depend on τ, so after a change of τ their marginal variance is
/// still exactly σ², only the correlation changes; z (rotary post-filter) relaxes to its new
/// stationary law within a few τ_q. Coefficients are recomputed when any time constant has
/// moved by more than DrydenConfig::retune_relative_tolerance from the value they were
/// computed for (default 1e-3: a 0.1 % error in a correlation time; 0 = whenever it changes).
/// Measured (Release, this project's machine): a step ≈ 150 ns (of which the 8 normals ≈ 50 ns),
/// a step with a retune ≈ 0.9 µs.
///
/// ## Scale lengths and intensities (h in ft inside the formulas, converted once)
///  - low altitude, h < 1000 ft AGL (h clipped below at 10 ft, as JSBSim does; the spec does
///    not define turbulence at the ground): L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2,
///    σ_w = 0.1 W20, σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4, W20 (wind at 20 ft) = 15, 30,
///    45 kt for light, moderate, severe. 1797: L_u = 2L_v = h/(...)^1.2, 2L_w = h.
///  - medium/high altitude, h > 2000 ft: L_u = L_v = L_w = 1750 ft (1797: L_u = 2L_v = 2L_w
///    = 1750 ft); σ_u = σ_v = σ_w from Figure 7 at probability of exceedance 1e-2 (light),
///    1e-3 (moderate), 1e-5 (severe), linear in altitude between the table's columns and held
///    at the first/last column outside them.
///  - 1000–2000 ft: L and σ linear in h between the low-altitude values at 1000 ft and the
///    high-altitude values at 2000 ft.
/// With 1797's halved L_v, L_w appearing as 2L_v, 2L_w in its filters, both specifications
/// produce the same filters and therefore the same gusts; the choice only changes the scale
/// lengths reported by dryden_scale_lengths_m().
///
/// ## Frames (the turbulence frame t)
///  - h ≥ 2000 ft: t = body axes as MIL-F-8785C defines them for this model (u_g along the
///    aircraft x axis ≈ along the airspeed, w_g along z, down).
///  - h ≤ 1000 ft: t = mean-wind axes: x_t horizontal along the direction the mean wind blows
///    toward, z_t down, y_t = z_t × x_t (to the right of the wind). gust_to_body() rotates.
///  - between: DrydenGust::low_altitude_weight (1 → 0) says how much of the output is in
///    mean-wind axes; gust_to_body() blends the rotated and unrotated vectors with it, the
///    MathWorks interpolation between its two frames.
///
/// ## Random numbers
/// Each step() draws exactly kNormalsPerStep = 8 normals from the StreamSource::wind stream,
/// in the order u, v-block (3), w-block (3), p, whatever the configuration (level off still
/// draws them, and returns exact zeros). The first step() returns a draw from the stationary
/// law; each later one advances dt. No allocation after construction.

#include <array>
#include <cstdint>
#include <optional>

#include "core/random.hpp"
#include "core/types.hpp"
#include "core/units.hpp"

namespace navmc::aircraft {

using units::kFoot_m;    ///< [m] international foot (core/units.hpp)
using units::kKnot_mps;  ///< [m/s] knot (core/units.hpp)

struct DrydenConfig {
  /// Severity: the probability of exceedance of Figure 7 (1e-2, 1e-3, 1e-5) and W20 (15, 30,
  /// 45 kt) of MIL-F-8785C §3.7.2.2; off gives zero turbulence.
  enum class Level { off, light, moderate, severe };
  /// Which document's scale-length definitions (the gusts are the same, see the file notes).
  enum class Spec { mil_f_8785c, mil_hdbk_1797 };

  Level level = Level::off;
  Spec spec = Spec::mil_f_8785c;
  double wingspan_m = 30.0 * kFoot_m;  ///< [m] b of Eq. 3, 6–8 (F-16: 30 ft = 9.144 m)
  /// [m/s] (σ_u, σ_v, σ_w) at every altitude instead of the spec's (scale lengths stay the
  /// spec's). Ignored when level is off.
  std::optional<Vec3> sigma_override_mps;
  /// [m/s] W20, the mean wind at 20 ft, for the low-altitude intensities instead of the
  /// level's 15/30/45 kt (e.g. the campaign's own surface wind). Ignored when level is off.
  std::optional<double> wind_20ft_override_mps;
  /// [-] relative change of any filter time constant that triggers a recomputation of the
  /// discrete coefficients (0 = on every change). In [0, 0.1].
  double retune_relative_tolerance = 1e-3;
  /// [m/s] airspeeds below this are raised to it (the frozen-field model breaks down as V → 0
  /// and every τ = L/V diverges).
  double min_airspeed_mps = 1.0;

  /// Throws ConfigError naming the field (`dryden.wingspan_m`, ...), its value and the rule.
  void validate() const;
};

/// (L_u, L_v, L_w) [m] at height h_m [m] above ground, as `spec` defines them.
Vec3 dryden_scale_lengths_m(DrydenConfig::Spec spec, double h_m);
/// The lengths that enter the MIL-F-8785C forms of Eq. 1–8 (1797: (L_u, 2L_v, 2L_w)); the
/// same for both specifications.
Vec3 dryden_filter_lengths_m(DrydenConfig::Spec spec, double h_m);
/// (σ_u, σ_v, σ_w) [m/s] at h_m [m] for the configuration (level, overrides).
Vec3 dryden_intensities_mps(const DrydenConfig& config, double h_m);
/// Figure 7 of MIL-F-8785C: σ [m/s] at altitude h_m [m] for the level's probability of
/// exceedance (0 for off), linear between the table's altitudes, held outside them.
double dryden_figure7_sigma_mps(DrydenConfig::Level level, double h_m);
/// [-] 1 at or below 1000 ft, 0 at or above 2000 ft, linear between.
double dryden_low_altitude_weight(double h_m);
/// [rad/s] σ_p of Eq. 3 for σ_w [m/s], filter length L_w [m] and wing span b [m].
double dryden_sigma_p_rps(double sigma_w_mps, double L_w_m, double wingspan_m);

/// One sample of the gust field at the aircraft.
struct DrydenGust {
  Vec3 v_gust_t_mps = Vec3::Zero();      ///< [m/s] (u_g, v_g, w_g) in the turbulence frame t
  Vec3 omega_gust_t_rps = Vec3::Zero();  ///< [rad/s] (p_g, q_g, r_g) in the turbulence frame t
  double low_altitude_weight = 0.0;      ///< [-] share of the output in mean-wind axes (1 low, 0 high)
};

/// Rotation mean-wind axes → NED for a mean wind blowing toward azimuth
/// `wind_toward_azimuth_rad` (from north, clockwise; a wind "from the west" blows toward 90°).
Mat3 C_wind_n(double wind_toward_azimuth_rad);
/// Turbulence-frame vector → body axes: weight·C_n_b C_wind_n(azimuth) x_t + (1 − weight) x_t,
/// weight = DrydenGust::low_altitude_weight (with no mean wind, pass the aircraft heading).
Vec3 gust_to_body(const Vec3& x_t, double low_altitude_weight, const Mat3& C_n_b, double wind_toward_azimuth_rad);

class DrydenTurbulence {
 public:
  static constexpr int kNormalsPerStep = 8;

  /// Validates `config` and dt_s (finite, > 0; field `dryden.dt_s`). The stream is
  /// (seed, run, StreamSource::wind, instance).
  DrydenTurbulence(const DrydenConfig& config, double dt_s, std::uint64_t seed, std::uint64_t run,
                   std::uint32_t instance = 0);

  /// The gust at this step for true airspeed V [m/s] (raised to min_airspeed_mps) and height
  /// above ground h [m]. Throws ConfigError if either is not finite.
  DrydenGust step(double airspeed_mps, double h_agl_m);

  /// Forget the state: the next step() draws from the stationary law again.
  void restart() { started_ = false; }

  const DrydenConfig& config() const { return config_; }
  double dt_s() const { return dt_s_; }
  /// Number of coefficient recomputations so far (for tests and profiling).
  std::uint64_t retune_count() const { return retunes_; }
  const RandomStream& stream() const { return stream_; }
  /// The vertical gust's normalised forming-filter states (x1, x2) after the last step()
  /// (w̃ = (√3 x1 + (1 − √3) x2)/√2, w_g = σ_w w̃ in the turbulence frame): the truth of a
  /// filter that models the gust with the same two states (nav::RadarNavigatorConfig::bending).
  std::array<double, 2> w_state() const { return {w_.x[0], w_.x[1]}; }

 private:
  /// A second-order forming filter (x1, x2) followed by its rotary post-filter z.
  struct Block {
    Mat3 Phi = Mat3::Identity();   ///< e^{A dt}
    Mat3 F = Mat3::Zero();         ///< factor of Q_d
    Mat3 F0 = Mat3::Zero();        ///< factor of P∞ (stationary start)
    Vec3 x = Vec3::Zero();         ///< [x1, x2, z], normalised
    double tau_s = -1.0;           ///< [s] τ of the coefficients in use (−1: none yet)
    double tau_rot_s = -1.0;       ///< [s] τ_q or τ_r of the coefficients in use
    void tune(double tau, double tau_rot, double dt);
    double y() const;              ///< normalised v or w (unit variance)
  };
  struct Scalar {
    double phi = 0.0, drive = 1.0, tau_s = -1.0, x = 0.0;
    void tune(double tau, double dt);
  };
  bool needs(double current, double wanted) const;

  DrydenConfig config_;
  double dt_s_;
  RandomStream stream_;
  Scalar u_, p_;
  Block v_, w_;
  bool started_ = false;
  std::uint64_t retunes_ = 0;
};

}  // namespace navmc::aircraft
