#include "gnss/ranging.hpp"

#include <cmath>

#include "gnss/ephemeris.hpp"
#include "gnss/measurements.hpp"

namespace navmc::gnss {

ReceiverTimeTag receiver_time_tag(const ObservationEpoch& epoch) {
  const GpsTime whole{epoch.t.ns + std::llround(epoch.receiver_time_offset_s * 1e9)};
  return {whole, epoch.receiver_time_offset_s - static_cast<double>(whole.ns - epoch.t.ns) * 1e-9};
}

std::optional<TransmittedSignal> transmitted_signal(const GnssMeasurement& o, const ReceiverTimeTag& tag,
                                                    const SatelliteSource& ephemeris) {
  const double c = kSpeedOfLight_mps;
  // Transmission time by the satellite's clock, then GPST: t_tx = t_rcv − P/c − dt_sv.
  const double p_over_c = o.pseudorange_m / c - tag.frac_s;
  const GpsTime t_sv{tag.whole.ns - std::llround(p_over_c * 1e9)};
  const double rest_s = p_over_c - static_cast<double>(tag.whole.ns - t_sv.ns) * 1e-9;  // sub-ns remainder
  const std::optional<SatState> s = ephemeris.state(o.prn, t_sv);
  if (!s) return std::nullopt;
  TransmittedSignal u;
  u.prn = o.prn;
  // t_tx = t_sv − dt_sv + TGD + (I + T)/c: the atmosphere term is added once it is modelled.
  u.r_sv = s->r_es_e;
  u.back_s = rest_s + s->clock_s - s->tgd_s;
  u.r_s = u.r_sv - s->v_es_e * u.back_s;
  // The velocity carried back too (dt_sv reaches 1 ms: 0.6 mm/s of orbital acceleration),
  // with the ECEF acceleration of a Keplerian orbit (J2 and beyond: < 1e-6 m/s here).
  const Vec3 w_ie(0.0, 0.0, kOmegaEGps_rps);
  const double rn = s->r_es_e.norm();
  const Vec3 a_e = -kMuGps_m3ps2 / (rn * rn * rn) * s->r_es_e - 2.0 * w_ie.cross(s->v_es_e) -
                   w_ie.cross(w_ie.cross(s->r_es_e));
  u.v_s = s->v_es_e - a_e * u.back_s;
  u.p_corr = o.pseudorange_m + c * s->clock_s - c * s->tgd_s;
  u.rate_corr = o.range_rate_mps + c * s->clock_drift_sps;
  return u;
}

RangeGeometry range_geometry(const TransmittedSignal& s, double atmosphere_m, const Vec3& r, const Vec3& v) {
  const double c = kSpeedOfLight_mps;
  const Vec3 r_s = s.r_sv - s.v_s * (s.back_s - atmosphere_m / c);
  RangeGeometry g;
  g.tau_s = (r_s - r).norm() / c;
  Vec3 d = Vec3::Zero();
  for (int it = 0; it < 3; ++it) {
    d = rotate_sagnac(r_s, kOmegaEGps_rps * g.tau_s) - r;
    g.tau_s = d.norm() / c;
  }
  const double th = kOmegaEGps_rps * g.tau_s;
  d = rotate_sagnac(r_s, th) - r;
  g.range_m = d.norm();
  g.los_e = d / g.range_m;
  const Vec3 v_rot = rotate_sagnac(s.v_s, th), dR_r = sagnac_rate(r_s, th, kOmegaEGps_rps);
  const double kappa = g.los_e.dot(dR_r - v_rot) / c;
  g.rate_gain = 1.0 / (1.0 - kappa);
  g.rate_mps = g.los_e.dot(v_rot - v) * g.rate_gain;
  return g;
}

double ephemeris_range_error_m(const GnssMeasurement& m, const ReceiverTimeTag& tag, const SatelliteSource& receiver,
                               const SatelliteSource& truth, const Vec3& r_eb_e, const Vec3& v_eb_e) {
  const std::optional<TransmittedSignal> rx = transmitted_signal(m, tag, receiver);
  const std::optional<TransmittedSignal> tr = transmitted_signal(m, tag, truth);
  if (!rx || !tr) return 0.0;
  // The atmosphere's share of the transit time moves both satellites alike (< 0.2 mm of range).
  return (rx->p_corr - range_geometry(*rx, 0.0, r_eb_e, v_eb_e).range_m) -
         (tr->p_corr - range_geometry(*tr, 0.0, r_eb_e, v_eb_e).range_m);
}

}  // namespace navmc::gnss
