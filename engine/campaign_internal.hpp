#pragma once
/// @file campaign_internal.hpp
/// What the campaign-file parser's translation units share (engine-private, not installed):
/// constants and option names, value text, key paths and positions, RFC 3339 time, the
/// Section reader, the phase-1 readers the phase-3 rules point at, and the entry points of
/// each part:
///   campaign_spec.cpp        text, key paths, time, the public helpers of campaign.hpp
///   campaign_params.cpp      the parameter table (campaign_params.hpp), targets, apply_sample
///   campaign_read.cpp        phase 1 and 2 (every key, its type and range), parse_campaign
///   campaign_checks.cpp      phase 3: rules between keys
///   campaign_overrides.cpp   --set key.path=value
///   campaign_describe.cpp    the resolved campaign as text (navmc validate)
///   campaign_satellites.cpp  sensors.gnss.constellation / truth_orbits files

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/time.hpp"
#include "engine/campaign.hpp"
#include "engine/toml_reader.hpp"
#include "core/units.hpp"

namespace navmc::engine::campaign_detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
using units::kDeg_rad;  ///< [rad] one degree (core/units.hpp)
using units::kPpm;  ///< [-] one part per million (core/units.hpp)
/// [m] largest |component| of a lever arm: anything larger is a unit mistake (mm, inches).
inline constexpr double kMaxLeverArm_m = 1000.0;
/// [ns since 1970-01-01T00:00:00Z] the default epoch, 2021-02-23T00:00:00Z (the date behind
/// the paper case's seed 20210223; the kinematic truth does not depend on the epoch).
inline constexpr std::int64_t kDefaultEpoch_ns = 1'614'038'400LL * kTicksPerSecond;
/// [s] the 6-DOF truth's default duration: the paper's 100 s (its routes have no length of
/// their own: the autopilot flies on after the last waypoint).
inline constexpr double kSixDofDefaultDuration_s = 100.0;

inline const std::vector<std::string> kSamplingNames = {"monte_carlo", "latin_hypercube", "grid"};
/// The transfer-alignment presets, flown by both truth sources (ScenarioSpec::Route's last three).
inline const std::vector<std::string> kAlignmentRouteNames = {"alignment_straight", "alignment_wing_rock",
                                                              "alignment_s_turns"};
/// The route names in ScenarioSpec::Route order, split in two lists that route_names() joins
/// (so each name is in one of them): the kinematic truth's own routes, then the 6-DOF truth's,
/// which end with the alignment presets that both fly.
inline const std::vector<std::string> kRouteNames = {"paper_weave_north", "closure_2g", "legs"};
inline const std::vector<std::string> kSixDofRouteNames = [] {
  std::vector<std::string> names = {"paper_route", "waypoints"};
  names.insert(names.end(), kAlignmentRouteNames.begin(), kAlignmentRouteNames.end());
  return names;
}();
/// The routes the kinematic truth flies: its own and the alignment presets.
inline const std::vector<std::string> kKinematicRouteNames = [] {
  std::vector<std::string> names = kRouteNames;
  names.insert(names.end(), kAlignmentRouteNames.begin(), kAlignmentRouteNames.end());
  return names;
}();
inline const std::vector<std::string> kHeadingNames = {"hold", "turn", "weave", "wing_rock"};
inline const std::vector<std::string> kEgiModeNames = {"statistical", "loosely_coupled", "tightly_coupled"};
inline const std::vector<std::string> kGnssSourceNames = {"satellites", "gauss_markov"};
inline const std::vector<std::string> kGnssErrorNames = {"paper", "sps_l1", "dual_frequency", "error_free"};
inline const std::vector<std::string> kOscillatorNames = {"tcxo", "ocxo", "rubidium"};
/// The distribution kinds as the file spells them, in Distribution::Kind order.
inline const std::vector<std::string> kKindNames = {"fixed",     "uniform", "normal",       "truncated_normal",
                                                    "lognormal", "choice",  "uniform_time", "grid"};

/// The enum value of `name` in `names` (the names in enum order; the caller has checked that
/// `name` is one of them, e.g. with TableReader::choice).
template <class Enum>
Enum enum_of(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<Enum>(std::find(names.begin(), names.end(), name) - names.begin());
}
/// The name of `value` in `names` (in enum order).
template <class Enum>
const std::string& name_of(const std::vector<std::string>& names, Enum value) {
  return names[static_cast<std::size_t>(value)];
}

