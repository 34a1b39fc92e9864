#include "gnss/broadcast.hpp"
#include "core/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <tuple>

namespace navmc::gnss {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// [s] the record's fit interval (0 or missing means 4 h).
double fit_interval_s(const LnavEphemeris& e) { return (e.fit_interval_h > 0.0 ? e.fit_interval_h : 4.0) * 3600.0; }

GpsTime transmission_time(const LnavEphemeris& e) {
  const GpsTime t = GpsTime::from_week_tow(e.toe.week(), e.transmission_tow_s);
  const double d = seconds_between(t, e.toe);
  if (d > kHalfWeek_s) return GpsTime{t.ns - kNsPerWeek};
  if (d < -kHalfWeek_s) return GpsTime{t.ns + kNsPerWeek};
  return t;
}

/// Rule 2: elements a GPS orbit can have. Empty when plausible.
std::string implausible(const LnavEphemeris& e) {
  if (!(e.sqrt_a_sqrtm >= 5000.0 && e.sqrt_a_sqrtm <= 5300.0)) return fmt("sqrt(A) = %.6g m^0.5 is not a GPS orbit", e.sqrt_a_sqrtm);
  if (!(e.e >= 0.0 && e.e < 0.05)) return fmt("eccentricity %.6g is not a GPS orbit", e.e);
  if (!(std::abs(e.i0_rad - 55.0 * units::kDeg_rad) <= 10.0 * units::kDeg_rad)) return fmt("inclination %.6g deg is not a GPS orbit", e.i0_rad / units::kDeg_rad);
  if (!(std::abs(e.af0_s) <= 1e-2)) return fmt("clock bias af0 = %.6g s is not plausible", e.af0_s);
  if (!std::isfinite(e.omega0_rad + e.omega_rad + e.m0_rad + e.omega_dot_rps + e.delta_n_rps))
    return "an orbit element is not finite";
  // Every other element within what its LNAV field can encode (IS-GPS-200 Table 20-III: bits ×
  // scale factor), with margin: a value beyond is no broadcast orbit, and would carry the
  // state out of the finite numbers (the RINEX fuzzer's finding: Δn = 1.8e308 rad/s).
  constexpr double kAngle = 2.0 * std::numbers::pi;  // Ω0, ω, M0: ±π
  const struct {
    const char* name;
    double value, limit;
  } bounded[] = {{"Omega0", e.omega0_rad, kAngle}, {"omega", e.omega_rad, kAngle}, {"M0", e.m0_rad, kAngle},
                 {"delta n", e.delta_n_rps, 1e-7},     // ±1.2e-8 rad/s
                 {"Omega dot", e.omega_dot_rps, 1e-5},  // ±3.0e-6 rad/s
                 {"IDOT", e.idot_rps, 1e-7},             // ±2.9e-9 rad/s
                 {"Crs", e.crs_m, 2048.0},  {"Crc", e.crc_m, 2048.0},  // ±1024 m
                 {"Cuc", e.cuc_rad, 1e-3},  {"Cus", e.cus_rad, 1e-3},  // ±6.1e-5 rad
                 {"Cic", e.cic_rad, 1e-3},  {"Cis", e.cis_rad, 1e-3},
                 {"af1", e.af1_sps, 1e-7},   // ±3.7e-9 s/s
                 {"af2", e.af2_sps2, 1e-12},  // ±3.6e-15 s/s²
                 {"TGD", e.tgd_s, 1e-6}};    // ±6e-8 s
  for (const auto& b : bounded) {
    if (!(std::abs(b.value) <= b.limit)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s = %.6g is beyond its broadcast field (|x| <= %.6g)", b.name, b.value, b.limit);
      return buf;
    }
  }
  return {};
}

/// [m] distance between two records' positions at the midpoint of their toes.
double disagreement_m(const LnavEphemeris& a, const LnavEphemeris& b) {
  const GpsTime mid{a.toe.ns + (b.toe.ns - a.toe.ns) / 2};
  return (lnav_state(a, mid).r_es_e - lnav_state(b, mid).r_es_e).norm();
}

struct Neighbourhood {
  int agree = 0, disagree = 0;
  double worst_m = 0.0;
  int worst_line = 0;
};

/// Rule 4 for record i: how many of its PRN's other records near it agree with it.
Neighbourhood neighbourhood(const std::vector<LnavEphemeris>& all, std::size_t i) {
  Neighbourhood n;
  const LnavEphemeris& r = all[i];
  for (std::size_t j = 0; j < all.size(); ++j) {
    const LnavEphemeris& o = all[j];
    if (j == i || o.prn != r.prn || o.toe == r.toe) continue;
    if (std::abs(seconds_between(o.toe, r.toe)) > std::min(fit_interval_s(r), fit_interval_s(o))) continue;
    if (!implausible(o).empty()) continue;
    const double d = disagreement_m(r, o);
    if (d > BroadcastEphemerides::kConsistency_m) {
      ++n.disagree;
      if (d > n.worst_m) {
        n.worst_m = d;
        n.worst_line = o.source_line;
      }
    } else {
      ++n.agree;
    }
  }
  return n;
}

}  // namespace

