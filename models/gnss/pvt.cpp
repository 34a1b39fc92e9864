#include "gnss/pvt.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "gnss/ranging.hpp"

namespace navmc::gnss {
namespace {

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

/// A 4×4 normal matrix is usable when its LDLᵀ pivots are positive and their ratio is not
/// hopeless (a cheap conditioning test; the satellites would have to be nearly coplanar).
bool well_posed(const Eigen::LDLT<Eigen::Matrix4d>& f) {
  if (f.info() != Eigen::Success || !f.isPositive()) return false;
  const Eigen::Vector4d d = f.vectorD();
  return d.minCoeff() > 1e-14 * d.maxCoeff();
}

/// [m] the Gauss–Newton update below which the position has converged.
constexpr double kConvergence_m = 1e-4;

/// One satellite as the receiver sees it: its signal (ranging.hpp) and what the solution
/// computes of it.
struct Used : TransmittedSignal {
  double elevation = 0.0, azimuth = 0.0;
  double atmosphere_m = 0.0;
  double tau_s = 0.0;      ///< [s] transit time at the current estimate
};

struct Rotated {
  Vec3 r, v, dR_r;
};

/// The satellite's position and velocity rotated into the ECEF frame of reception (Sagnac),
/// and dR/dτ r for the transit-time rate (as in measurements.cpp).
Rotated rotate(const Used& s, double tau) {
  const double th = kOmegaEGps_rps * tau;
  return {rotate_sagnac(s.r_s, th), rotate_sagnac(s.v_s, th), sagnac_rate(s.r_s, th, kOmegaEGps_rps)};
}

/// [m] how far the estimate may move before elevations, weights and the atmosphere
/// corrections are recomputed while it converges (10 km changes an elevation by < 5e-4 rad)
/// and, at convergence, how near the solution they must have been computed (1 m: the zenith
/// tropospheric delay changes by ~0.3 mm per metre of height, elevations by 5e-8 rad).
constexpr double kGeometryRefresh_m = 10e3;
constexpr double kGeometryFinal_m = 1.0;

}  // namespace

const char* to_string(PvtStatus s) {
  switch (s) {
    case PvtStatus::ok: return "ok";
    case PvtStatus::too_few_satellites: return "fewer than 4 satellites";
    case PvtStatus::singular_geometry: return "singular geometry";
    case PvtStatus::not_converged: return "not converged";
  }
  return "?";
}

PvtSolution solve_pvt(const ObservationEpoch& epoch, const SatelliteSource& ephemeris, const PvtConfig& cfg,
                      const std::optional<Vec3>& initial_r_eb_e) {
  const double c = kSpeedOfLight_mps;
  PvtSolution sol;
  const KlobucharCoefficients klob = ephemeris.klobuchar() ? *ephemeris.klobuchar() : default_klobuchar();
  const ReceiverTimeTag tag = receiver_time_tag(epoch);

  std::array<Used, kMaxGpsPrn> used;
  int n = 0;
  for (int i = 0; i < epoch.count; ++i) {
    const std::optional<TransmittedSignal> s =
        transmitted_signal(epoch.obs[static_cast<std::size_t>(i)], tag, ephemeris);
    if (!s) continue;
    static_cast<TransmittedSignal&>(used[static_cast<std::size_t>(n++)]) = *s;
  }
  sol.num_sats = n;
  if (n < 4) {
    sol.status = PvtStatus::too_few_satellites;
    return sol;
  }

  // Position and clock: Gauss–Newton from the start point.
  Vec3 r = initial_r_eb_e.value_or(Vec3::Zero());
  double b = 0.0;  // [m] c·dT
  const double tow = epoch.t.tow_s();
  const double doy = day_of_year(epoch.t);
  Mat4 N = Mat4::Zero();
  std::array<double, kMaxGpsPrn> weight{};
  bool converged = false;
  bool have_geometry = false, force_refresh = false;
  Vec3 r_geometry = Vec3::Zero();  // where elevations, weights and atmosphere were last computed
  for (int it = 0; it < cfg.max_iterations; ++it) {
    sol.iterations = it + 1;
    // Elevations mean something once near the surface; refresh them when the estimate moved.
    const bool refresh =
        r.norm() > 6.0e6 && (!have_geometry || force_refresh || (r - r_geometry).norm() > kGeometryRefresh_m);
    force_refresh = false;
    earth::Lla rx{};
    Mat3 C_e_n = Mat3::Identity();
    TropoAtPoint tropo;
    if (refresh) {
      rx = earth::lla_from_ecef(r);
      C_e_n = earth::C_e_n(rx.lat, rx.lon);
      if (cfg.correct_troposphere) tropo = tropo_at(rx.lat, rx.h, doy);
      have_geometry = true;
      r_geometry = r;
    }
    N.setZero();
    Vec4 rhs = Vec4::Zero();
    for (int i = 0; i < n; ++i) {
      Used& u = used[static_cast<std::size_t>(i)];
      u.r_s = u.r_sv - u.v_s * (u.back_s - u.atmosphere_m / c);
      // τ of the rotated position, from the last iteration's τ (a fixed point the iterations
      // converge with the position: at convergence τ is consistent to < 1e-15 s).
      if (it == 0) u.tau_s = (u.r_s - r).norm() / c;
      const Vec3 d = rotate_sagnac(u.r_s, kOmegaEGps_rps * u.tau_s) - r;
      const double rho = d.norm();
      u.tau_s = rho / c;
      const Vec3 los = d / rho;
      if (refresh) {
        const Vec3 u_n = C_e_n * los;
        u.elevation = -std::asin(std::clamp(u_n.z(), -1.0, 1.0));
        u.azimuth = std::atan2(u_n.y(), u_n.x());
        double atmosphere = 0.0;
        if (u.elevation > 0.0) {
          if (cfg.correct_ionosphere) atmosphere += klobuchar_delay_m(klob, rx.lat, rx.lon, u.azimuth, u.elevation, tow);
          if (cfg.correct_troposphere) atmosphere += tropo_delay_m(tropo, u.elevation);
        }
        u.atmosphere_m = atmosphere;
        const double sigma = cfg.assumed.pseudorange_sigma_m(u.elevation);
        weight[static_cast<std::size_t>(i)] = sigma > 0.0 ? 1.0 / (sigma * sigma) : 1.0;
      } else if (!have_geometry) {
        weight[static_cast<std::size_t>(i)] = 1.0;
      }
      const double w = weight[static_cast<std::size_t>(i)];
      const double resid = u.p_corr - u.atmosphere_m - (rho + b);
      const Vec4 h(-los.x(), -los.y(), -los.z(), 1.0);
      N.noalias() += w * h * h.transpose();
      rhs.noalias() += w * resid * h;
    }
    const Eigen::LDLT<Mat4> ldlt(N);
    if (!well_posed(ldlt)) {
      sol.status = PvtStatus::singular_geometry;
      return sol;
    }
    const Vec4 dx = ldlt.solve(rhs);
    r += dx.head<3>();
    b += dx(3);
    if (dx.head<3>().norm() < kConvergence_m && r.norm() > 6.0e6) {
      if (have_geometry && (r - r_geometry).norm() <= kGeometryFinal_m) {
        converged = true;
        break;
      }
      force_refresh = true;
    }
  }
  if (!converged) {
    sol.status = PvtStatus::not_converged;
    return sol;
  }

  // Final geometry at the solution: covariance, DOPs, residuals, then velocity.
  const earth::Lla rx = earth::lla_from_ecef(r);
  const Mat3 C_e_n = earth::C_e_n(rx.lat, rx.lon);
  N.setZero();
  Mat4 G = Mat4::Zero();  // unweighted, NED, for the DOPs
  Mat4 Nv = Mat4::Zero();
  Vec4 rhs_v = Vec4::Zero();
  double ss = 0.0;
  const double sigma_rate = cfg.assumed.range_rate_sigma_mps();
  for (int i = 0; i < n; ++i) {
    const Used& u = used[static_cast<std::size_t>(i)];
    const double tau = (rotate_sagnac(u.r_s, kOmegaEGps_rps * u.tau_s) - r).norm() / c;
    const Rotated rot = rotate(u, tau);
    const Vec3 d = rot.r - r;
    const double rho = d.norm();
    const Vec3 los = d / rho;
    const double resid = u.p_corr - u.atmosphere_m - (rho + b);
    ss += resid * resid;
    const double w = weight[static_cast<std::size_t>(i)];
    const Vec4 h(-los.x(), -los.y(), -los.z(), 1.0);
    N.noalias() += w * h * h.transpose();
    const Vec3 los_n = C_e_n * los;
    const Vec4 hn(-los_n.x(), -los_n.y(), -los_n.z(), 1.0);
    G.noalias() += hn * hn.transpose();
    // Velocity row: rate_corr = (los·(v_s' − v))/(1 − κ) + c dṪ.
    const double kappa = los.dot(rot.dR_r - rot.v) / c;
    const Vec4 hv(-los.x() / (1.0 - kappa), -los.y() / (1.0 - kappa), -los.z() / (1.0 - kappa), 1.0);
    const double yv = u.rate_corr - los.dot(rot.v) / (1.0 - kappa);
    const double wv = sigma_rate > 0.0 ? 1.0 / (sigma_rate * sigma_rate) : 1.0;
    Nv.noalias() += wv * hv * hv.transpose();
    rhs_v.noalias() += wv * yv * hv;
  }
  const Eigen::LDLT<Mat4> ldlt(N), ldlt_g(G), ldlt_v(Nv);
  if (!well_posed(ldlt) || !well_posed(ldlt_g) || !well_posed(ldlt_v)) {
    sol.status = PvtStatus::singular_geometry;
    return sol;
  }
  const Mat4 P = ldlt.solve(Mat4::Identity());
  const Mat4 Gi = ldlt_g.solve(Mat4::Identity());
  const Vec4 xv = ldlt_v.solve(rhs_v);
  const Mat4 Pv = ldlt_v.solve(Mat4::Identity());

  sol.status = PvtStatus::ok;
  sol.r_eb_e = r;
  sol.clock_bias_s = b / c;
  sol.v_eb_e = xv.head<3>();
  sol.clock_drift_sps = xv(3) / c;
  // A receiver assuming zero errors weights by 1: its covariance is then the geometry's.
  sol.P_pos_n = C_e_n * P.topLeftCorner<3, 3>() * C_e_n.transpose();
  // The rates' common error (eq. 11's chain) is c dṪ's alone: the clock drift's column of the
  // velocity rows is all ones, so (HᵀWH)⁻¹HᵀW maps a common error wholly onto the drift and the
  // velocity's covariance is that of the per-satellite noise, σ_w² (HᵀH)⁻¹, exactly. A budget
  // without per-satellite noise keeps the whole rate σ: a velocity covariance of zero would
  // claim an exact fix.
  const double sigma_sat = cfg.assumed.prr_sat_sigma_mps;
  const double vel_scale = sigma_sat > 0.0 ? (sigma_sat * sigma_sat) / (sigma_rate * sigma_rate) : 1.0;
  sol.P_vel_n = vel_scale * (C_e_n * Pv.topLeftCorner<3, 3>() * C_e_n.transpose());
  sol.sigma_clock_bias_m = std::sqrt(P(3, 3));
  sol.dops.gdop = std::sqrt(Gi.trace());
  sol.dops.pdop = std::sqrt(Gi(0, 0) + Gi(1, 1) + Gi(2, 2));
  sol.dops.hdop = std::sqrt(Gi(0, 0) + Gi(1, 1));
  sol.dops.vdop = std::sqrt(Gi(2, 2));
  sol.dops.tdop = std::sqrt(Gi(3, 3));
  sol.residual_rms_m = std::sqrt(ss / n);
  return sol;
}

}  // namespace navmc::gnss