/// The IMU grade presets' names (imu::grade_presets()), in their order.
std::vector<std::string> preset_names();

// ---- text (campaign_spec.cpp) ---------------------------------------------------------------

/// Shortest text that reads back to the same double; TOML's inf/nan spellings.
std::string num(double v);
std::string vec_text(const std::vector<double>& v);
std::string vec_text(const Vec3& v);
/// A figure for a comment (6 significant digits): the value itself is printed in full.
std::string note(double v);
std::string quoted(const std::string& s);
std::string list_text(const std::vector<std::string>& v);
std::string type_name(const toml::node& n);
inline std::string bool_text(bool b) { return b ? "true" : "false"; }

// ---- key paths (campaign_spec.cpp) ----------------------------------------------------------

bool is_bare_key(std::string_view key);
/// A key as toml_reader writes it in a key path: bare if it can be, else quoted.
std::string key_text(std::string_view key);
std::string join_path(const std::string& prefix, std::string_view key);

/// The file a node came from: the campaign file, or the `--set[i]` override that put it
/// there (toml++ keeps each node's source; the merge moves nodes, which keeps it).
std::string source_file(const toml::node& node, const std::string& fallback);
/// The same error, naming the override (`--set[i]`) as the file when the value at its key
/// path came from one. TableReader writes one file name into every error; the nodes know
/// better.
CampaignError relocate(const CampaignError& e, const toml::table& root);
/// A model's ConfigError about a field of the file, reported at the deepest existing node
/// along the field's key path: key path = that node's path, rule = the rest of the field
/// (if any), the value and the model's rule.
[[noreturn]] void fail_config(const toml::table& root, const std::string& file, const std::string& key_path,
                              const ConfigError& e);

// ---- time (campaign_spec.cpp) ---------------------------------------------------------------

/// [ns since 1970-01-01T00:00:00Z] of an offset date-time; nullopt if it has no offset or
/// lies outside the 64-bit nanosecond clock (about 1677..2262).
std::optional<std::int64_t> utc_ns(const toml::date_time& dt);
/// An RFC 3339 date-time string (`2021-02-23T00:00:00Z`, `...T09:00:00+09:00`, fractional
/// seconds allowed), parsed by toml++'s date-time grammar; nullopt if it is not one.
std::optional<toml::date_time> parse_rfc3339(const std::string& s);

// ---- reading (campaign_read.cpp) ------------------------------------------------------------

const toml::table& empty_table();

/// A TableReader with the helpers the campaign's sections share.
struct Section {
  TableReader r{empty_table()};

  Section sub(std::string_view key, Presence presence = Presence::optional) { return Section{r.table(key, presence)}; }
  std::vector<Section> subs(std::string_view key) {
    std::vector<Section> out;
    for (TableReader& t : r.tables(key)) out.push_back(Section{std::move(t)});
    return out;
  }
  const toml::node* node(std::string_view key) const { return r.peek(key); }
  bool has(std::string_view key) const { return r.has(key); }
  std::string path(std::string_view key) const { return join_path(r.path(), key); }
  /// Counts `key` as read (for values read from the raw node).
  void mark(std::string_view key) { (void)r.node(key); }
  [[noreturn]] void fail(std::string_view key, const std::string& rule) const { r.fail(key, rule); }
  /// An error at `node` (an element of an array the reader cannot read), path `key_path`.
  [[noreturn]] void fail_node(const toml::node& node, const std::string& key_path, const std::string& rule) const {
    const toml::source_position at = node.source().begin;
    throw CampaignError(source_file(node, r.file()), at.line, at.column, key_path, rule);
  }
};

/// An epoch: a TOML offset date-time or an RFC 3339 string.
std::int64_t read_epoch_node(const Section& s, const toml::node& n, const std::string& key_path);
/// A correlation time: a number in `range`, or TOML's inf / the string "inf" (a constant per run).
double read_tau(Section& s, std::string_view key, double fallback, const Range& range);
/// The period of a rate key, with period_from_rate_hz's rule as the error.
Ticks rate_period(const Section& s, std::string_view key, double rate_hz);