BroadcastEphemerides::BroadcastEphemerides(RinexNavData nav) : nav_(std::move(nav)), usable_(kMaxGpsPrn + 1) {
  const std::vector<LnavEphemeris>& all = nav_.gps;
  std::vector<std::string> reason(all.size());

  // Rules 1 and 2.
  for (std::size_t i = 0; i < all.size(); ++i) {
    const LnavEphemeris& e = all[i];
    if (e.prn < 1 || e.prn > kMaxGpsPrn) {
      reason[i] = "PRN outside 1.." + std::to_string(kMaxGpsPrn);
    } else if (e.health != 0) {
      reason[i] = "unhealthy (health " + std::to_string(e.health) + ")";
    } else if (std::string bad = implausible(e); !bad.empty()) {
      reason[i] = "implausible elements: " + bad;
    }
  }
  // Rule 3: identical orbits under two PRNs.
  using Key = std::tuple<std::int64_t, double, double, double, double, double>;
  std::map<Key, std::vector<std::size_t>> by_orbit;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const LnavEphemeris& e = all[i];
    by_orbit[Key{e.toe.ns, e.sqrt_a_sqrtm, e.e, e.m0_rad, e.omega0_rad, e.omega_rad}].push_back(i);
  }
  std::vector<std::string> twin(all.size());
  for (const auto& [key, idx] : by_orbit) {
    for (std::size_t a : idx) {
      for (std::size_t b : idx) {
        if (all[a].prn != all[b].prn && twin[a].empty()) {
          twin[a] = "identical orbit to the " + gps_sat_id(all[b].prn) + " record at line " +
                    std::to_string(all[b].source_line);
        }
      }
    }
  }
  // Rules 3 and 4 on the records still in.
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!reason[i].empty()) continue;
    const Neighbourhood n = neighbourhood(all, i);
    const std::string own = gps_sat_id(all[i].prn);
    if (n.disagree > n.agree) {
      reason[i] = (twin[i].empty() ? std::string() : twin[i] + "; ") + "inconsistent with " + own +
                  "'s other records (" + std::to_string(n.disagree) + " of " + std::to_string(n.agree + n.disagree) +
                  " disagree, by up to " + fmt("%.3g", n.worst_m) + " m, e.g. the record at line " +
                  std::to_string(n.worst_line) + ")";
    } else if (!twin[i].empty() && n.agree == 0) {
      reason[i] = twin[i] + ", and no other " + own + " record confirms it";
    }
  }

  for (std::size_t i = 0; i < all.size(); ++i) {
    if (reason[i].empty()) {
      usable_[static_cast<std::size_t>(all[i].prn)].push_back(all[i]);
    } else {
      excluded_.push_back({all[i].prn, all[i].toe, all[i].source_line, reason[i]});
    }
  }
  for (int p = 1; p <= kMaxGpsPrn; ++p) {
    auto& v = usable_[static_cast<std::size_t>(p)];
    std::stable_sort(v.begin(), v.end(), [](const LnavEphemeris& a, const LnavEphemeris& b) {
      if (a.toe != b.toe) return a.toe < b.toe;
      return transmission_time(a) < transmission_time(b);
    });
    if (!v.empty()) prns_.push_back(p);
  }
}

