// Fuzz target: the RINEX navigation reader (gnss::parse_rinex_nav), then the broadcast
// ephemerides built from what it read, as a campaign's `sensors.gnss.constellation` does
// (engine/campaign_satellites.cpp), each usable satellite evaluated over its coverage.
// The contract is fuzz_contract.hpp's; tools/fuzz/README.md says how to run it.

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <string_view>

#include "fuzz_contract.hpp"
#include "fuzz_text_target.hpp"
#include "gnss/broadcast.hpp"
#include "gnss/rinex_nav.hpp"

namespace {

using namespace navmc;

constexpr const char* kName = "fuzz-input.rnx";

const fuzz::Expectation& expectation() {
  static const fuzz::Expectation e{
      "rinex",
      {kName},
      true,
      {{"empty file", "a file of no bytes has no line to name"}},
      false};
  return e;
}

std::uint64_t digest(const gnss::RinexNavData& d) {
  fuzz::Digest h;
  h.add(d.version);
  for (const gnss::LnavEphemeris& e : d.gps) {
    h.add(e.prn), h.add(e.toc.ns), h.add(e.af0_s), h.add(e.af1_sps), h.add(e.af2_sps2), h.add(e.iode);
    h.add(e.crs_m), h.add(e.delta_n_rps), h.add(e.m0_rad), h.add(e.cuc_rad), h.add(e.e), h.add(e.cus_rad);
    h.add(e.sqrt_a_sqrtm), h.add(e.toe.ns), h.add(e.toe_s), h.add(e.toe_week), h.add(e.cic_rad);
    h.add(e.omega0_rad), h.add(e.cis_rad), h.add(e.i0_rad), h.add(e.crc_m), h.add(e.omega_rad);
    h.add(e.omega_dot_rps), h.add(e.idot_rps), h.add(e.codes_l2), h.add(e.l2p_flag), h.add(e.sv_accuracy_m);
    h.add(e.health), h.add(e.tgd_s), h.add(e.iodc), h.add(e.transmission_tow_s), h.add(e.fit_interval_h);
  }
  h.add(d.klobuchar.has_value());
  if (d.klobuchar) {
    for (double a : d.klobuchar->alpha) h.add(a);
    for (double b : d.klobuchar->beta) h.add(b);
  }
  h.add(d.leap_seconds.value_or(-999));
  for (const auto& [sys, n] : d.skipped) h.add(sys), h.add(n);
  return h.value();
}

std::set<std::uint64_t>& seed_digests() {
  static std::set<std::uint64_t> s;
  return s;
}

/// The reader's documented output contract (rinex_nav.hpp), checked on every accepted input.
void check_parse(const gnss::RinexNavData& d) {
  fuzz::require_benign(d.version >= 2.0 && d.version < 3.06, "version outside 2.xx / 3.00-3.05");
  for (const gnss::LnavEphemeris& e : d.gps) {
    const std::string at = "record of line " + std::to_string(e.source_line);
    fuzz::require_benign(e.prn >= 1 && e.prn <= 32, at + ": PRN outside 1..32");
    fuzz::require_benign(e.iode >= 0 && e.iode <= 255 && e.iodc >= 0 && e.iodc <= 1023 && e.health >= 0 &&
                             e.health <= 63,
                         at + ": IODE, IODC or health outside its message bits");
    fuzz::require_benign(e.source_line >= 1, at + ": no source line");
    const double fields[] = {e.af0_s,     e.af1_sps,       e.af2_sps2,      e.crs_m,         e.delta_n_rps,
                             e.m0_rad,    e.cuc_rad,       e.e,             e.cus_rad,       e.sqrt_a_sqrtm,
                             e.toe_s,     e.cic_rad,       e.omega0_rad,    e.cis_rad,       e.i0_rad,
                             e.crc_m,     e.omega_rad,     e.omega_dot_rps, e.idot_rps,      e.codes_l2,
                             e.l2p_flag,  e.sv_accuracy_m, e.tgd_s,         e.transmission_tow_s, e.fit_interval_h};
    for (double f : fields) fuzz::require_benign(std::isfinite(f), at + ": a field is not finite");
    fuzz::require_benign(e.fit_interval_h > 0.0 && e.fit_interval_h <= 168.0, at + ": fit interval outside (0, 168] h");
    fuzz::require_benign(std::abs(gnss::seconds_between(e.toe, e.toc)) <= 302400.0,
                         at + ": toe not within half a week of toc");
  }
  for (const auto& [sys, n] : d.skipped) fuzz::require_benign(n > 0, "a skipped-record count of 0");
}

/// Each usable satellite evaluated at both ends and the middle of its records' span.
void exercise(const gnss::BroadcastEphemerides& b) {
  const std::vector<int>& prns = b.prns();
  for (std::size_t k = 0; k < prns.size(); ++k) {
    fuzz::require_benign(prns[k] >= 1 && prns[k] <= gnss::kMaxGpsPrn && (k == 0 || prns[k - 1] < prns[k]),
                         "prns() not ascending in 1..32");
  }
  const auto span = b.coverage();
  if (!span || prns.empty()) return;
  fuzz::require_benign(span->first <= span->last, "coverage ends before it starts");
  for (int prn : prns) {
    const std::vector<gnss::LnavEphemeris>& u = b.usable(prn);
    if (u.empty()) continue;
    for (const gnss::GpsTime t : {u.front().toe, u.back().toe, gnss::GpsTime{span->first.ns / 2 + span->last.ns / 2}}) {
      if (const std::optional<gnss::SatState> s = b.state(prn, t)) {
        if (!s->r_es_e.allFinite() || !s->v_es_e.allFinite() || !std::isfinite(s->clock_s)) {
          fuzz::note_first("a usable record whose state is not finite", "nonfinite");
        }
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::begin_family("rinex");
  fuzz::digest_seeds(fuzz::seed_files(), seed_digests(),
                     [](const std::string& f) { return digest(gnss::parse_rinex_nav(fuzz::read_file(f), kName)); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::TriedInput scope(data, size);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  gnss::RinexNavData nav;
  if (!fuzz::keeps_contract(expectation(), [&] { nav = gnss::parse_rinex_nav(text, kName); })) return 0;
  check_parse(nav);
  const bool same_as_seed = seed_digests().contains(digest(nav));
  std::unique_ptr<gnss::BroadcastEphemerides> b;
  if (!fuzz::keeps_contract(expectation(), [&] { b = std::make_unique<gnss::BroadcastEphemerides>(nav); })) return 0;
  fuzz::must_not_throw("evaluating the ephemerides", [&] { exercise(*b); });
  if (same_as_seed) {
    fuzz::count_accepted("the records a seed holds (a comment, blank, spare or unread field changed)");
  } else if (nav.gps.empty()) {
    fuzz::count_accepted("no GPS record (header only, or other systems: a campaign refuses 'no usable GPS satellite')");
  } else if (b->prns().empty()) {
    fuzz::count_accepted("new records within the field rules, all screened out (a campaign refuses it)");
  } else {
    fuzz::count_accepted("new records within the field rules, screened, states evaluated");
  }
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  static const std::vector<std::string> kDictionary = {
      "RINEX VERSION / TYPE", "END OF HEADER", "ION ALPHA", "ION BETA", "LEAP SECONDS", "IONOSPHERIC CORR",
      "GPSA", "GPSB", "     2.10           N: GPS NAV DATA", "     3.04           N: GNSS NAV DATA    M",
      "D+", "D-", "E+", "G01", "G33", "R01", "E11", "C05", "J01", "S20", "I01", "X01", "\n    ", "\n   "};
  return navmc::fuzz::mutate_fixed_columns(data, size, max_size, seed, kDictionary);
}
