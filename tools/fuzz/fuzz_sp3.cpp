// Fuzz target: the SP3 reader (gnss::parse_sp3), then the precise-orbit source built from
// what it read, as a campaign's `sensors.gnss.constellation` or `truth_orbits` does
// (engine/campaign_satellites.cpp: Sp3Source, order 10), each GPS satellite interpolated at
// the ends and the middle of the file and between two epochs.
// The contract is fuzz_contract.hpp's; tools/fuzz/README.md says how to run it.

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <string_view>

#include "fuzz_contract.hpp"
#include "fuzz_text_target.hpp"
#include "gnss/constellation.hpp"
#include "gnss/sp3.hpp"

namespace {

using namespace navmc;

constexpr const char* kName = "fuzz-input.sp3";

const fuzz::Expectation& expectation() {
  static const fuzz::Expectation e{
      "sp3",
      {kName},
      true,
      {{"empty file", "a file of no bytes has no line to name"},
       {"epochs = ", "Sp3Source's order-10 interpolation needs 11 epochs: the file's epoch count, no one line"}},
      false};
  return e;
}

std::uint64_t digest(const gnss::Sp3Data& d) {
  fuzz::Digest h;
  h.add(d.version), h.add(d.time_system), h.add(d.coordinate_system), h.add(d.agency), h.add(d.interval_s);
  for (const gnss::GpsTime& t : d.epochs) h.add(t.ns);
  for (const std::string& s : d.satellites) h.add(s);
  for (const auto& sat : d.r_e_m) {
    for (const Vec3& r : sat) h.add(r.x()), h.add(r.y()), h.add(r.z());
  }
  for (const auto& sat : d.clock_s) {
    for (double c : sat) h.add(c);
  }
  return h.value();
}

std::set<std::uint64_t>& seed_digests() {
  static std::set<std::uint64_t> s;
  return s;
}

/// The reader's documented output contract (sp3.hpp), checked on every accepted input.
void check_parse(const gnss::Sp3Data& d) {
  fuzz::require_benign(d.version == 'c' || d.version == 'd', "version neither c nor d");
  fuzz::require_benign(d.time_system == "GPS", "time system other than GPS accepted");
  fuzz::require_benign(!d.epochs.empty(), "no epoch");
  for (std::size_t k = 1; k < d.epochs.size(); ++k) {
    fuzz::require_benign(d.epochs[k - 1] < d.epochs[k], "epochs not strictly increasing");
  }
  const std::size_t m = d.satellites.size(), n = d.epochs.size();
  fuzz::require_benign(d.r_e_m.size() == m && d.clock_s.size() == m, "not one row per satellite");
  for (std::size_t s = 0; s < m; ++s) {
    fuzz::require_benign(d.r_e_m[s].size() == n && d.clock_s[s].size() == n, "not one record per epoch");
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3& r = d.r_e_m[s][k];
      const bool finite_or_nan =
          !std::isinf(r.x()) && !std::isinf(r.y()) && !std::isinf(r.z()) && !std::isinf(d.clock_s[s][k]);
      fuzz::require_benign(finite_or_nan, "an infinite position or clock (missing values are NaN)");
    }
  }
}

void exercise(const gnss::Sp3Source& src) {
  const std::vector<int>& prns = src.prns();
  const auto span = src.coverage();
  fuzz::require_benign(span && span->first <= span->last, "coverage missing or reversed");
  const auto& ep = src.orbit().data().epochs;
  const gnss::GpsTime between{ep[0].ns / 2 + ep[1].ns / 2};
  for (int prn : prns) {
    const gnss::GpsTime middle{span->first.ns / 2 + span->last.ns / 2};
    for (const gnss::GpsTime t : {span->first, span->last, middle, between}) {
      if (const std::optional<gnss::SatState> s = src.state(prn, t)) {
        if (!s->r_es_e.allFinite() || !s->v_es_e.allFinite()) {
          fuzz::note_first("an interpolated state that is not finite", "nonfinite");
        }
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::begin_family("sp3");
  fuzz::digest_seeds(fuzz::seed_files(), seed_digests(),
                     [](const std::string& f) { return digest(gnss::parse_sp3(fuzz::read_file(f), kName)); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::TriedInput scope(data, size);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  gnss::Sp3Data sp3;
  if (!fuzz::keeps_contract(expectation(), [&] { sp3 = gnss::parse_sp3(text, kName); })) return 0;
  check_parse(sp3);
  const bool same_as_seed = seed_digests().contains(digest(sp3));
  const bool has_gps = [&] {
    for (const std::string& s : sp3.satellites) {
      if (s.starts_with("G")) return true;
    }
    return false;
  }();
  std::unique_ptr<gnss::Sp3Source> src;
  if (!fuzz::keeps_contract(expectation(), [&] { src = std::make_unique<gnss::Sp3Source>(sp3); })) return 0;
  fuzz::must_not_throw("interpolating the orbits", [&] { exercise(*src); });
  if (same_as_seed) {
    fuzz::count_accepted("the records a seed holds (a comment, blank, velocity or unread field changed)");
  } else if (!has_gps || src->prns().empty()) {
    fuzz::count_accepted("no GPS satellite (a campaign refuses it: 'no usable GPS satellite')");
  } else {
    fuzz::count_accepted("new records within the format's rules, interpolated");
  }
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  static const std::vector<std::string> kDictionary = {
      "#c", "#d", "##", "+ ", "++", "%c", "%f", "%i", "/*", "* ", "*  2010  7  1  0  0  0.00000000\n", "P", "V",
      "EP", "EV", "EOF", "PG01", "PG33", "PE11", "PR01", "GPS", "UTC", "GLO", " 999999.999999", "0.000000", "\n"};
  return navmc::fuzz::mutate_fixed_columns(data, size, max_size, seed, kDictionary);
}