const std::vector<LnavEphemeris>& BroadcastEphemerides::usable(int prn) const {
  static const std::vector<LnavEphemeris> kNone;
  if (prn < 1 || prn > kMaxGpsPrn) return kNone;
  return usable_[static_cast<std::size_t>(prn)];
}

const LnavEphemeris* BroadcastEphemerides::select(int prn, GpsTime t) const {
  const LnavEphemeris* best = nullptr;
  double best_dt = 0.0;
  for (const LnavEphemeris& e : usable(prn)) {  // sorted by toe: `<=` hands ties to the later one
    const double dt = std::abs(seconds_between(t, e.toe));
    if (dt > 0.5 * fit_interval_s(e)) continue;
    if (best == nullptr || dt <= best_dt) {
      best = &e;
      best_dt = dt;
    }
  }
  return best;
}

std::optional<SatState> BroadcastEphemerides::state(int prn, GpsTime t) const {
  const LnavEphemeris* e = select(prn, t);
  if (e == nullptr) return std::nullopt;
  return lnav_state(*e, t);
}

std::string BroadcastEphemerides::describe() const {
  std::size_t n = 0;
  for (const auto& v : usable_) n += v.size();
  return "broadcast ephemerides " + nav_.file_name + " (RINEX " + fmt("%.2f", nav_.version) + ", " +
         std::to_string(n) + " usable GPS records of " + std::to_string(prns_.size()) + " satellites, " +
         std::to_string(excluded_.size()) + " excluded)";
}

std::optional<SatelliteSource::Span> BroadcastEphemerides::coverage() const {
  std::optional<Span> span;
  for (const auto& v : usable_) {
    for (const LnavEphemeris& e : v) {
      const GpsTime a = add_seconds(e.toe, -0.5 * fit_interval_s(e)), b = add_seconds(e.toe, 0.5 * fit_interval_s(e));
      if (!span) span = Span{a, b};
      span->first = std::min(span->first, a);
      span->last = std::max(span->last, b);
    }
  }
  return span ? span : Span{};
}

std::optional<SatelliteSource::Span> Sp3Source::coverage() const {
  const auto& ep = orbit_.data().epochs;
  if (ep.empty()) return Span{};
  return Span{ep.front(), ep.back()};
}

Sp3Source::Sp3Source(Sp3Data data, int order) : orbit_(std::move(data), order) {
  for (int p = 1; p <= kMaxGpsPrn; ++p) {
    if (orbit_.data().index_of(gps_sat_id(p)) >= 0) prns_.push_back(p);
  }
}

std::optional<SatState> Sp3Source::state(int prn, GpsTime t) const {
  std::optional<SatState> s = orbit_.gps_state(prn, t);
  if (!s || !std::isfinite(s->clock_s)) return std::nullopt;
  // IGS clocks exclude the periodic relativistic effect; add it as a broadcast clock carries
  // it (IS-GPS-200 §20.3.3.3.3.1; IERS Conventions 2010 eq. 10.14): Δt_r = −2 r·v / c²
  // (r·v is the same in ECEF and inertial axes), and its rate −2 (v_i² − μ/r) / c².
  const double c2 = kSpeedOfLight_mps * kSpeedOfLight_mps;
  const Vec3 v_i = s->v_es_e + Vec3(0.0, 0.0, kOmegaEGps_rps).cross(s->r_es_e);
  s->clock_s += -2.0 * s->r_es_e.dot(s->v_es_e) / c2;
  if (std::isfinite(s->clock_drift_sps)) {
    s->clock_drift_sps += -2.0 * (v_i.squaredNorm() - kMuGps_m3ps2 / s->r_es_e.norm()) / c2;
  }
  return s;
}

std::string Sp3Source::describe() const {
  return "precise orbits " + orbit_.data().file_name + " (SP3-" + std::string(1, orbit_.data().version) + ", " +
         std::to_string(orbit_.data().epochs.size()) + " epochs, " + std::to_string(prns_.size()) + " GPS satellites)";
}

}  // namespace navmc::gnss