/// Everything read in phase 1 that the cross-key rules of phase 3 need to point at.
struct Readers {
  Section root, campaign, scenario, start, wind, radar_imu, egi, gnss, record, dispersions;
  std::vector<Section> legs, waypoints, outages, gnss_events;
  Section filters_radar, filters_egi;
  bool explicit_legs = false;
  bool explicit_waypoints = false;
  std::string alt_key = "alt_ft";  ///< the altitude key the file used (or would use)
  std::vector<std::string> waypoint_alt_keys;  ///< the same per waypoint
};

/// The file's key of each Leg field (degrees where the struct has radians).
struct LegKey {
  const char* field;
  const char* file_key;
};
inline constexpr LegKey kLegKeys[] = {
    {"duration_s", "duration_s"},          {"heading_change_rad", "heading_change_deg"},
    {"turn_rate_rps", "turn_rate_dps"},    {"bank_rad", "bank_deg"},
    {"ramp_s", "ramp_s"},                  {"weave_amplitude_rad", "weave_amplitude_deg"},
    {"weave_period_s", "weave_period_s"},  {"wing_rock_bank_rad", "wing_rock_bank_deg"},
    {"wing_rock_period_s", "wing_rock_period_s"}, {"gamma_rad", "gamma_deg"},
    {"gamma_ramp_s", "gamma_ramp_s"},      {"speed_mps", "speed_mps"},
    {"speed_ramp_s", "speed_ramp_s"},
};

// ---- dispersions (campaign_read.cpp) --------------------------------------------------------

enum class Prefix { none, truth, filter };

/// Splits "truth." / "filter." off a target.
std::pair<Prefix, std::string_view> split_prefix(std::string_view target);

struct ParsedDispersion {
  Dispersion d;
  Prefix prefix = Prefix::none;
  std::string base;
};

// ---- phase 3 (campaign_checks.cpp) ----------------------------------------------------------

void check_scenario(Readers& rd, const toml::table& root, const std::string& file, ScenarioSpec& sc);
/// The models' own validation of the nominal sensors, mapped to the file's keys.
void check_models(const toml::table& root, const std::string& file, const SensorSpec& sn);
void check_rates(Readers& rd, const Campaign& c);
/// `[analysis]` against the record grid: each `attitude_at_s` a record epoch within the
/// nominal flight, in increasing order.
void check_analysis(Section& analysis, const Campaign& c);
/// `[[scenario.outages]]` against the flight and the EGI mode (outage_violation()).
void check_outages(Readers& rd, const Campaign& c);
/// `[[scenario.gnss_events]]` against the flight, the GNSS source and the EGI mode
/// (gnss_event_violation()).
void check_gnss_events(Readers& rd, const Campaign& c);
/// Phase 3 for a satellite GNSS receiver on a file's satellites: the flight must lie where
/// the files have data (else every epoch would be an outage).
void check_gnss_coverage(Readers& rd, const Campaign& c, const std::vector<ParsedDispersion>& parsed);
/// The nominal navigators, built as a run builds them: their own rules at the file's keys.
void check_navigators(const toml::table& root, const std::string& file, const Campaign& c);
/// `[limits]`: the truth samples per run and the memory one thread's campaign implies
/// (campaign_limits.cpp), at scenario.duration_s (or truth_rate_hz).
void check_limits(Readers& rd, const Campaign& c);
/// Phase 3 for dispersions: duplicates, numeric rules and the sampler's settings.
void check_dispersions(Readers& rd, const toml::table& root, const std::string& file,
                       const std::vector<ParsedDispersion>& parsed, const Campaign& c);

// ---- overrides (campaign_overrides.cpp) -----------------------------------------------------

/// Merges one `key.path=value` override into `root`. The value is TOML, or else a string.
void apply_override(toml::table& root, const std::string& text, std::size_t index);

// ---- satellite files (campaign_satellites.cpp) ----------------------------------------------

/// `sensors.gnss.constellation`: the built-in one, or a RINEX navigation / SP3 file; and
/// `sensors.gnss.truth_orbits`.
void load_constellation(Section& g, Campaign& c);

}  // namespace navmc::engine::campaign_detail
