/// @file campaign_satellites.cpp
/// The satellite files of a campaign: `sensors.gnss.constellation` (the built-in
/// constellation, or a RINEX navigation or SP3 file) and `sensors.gnss.truth_orbits` (an SP3
/// file of the true orbits and clocks), read once and shared by every run.

#include <filesystem>

#include "core/text_file.hpp"
#include "engine/campaign_internal.hpp"
#include "gnss/broadcast.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sp3.hpp"

namespace navmc::engine::campaign_detail {

namespace {

/// A RINEX navigation or SP3 file named by `key` of `g` (relative to the campaign file).
std::shared_ptr<const gnss::SatelliteSource> load_satellite_file(Section& g, const std::string& key,
                                                                 const std::string& name, const std::string& campaign_file,
                                                                 bool sp3_only) {
  std::filesystem::path path(name);
  if (path.is_relative()) path = std::filesystem::path(campaign_file).parent_path() / path;
  std::string t;
  try {
    t = read_text_file(path, path.string(), kMaxOrbitFileBytes,
                       sp3_only ? "an SP3 file" : "a RINEX navigation or SP3 file");
  } catch (const DataFileError& e) {
    g.fail(key, e.what() + std::string(sp3_only ? " (an SP3 file)" : " (\"builtin\", or a RINEX navigation or SP3 file)"));
  }
  std::shared_ptr<const gnss::SatelliteSource> out;
  try {
    if (t.starts_with("#c") || t.starts_with("#d")) {
      out = std::make_shared<gnss::Sp3Source>(gnss::parse_sp3(t, path.string()));
    } else if (sp3_only) {
      g.fail(key, path.string() + " is not an SP3 file (its first line must start with #c or #d)");
    } else {
      out = std::make_shared<gnss::BroadcastEphemerides>(gnss::parse_rinex_nav(t, path.string()));
    }
  } catch (const DataFileError& e) {
    g.fail(key, e.what());
  }
  if (out->prns().empty()) g.fail(key, path.string() + " has no usable GPS satellite");
  return out;
}

}  // namespace

/// `sensors.gnss.constellation`: the built-in one, or a RINEX navigation / SP3 file; and
/// `sensors.gnss.truth_orbits`.
void load_constellation(Section& g, Campaign& c) {
  c.constellation = g.r.string("constellation", c.constellation);
  if (c.constellation == "builtin") {
    c.satellites = std::make_shared<gnss::BuiltinConstellation>();
  } else {
    c.satellites = load_satellite_file(g, "constellation", c.constellation, c.file, false);
  }
  c.truth_orbits = g.r.string("truth_orbits", c.truth_orbits);
  c.true_satellites =
      c.truth_orbits.empty()
          ? c.satellites
          : std::make_shared<gnss::WithGroupDelays>(
                load_satellite_file(g, "truth_orbits", c.truth_orbits, c.file, true), c.satellites);
}

}  // namespace navmc::engine::campaign_detail
