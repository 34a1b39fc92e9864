/// @file campaign.cpp
/// The campaign-file parser (campaigns/README.md documents the format key by key), --set
/// overrides, the dispersion-target registry, applying one run's sample to the nominal
/// RunSetup, and the resolved campaign as text.
///
/// Reading happens in three phases, so that the most basic mistake is the one reported:
///  1. every key is read with its type and its own range (TableReader, toml_reader.hpp);
///  2. `finish()` reports any key that was never asked for (misspellings);
///  3. rules between keys: the trajectory's feasibility, rates that must divide each other,
///     the sampler's settings (a grid's combinations × repeats = runs).
/// Every error is a CampaignError at the offending value. Errors that models report as
/// ConfigError (field names in SI, e.g. "legs[1].bank_rad") are mapped back to the file's
/// key (scenario.legs[1].bank_deg) and keep the model's field and rule in the rule text.

#include "engine/campaign.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>

#include "aircraft/f16_trim.hpp"
#include "core/error.hpp"
#include "core/time.hpp"
#include "earth/earth.hpp"
#include "engine/toml_reader.hpp"
#include "gnss/broadcast.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sp3.hpp"
#include "imu/grades.hpp"

namespace navmc::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg_rad = aircraft::kDeg_rad;  ///< [rad] one degree
constexpr double kFt_m = 0.3048;                 ///< [m] one international foot (exact)
constexpr double kPpm = 1e-6;                    ///< [-] one part per million
/// [m] largest |component| of a lever arm: anything larger is a unit mistake (mm, inches).
constexpr double kMaxLeverArm_m = 1000.0;
/// [ns since 1970-01-01T00:00:00Z] the default epoch, 2021-02-23T00:00:00Z (the date behind
/// the paper case's seed 20210223; the kinematic truth does not depend on the epoch).
constexpr std::int64_t kDefaultEpoch_ns = 1'614'038'400LL * kTicksPerSecond;

const std::vector<std::string> kSamplingNames = {"monte_carlo", "latin_hypercube", "grid"};
const std::vector<std::string> kTruthNames = {"kinematic", "aircraft_6dof"};
const std::vector<std::string> kRouteNames = {"paper_weave_north", "closure_2g", "legs"};
const std::vector<std::string> kSixDofRouteNames = {"paper_route", "waypoints"};
/// [s] the 6-DOF truth's default duration: the paper's 100 s (its routes have no length of
/// their own: the autopilot flies on after the last waypoint).
constexpr double kSixDofDefaultDuration_s = 100.0;
const std::vector<std::string> kHeadingNames = {"hold", "turn", "weave"};
const std::vector<std::string> kEgiModeNames = {"statistical", "loosely_coupled"};
const std::vector<std::string> kGnssSourceNames = {"satellites", "gauss_markov"};
const std::vector<std::string> kGnssErrorNames = {"paper", "sps_l1", "dual_frequency", "error_free"};
const std::vector<std::string> kOscillatorNames = {"tcxo", "ocxo", "rubidium"};
/// The distribution kinds as the file spells them, in Distribution::Kind order.
const std::vector<std::string> kKindNames = {"fixed",     "uniform", "normal",       "truncated_normal",
                                             "lognormal", "choice",  "uniform_time", "grid"};

// ---- text --------------------------------------------------------------------------------

/// Shortest text that reads back to the same double; TOML's inf/nan spellings.
std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string vec_text(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ", ";
    s += num(v[i]);
  }
  s += ']';
  return s;
}
std::string vec_text(const Vec3& v) { return vec_text(std::vector<double>{v[0], v[1], v[2]}); }

/// A figure for a comment (6 significant digits): the value itself is printed in full.
std::string note(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + '"';
}
std::string list_text(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}
std::string type_name(const toml::node& n) {
  std::ostringstream os;
  os << n.type();
  return os.str();
}

// ---- key paths -----------------------------------------------------------------------------

bool is_bare_key(std::string_view key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

/// A key as toml_reader writes it in a key path: bare if it can be, else quoted.
std::string key_text(std::string_view key) {
  return is_bare_key(key) ? std::string(key) : quoted(std::string(key));
}
std::string join_path(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? key_text(key) : prefix + '.' + key_text(key);
}

/// One step of a key path: a key, or an [index] into an array.
struct PathPart {
  std::string key;
  std::size_t index = 0;
  bool is_index = false;
};

/// Splits a key path as toml_reader writes it (`a.b`, `"x.y".c`, `legs[2].d`, `v[1]`).
/// Stops at the first malformed part (the parts before it are still useful).
std::vector<PathPart> split_key_path(std::string_view path) {
  std::vector<PathPart> parts;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string_view::npos) break;
      std::size_t index = 0;
      const auto r = std::from_chars(path.data() + i + 1, path.data() + close, index);
      if (r.ec != std::errc{} || r.ptr != path.data() + close) break;
      parts.push_back({"", index, true});
      i = close + 1;
    } else if (path[i] == '"') {
      std::string key;
      ++i;
      while (i < path.size() && path[i] != '"') {
        if (path[i] == '\\' && i + 1 < path.size()) ++i;
        key += path[i++];
      }
      if (i >= path.size()) break;
      ++i;  // closing quote
      parts.push_back({std::move(key), 0, false});
    } else {
      std::size_t end = i;
      while (end < path.size() && path[end] != '.' && path[end] != '[') ++end;
      parts.push_back({std::string(path.substr(i, end - i)), 0, false});
      i = end;
    }
  }
  return parts;
}

std::string path_text(const std::vector<PathPart>& parts, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    if (parts[i].is_index) {
      s += "[" + std::to_string(parts[i].index) + "]";
    } else {
      s = i == 0 ? key_text(parts[i].key) : s + "." + key_text(parts[i].key);
    }
  }
  return s;
}

/// The deepest node of `root` along `parts`, and how many parts lead to it.
std::pair<const toml::node*, std::size_t> resolve(const toml::table& root,
                                                   const std::vector<PathPart>& parts) {
  const toml::node* node = &root;
  std::size_t depth = 0;
  for (const PathPart& p : parts) {
    const toml::node* next = nullptr;
    if (p.is_index) {
      if (const auto* a = node->as_array(); a && p.index < a->size()) next = a->get(p.index);
    } else if (const auto* t = node->as_table()) {
      next = t->get(p.key);
    }
    if (!next) break;
    node = next;
    ++depth;
  }
  return {node, depth};
}

/// The file a node came from: the campaign file, or the `--set[i]` override that put it
/// there (toml++ keeps each node's source; the merge moves nodes, which keeps it).
std::string source_file(const toml::node& node, const std::string& fallback) {
  const auto& path = node.source().path;
  return path && !path->empty() ? *path : fallback;
}

/// The same error, naming the override (`--set[i]`) as the file when the value at its key
/// path came from one. TableReader writes one file name into every error; the nodes know
/// better.
CampaignError relocate(const CampaignError& e, const toml::table& root) {
  if (e.key_path().empty()) return e;
  const auto [node, depth] = resolve(root, split_key_path(e.key_path()));
  (void)depth;
  const std::string file = source_file(*node, e.file());
  if (file == e.file()) return e;
  return CampaignError(file, e.line(), e.column(), e.key_path(), e.rule());
}

/// A model's ConfigError about a field of the file, reported at the deepest existing node
/// along the field's key path: key path = that node's path, rule = the rest of the field
/// (if any), the value and the model's rule.
[[noreturn]] void fail_config(const toml::table& root, const std::string& file, const std::string& key_path,
                              const ConfigError& e) {
  const std::vector<PathPart> parts = split_key_path(key_path);
  const auto [node, depth] = resolve(root, parts);
  const std::string found = path_text(parts, depth);
  std::string rule;
  if (found == key_path || depth == 0) {
    rule = e.rule() + " (got " + e.value() + ")";
  } else {
    std::string rest = key_path.substr(found.size());
    if (!rest.empty() && rest.front() == '.') rest.erase(0, 1);
    rule = rest + " = " + e.value() + ": " + e.rule();
  }
  const toml::source_position at = node->source().begin;
  throw CampaignError(source_file(*node, file), at.line, at.column, depth == 0 ? key_path : found, rule);
}

// ---- time ----------------------------------------------------------------------------------

/// [ns since 1970-01-01T00:00:00Z] of an offset date-time; nullopt if it has no offset or
/// lies outside the 64-bit nanosecond clock (about 1677..2262).
std::optional<std::int64_t> utc_ns(const toml::date_time& dt) {
  if (!dt.offset) return std::nullopt;
  namespace chr = std::chrono;
  const chr::year_month_day ymd{chr::year{dt.date.year}, chr::month{dt.date.month}, chr::day{dt.date.day}};
  if (!ymd.ok()) return std::nullopt;
  const std::int64_t day = chr::sys_days{ymd}.time_since_epoch().count();
  const std::int64_t seconds = day * 86400 + dt.time.hour * 3600 + dt.time.minute * 60 + dt.time.second -
                               std::int64_t{dt.offset->minutes} * 60;
  std::int64_t ns = 0;
  if (__builtin_mul_overflow(seconds, kTicksPerSecond, &ns)) return std::nullopt;
  if (__builtin_add_overflow(ns, std::int64_t{dt.time.nanosecond}, &ns)) return std::nullopt;
  return ns;
}

/// An RFC 3339 date-time string (`2021-02-23T00:00:00Z`, `...T09:00:00+09:00`, fractional
/// seconds allowed), parsed by toml++'s date-time grammar; nullopt if it is not one.
std::optional<toml::date_time> parse_rfc3339(const std::string& s) {
  const bool plausible = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= '0' && c <= '9') || c == '-' || c == ':' || c == '.' || c == '+' || c == 'T' ||
           c == 't' || c == 'Z' || c == 'z' || c == ' ';
  });
  if (!plausible) return std::nullopt;
  try {
    const toml::table t = toml::parse("t = " + s);
    const toml::node* n = t.get("t");
    if (const auto* dt = n ? n->as_date_time() : nullptr) return dt->get();
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

// ---- reading -------------------------------------------------------------------------------

const toml::table& empty_table() {
  static const toml::table kEmpty;
  return kEmpty;
}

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

Vec3 to_vec(const std::array<double, 3>& a, double scale = 1.0) { return Vec3(a[0], a[1], a[2]) * scale; }
std::array<double, 3> to_arr(const Vec3& v, double scale = 1.0) { return {v[0] * scale, v[1] * scale, v[2] * scale}; }

/// An epoch: a TOML offset date-time or an RFC 3339 string.
std::int64_t read_epoch_node(const Section& s, const toml::node& n, const std::string& key_path) {
  std::optional<toml::date_time> dt;
  if (const auto* v = n.as_date_time()) {
    dt = v->get();
    if (!dt->offset) {
      s.fail_node(n, key_path, "must carry a UTC offset, e.g. 2021-02-23T00:00:00Z (a local date-time is ambiguous)");
    }
  } else if (const auto* str = n.as_string()) {
    dt = parse_rfc3339(str->get());
    if (!dt || !dt->offset) {
      s.fail_node(n, key_path,
                  "must be an RFC 3339 date-time with a UTC offset, e.g. \"2021-02-23T00:00:00Z\" (got \"" +
                      str->get() + "\")");
    }
  } else {
    s.fail_node(n, key_path, "must be a date-time such as 2021-02-23T00:00:00Z (got " + type_name(n) + ")");
  }
  const std::optional<std::int64_t> ns = utc_ns(*dt);
  if (!ns) s.fail_node(n, key_path, "is outside the 64-bit nanosecond clock (years 1678 to 2261)");
  return *ns;
}

/// A correlation time: a number >= 0, or TOML's inf / the string "inf" (a constant per run).
double read_tau(Section& s, std::string_view key, double fallback) {
  const toml::node* n = s.node(key);
  if (!n) return s.r.number(key, fallback);
  if (const auto* f = n->as_floating_point(); f && std::isinf(f->get()) && f->get() > 0) {
    s.mark(key);
    return kInf;
  }
  if (n->is_string()) {
    s.r.choice(key, {"inf"});
    return kInf;
  }
  return s.r.number(key, Range::non_negative());
}

/// The period of a rate key, with period_from_rate_hz's rule as the error.
Ticks rate_period(const Section& s, std::string_view key, double rate_hz) {
  try {
    return period_from_rate_hz(rate_hz, std::string(key));
  } catch (const ConfigError& e) {
    s.fail(key, e.rule() + " (got " + e.value() + ")");
  }
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const imu::GradePreset& p : imu::grade_presets()) names.push_back(p.name);
  return names;
}

const std::vector<std::string> kVibrationNames = {"off", "nose"};

void read_imu(Section s, ImuSpec& imu) {
  imu.grade = s.r.choice("grade", preset_names(), imu.grade);
  imu.misalignment = s.r.boolean("misalignment", imu.misalignment);
}

/// Everything read in phase 1 that the cross-key rules of phase 3 need to point at.
struct Readers {
  Section root, campaign, scenario, start, wind, radar_imu, egi, gnss, record, dispersions;
  std::vector<Section> legs, waypoints;
  Section filters_radar, filters_egi;
  bool explicit_legs = false;
  bool explicit_waypoints = false;
  std::string alt_key = "alt_ft";  ///< the altitude key the file used (or would use)
  std::vector<std::string> waypoint_alt_keys;  ///< the same per waypoint
};

/// The altitude of a start or a waypoint: `alt_ft` or `alt_m` (not both); `required` makes
/// alt_ft the missing key's name when neither is given.
void read_alt(Section& s, double& h_m, std::string& alt_key, bool required) {
  if (s.has("alt_ft") && s.has("alt_m")) s.fail("alt_m", "give the altitude once: alt_ft or alt_m, not both");
  if (s.has("alt_m")) {
    h_m = s.r.number("alt_m");
    alt_key = "alt_m";
  } else if (s.has("alt_ft") || required) {
    h_m = s.r.number("alt_ft") * kFt_m;
    alt_key = "alt_ft";
  }
  for (const char* k : {"alt_ft", "alt_m"}) (void)s.r.number(k, 0.0);  // known here
}

/// `[scenario.start]` of either truth. The kinematic start's speed is over the ground
/// (`speed_mps`), the 6-DOF start's is the true airspeed it trims at (`airspeed_mps`); each
/// rejects the other's. `heading_deg` is the ground track for both (the 6-DOF body heading
/// differs from it by the wind-correction angle).
void read_start(Section& s, ScenarioSpec& sc, std::string& alt_key) {
  const bool six = sc.is_six_dof();
  if (six && s.has("speed_mps")) {
    s.fail("speed_mps", "is the kinematic truth's speed over the ground; the 6-DOF start (truth = \"aircraft_6dof\") "
                        "takes airspeed_mps, the true airspeed it is trimmed at");
  }
  if (!six && s.has("airspeed_mps")) {
    s.fail("airspeed_mps", "is used with truth = \"aircraft_6dof\" only (the kinematic start takes speed_mps, "
                           "the speed over the ground)");
  }
  earth::Lla& pos = six ? sc.six_dof.flight.start.pos : sc.trajectory.start.pos;
  double& heading = six ? sc.six_dof.flight.start.course_rad : sc.trajectory.start.heading_rad;
  double& gamma = six ? sc.six_dof.flight.start.gamma_rad : sc.trajectory.start.gamma_rad;
  if (s.has("lat_deg")) pos.lat = s.r.number("lat_deg", Range::in_range(-90.0, 90.0)) * kDeg_rad;
  if (s.has("lon_deg")) pos.lon = s.r.number("lon_deg", Range::in_range(-180.0, 180.0)) * kDeg_rad;
  read_alt(s, pos.h, alt_key, false);
  if (s.has("heading_deg")) heading = s.r.number("heading_deg", Range::in_range(-360.0, 360.0)) * kDeg_rad;
  const char* speed_key = six ? "airspeed_mps" : "speed_mps";
  double& speed = six ? sc.six_dof.flight.start.airspeed_mps : sc.trajectory.start.speed_mps;
  if (s.has(speed_key)) speed = s.r.number(speed_key, Range::positive());
  if (s.has("gamma_deg")) gamma = s.r.number("gamma_deg", Range::in_range(-90.0, 90.0)) * kDeg_rad;
  // Mark the keys asked even when absent, so that finish() lists them as known here.
  for (const char* k : {"lat_deg", "lon_deg", "heading_deg", speed_key, "gamma_deg"}) (void)s.r.number(k, 0.0);
}

/// One `[[scenario.waypoints]]` table (every key required).
aircraft::Waypoint read_waypoint(Section& s, std::string& alt_key) {
  aircraft::Waypoint w;
  w.pos.lat = s.r.number("lat_deg", Range::in_range(-90.0, 90.0)) * kDeg_rad;
  w.pos.lon = s.r.number("lon_deg", Range::in_range(-180.0, 180.0)) * kDeg_rad;
  read_alt(s, w.pos.h, alt_key, true);
  w.airspeed_mps = s.r.number("airspeed_mps", Range::positive());
  return w;
}

/// The file's key of each Leg field (degrees where the struct has radians).
struct LegKey {
  const char* field;
  const char* file_key;
};
constexpr LegKey kLegKeys[] = {
    {"duration_s", "duration_s"},          {"heading_change_rad", "heading_change_deg"},
    {"turn_rate_rps", "turn_rate_dps"},    {"bank_rad", "bank_deg"},
    {"ramp_s", "ramp_s"},                  {"weave_amplitude_rad", "weave_amplitude_deg"},
    {"weave_period_s", "weave_period_s"},  {"gamma_rad", "gamma_deg"},
    {"gamma_ramp_s", "gamma_ramp_s"},      {"speed_mps", "speed_mps"},
    {"speed_ramp_s", "speed_ramp_s"},
};

aircraft::Leg read_leg(Section& s) {
  aircraft::Leg L;
  const std::string heading = s.r.choice("heading", kHeadingNames, "hold");
  L.heading = heading == "turn"    ? aircraft::HeadingManeuver::turn
              : heading == "weave" ? aircraft::HeadingManeuver::weave
                                   : aircraft::HeadingManeuver::hold;
  L.duration_s = s.r.number("duration_s", 0.0, Range::non_negative());
  // Keys of another maneuver are mistakes, not silently ignored settings.
  const auto only = [&](const char* key, bool used, const char* rule) {
    if (s.has(key) && !used) s.fail(key, rule);
  };
  const bool turn = L.heading == aircraft::HeadingManeuver::turn;
  const bool weave = L.heading == aircraft::HeadingManeuver::weave;
  for (const char* k : {"heading_change_deg", "turn_rate_dps", "bank_deg", "ramp_s"}) {
    only(k, turn, "is used by heading = \"turn\" legs only");
  }
  for (const char* k : {"weave_amplitude_deg", "weave_period_s"}) {
    only(k, weave, "is used by heading = \"weave\" legs only");
  }
  only("gamma_ramp_s", s.has("gamma_deg"), "is used with gamma_deg only");
  only("speed_ramp_s", s.has("speed_mps"), "is used with speed_mps only");

  L.heading_change_rad = s.r.number("heading_change_deg", 0.0) * kDeg_rad;
  if (s.has("turn_rate_dps")) L.turn_rate_rps = s.r.number("turn_rate_dps", Range::positive()) * kDeg_rad;
  if (s.has("bank_deg")) L.bank_rad = s.r.number("bank_deg", Range::positive()) * kDeg_rad;
  L.ramp_s = s.r.number("ramp_s", L.ramp_s, Range::positive());
  L.weave_amplitude_rad = s.r.number("weave_amplitude_deg", 0.0) * kDeg_rad;
  L.weave_period_s = s.r.number("weave_period_s", 0.0, Range::positive());
  if (s.has("gamma_deg")) L.gamma_rad = s.r.number("gamma_deg", Range::in_range(-90.0, 90.0)) * kDeg_rad;
  L.gamma_ramp_s = s.r.number("gamma_ramp_s", 0.0, Range::non_negative());
  if (s.has("speed_mps")) L.speed_mps = s.r.number("speed_mps", Range::positive());
  L.speed_ramp_s = s.r.number("speed_ramp_s", 0.0, Range::non_negative());
  for (const char* k : {"turn_rate_dps", "bank_deg", "gamma_deg", "speed_mps"}) (void)s.r.number(k, 0.0);
  return L;
}

/// `[scenario.wind]` and the airframe keys of the 6-DOF truth.
void read_six_dof(Readers& rd, ScenarioSpec& sc) {
  Section& s = rd.scenario;
  SixDofSpec& d = sc.six_dof;
  d.flight.dynamics_rate_hz = s.r.number("dynamics_rate_hz", d.flight.dynamics_rate_hz, Range::positive());
  (void)rate_period(s, "dynamics_rate_hz", d.flight.dynamics_rate_hz);
  d.flight.integration_substeps =
      static_cast<int>(s.r.integer("integration_substeps", d.flight.integration_substeps, Range::in_range(1, 16)));
  d.flight.params.xcg = s.r.number("xcg", d.flight.params.xcg, Range::in_range(0.0, 1.0));
  rd.wind = s.sub("wind");
  Section& w = rd.wind;
  d.wind_speed_mps = w.r.number("speed_mps", 0.0, Range::non_negative());
  d.wind_from_rad = w.r.number("from_deg", 0.0, Range::in_range(-360.0, 360.0)) * kDeg_rad;
  aircraft::DrydenConfig& t = d.flight.wind.turbulence;
  const std::string level = w.r.choice("turbulence", turbulence_level_names(), "off");
  t.level = static_cast<aircraft::DrydenConfig::Level>(
      std::find(turbulence_level_names().begin(), turbulence_level_names().end(), level) -
      turbulence_level_names().begin());
  const std::string spec = w.r.choice("turbulence_spec", turbulence_spec_names(), "mil_f_8785c");
  t.spec = spec == "mil_hdbk_1797" ? aircraft::DrydenConfig::Spec::mil_hdbk_1797
                                   : aircraft::DrydenConfig::Spec::mil_f_8785c;
  d.flight.wind.ground_height_m = w.r.number("ground_height_m", 0.0);
}

void read_scenario(Readers& rd, ScenarioSpec& sc) {
  Section& s = rd.scenario;
  sc.truth = s.r.choice("truth", kTruthNames, sc.truth);
  const bool six = sc.is_six_dof();
  const std::vector<std::string>& routes = six ? kSixDofRouteNames : kRouteNames;
  std::vector<std::string> all_routes = kRouteNames;
  all_routes.insert(all_routes.end(), kSixDofRouteNames.begin(), kSixDofRouteNames.end());
  sc.route = s.r.choice("route", all_routes, six ? "paper_route" : sc.route);
  if (std::find(routes.begin(), routes.end(), sc.route) == routes.end()) {
    s.fail("route", "\"" + sc.route + "\" is a route of truth = \"" + (six ? "kinematic" : "aircraft_6dof") +
                        "\"; truth = \"" + sc.truth + "\" flies: " + list_text(routes));
  }
  rd.explicit_legs = sc.route == "legs";
  rd.explicit_waypoints = sc.route == "waypoints";
  const bool explicit_route = rd.explicit_legs || rd.explicit_waypoints;

  // Keys of the other truth source are mistakes, not silently ignored settings.
  const auto six_dof_only = [&](const char* key, const std::string& why) {
    if (!six && s.has(key)) s.fail(key, "is used with truth = \"aircraft_6dof\" only (" + why + ")");
  };
  six_dof_only("waypoints", "the kinematic truth flies [[scenario.legs]]");
  six_dof_only("wind", "the kinematic truth moves relative to the Earth, through no air mass");
  six_dof_only("dynamics_rate_hz", "the autopilot's and the gusts' rate of the 6-DOF flight");
  six_dof_only("integration_substeps", "RK4 steps of the 6-DOF equations per dynamics step");
  six_dof_only("xcg", "the F-16's centre of gravity");
  if (six && s.has("legs")) {
    s.fail("legs",
           "is used with truth = \"kinematic\" only (the 6-DOF truth's autopilot flies [[scenario.waypoints]])");
  }

  if (sc.route == "paper_weave_north") sc.trajectory = aircraft::paper_weave_north();
  if (sc.route == "closure_2g") sc.trajectory = aircraft::closure_2g();
  if (six) {
    // The preset's start, route, airframe, autopilot and rates; explicit waypoints replace its route.
    sc.six_dof.flight = aircraft::paper_route();
    sc.six_dof.route_origin = sc.six_dof.flight.start;
    sc.six_dof.route_relative = !rd.explicit_waypoints;
    if (rd.explicit_waypoints) sc.six_dof.flight.route.clear();
  }

  if (explicit_route && !s.has("start")) {
    s.fail("start", six ? "is required with route = \"waypoints\" (lat_deg, lon_deg, alt_ft or alt_m, heading_deg, "
                          "airspeed_mps)"
                        : "is required with route = \"legs\" (lat_deg, lon_deg, alt_ft or alt_m, heading_deg, "
                          "speed_mps)");
  }
  rd.start = s.sub("start");
  if (explicit_route) {
    for (const char* k : {"lat_deg", "lon_deg", "heading_deg", six ? "airspeed_mps" : "speed_mps"}) {
      if (!rd.start.has(k)) (void)rd.start.r.number(k);  // "required key is missing"
    }
    if (!rd.start.has("alt_ft") && !rd.start.has("alt_m")) (void)rd.start.r.number("alt_ft");
  }
  read_start(rd.start, sc, rd.alt_key);

  if (!six && !rd.explicit_legs && s.has("legs")) {
    s.fail("legs", "is used with route = \"legs\" only (route = \"" + sc.route + "\" is a preset)");
  }
  if (rd.explicit_legs && !s.has("legs")) s.fail("legs", "is required with route = \"legs\": give [[scenario.legs]]");
  if (rd.explicit_legs) {
    rd.legs = s.subs("legs");
    sc.trajectory.legs.clear();
    for (Section& leg : rd.legs) sc.trajectory.legs.push_back(read_leg(leg));
  }
  if (six && !rd.explicit_waypoints && s.has("waypoints")) {
    s.fail("waypoints", "is used with route = \"waypoints\" only (route = \"" + sc.route + "\" is a preset)");
  }
  if (rd.explicit_waypoints && !s.has("waypoints")) {
    s.fail("waypoints", "is required with route = \"waypoints\": give [[scenario.waypoints]]");
  }
  if (rd.explicit_waypoints) {
    rd.waypoints = s.subs("waypoints");
    for (Section& w : rd.waypoints) {
      rd.waypoint_alt_keys.push_back("alt_ft");
      sc.six_dof.flight.route.push_back(read_waypoint(w, rd.waypoint_alt_keys.back()));
    }
  }

  sc.truth_rate_hz = s.r.number("truth_rate_hz", sc.truth_rate_hz, Range::positive());
  (void)rate_period(s, "truth_rate_hz", sc.truth_rate_hz);
  sc.duration_s = s.r.number("duration_s", 0.0, Range::positive());  // 0: the default, set in phase 3
  if (six) read_six_dof(rd, sc);

  sc.epoch_ns = kDefaultEpoch_ns;
  if (const toml::node* n = s.node("epoch")) {
    s.mark("epoch");
    sc.epoch_ns = read_epoch_node(s, *n, s.path("epoch"));
  } else {
    s.mark("epoch");
    (void)s.r.string("epoch", std::string{});
  }
}

void read_sensors(Readers& rd, SensorSpec& sn) {
  read_imu(rd.radar_imu, sn.radar_imu);
  sn.radar_lever_arm_m = to_vec(rd.radar_imu.r.vec3("lever_arm_m", to_arr(sn.radar_lever_arm_m),
                                                    Range::in_range(-kMaxLeverArm_m, kMaxLeverArm_m)));
  sn.radar_mount_rad = to_vec(rd.radar_imu.r.vec3("mount_deg", to_arr(sn.radar_mount_rad, 1.0 / kDeg_rad),
                                                  Range::in_range(-180.0, 180.0)),
                              kDeg_rad);
  sn.radar_vibration = rd.radar_imu.r.choice("vibration", kVibrationNames, sn.radar_vibration);

  Section& e = rd.egi;
  const std::string mode = e.r.choice("mode", kEgiModeNames, "statistical");
  sn.egi_mode = mode == "loosely_coupled" ? SensorSpec::EgiMode::loosely_coupled : SensorSpec::EgiMode::statistical;
  sn.egi.rate_hz = e.r.number("rate_hz", sn.egi.rate_hz, Range::positive());
  (void)rate_period(e, "rate_hz", sn.egi.rate_hz);
  sn.egi.sigma_pos_m = to_vec(e.r.vec3("sigma_pos_m", to_arr(sn.egi.sigma_pos_m), Range::non_negative()));
  sn.egi.sigma_vel_mps = to_vec(e.r.vec3("sigma_vel_mps", to_arr(sn.egi.sigma_vel_mps), Range::non_negative()));
  sn.egi.sigma_att_rad =
      to_vec(e.r.vec3("sigma_att_deg", to_arr(sn.egi.sigma_att_rad, 1.0 / kDeg_rad), Range::non_negative()), kDeg_rad);
  sn.egi.tau_s = read_tau(e, "tau_s", sn.egi.tau_s);

  Section& g = rd.gnss;
  sn.gnss.rate_hz = g.r.number("rate_hz", sn.gnss.rate_hz, Range::positive());
  (void)rate_period(g, "rate_hz", sn.gnss.rate_hz);
  sn.gnss.sigma_pos_m = to_vec(g.r.vec3("sigma_pos_m", to_arr(sn.gnss.sigma_pos_m), Range::non_negative()));
  sn.gnss.sigma_vel_mps = to_vec(g.r.vec3("sigma_vel_mps", to_arr(sn.gnss.sigma_vel_mps), Range::non_negative()));
  sn.gnss.tau_pos_s = read_tau(g, "tau_pos_s", sn.gnss.tau_pos_s);
  sn.gnss.tau_vel_s = read_tau(g, "tau_vel_s", sn.gnss.tau_vel_s);
  sn.antenna_lever_arm_m = to_vec(g.r.vec3("antenna_lever_arm_m", to_arr(sn.antenna_lever_arm_m),
                                           Range::in_range(-kMaxLeverArm_m, kMaxLeverArm_m)));

  // The satellite receiver: a budget preset, then any field of it.
  sn.gnss_source = g.r.choice("source", kGnssSourceNames, "satellites") == "gauss_markov"
                       ? SensorSpec::GnssSource::gauss_markov
                       : SensorSpec::GnssSource::satellites;
  sn.gnss_errors = g.r.choice("errors", kGnssErrorNames, sn.gnss_errors);
  gnss::GnssErrorBudget& b = sn.receiver.errors;
  b = gnss::GnssErrorBudget::preset(sn.gnss_errors);
  b.pr_markov_sigma_m = g.r.number("pr_markov_sigma_m", b.pr_markov_sigma_m, Range::non_negative());
  b.pr_markov_tau_s = read_tau(g, "pr_markov_tau_s", b.pr_markov_tau_s);
  b.pr_noise_sigma_m = g.r.number("pr_noise_sigma_m", b.pr_noise_sigma_m, Range::non_negative());
  b.multipath_sigma_m = g.r.number("multipath_sigma_m", b.multipath_sigma_m, Range::non_negative());
  b.multipath_tau_s = read_tau(g, "multipath_tau_s", b.multipath_tau_s);
  b.prr_common_sigma_mps = g.r.number("prr_common_sigma_mps", b.prr_common_sigma_mps, Range::non_negative());
  b.prr_common_tau_s = read_tau(g, "prr_common_tau_s", b.prr_common_tau_s);
  b.prr_sat_sigma_mps = g.r.number("prr_sat_sigma_mps", b.prr_sat_sigma_mps, Range::non_negative());
  sn.receiver.mask_rad = g.r.number("mask_deg", sn.receiver.mask_rad / kDeg_rad, Range::in_range(0.0, 89.0)) * kDeg_rad;
  sn.oscillator = g.r.choice("oscillator", kOscillatorNames, sn.oscillator);
  sn.receiver.clock = gnss::ReceiverClockConfig::preset(sn.oscillator);
  sn.receiver.ionosphere = g.r.boolean("ionosphere", sn.receiver.ionosphere);
  sn.receiver.troposphere = g.r.boolean("troposphere", sn.receiver.troposphere);
  sn.correct_ionosphere = g.r.boolean("correct_ionosphere", sn.correct_ionosphere);
  sn.correct_troposphere = g.r.boolean("correct_troposphere", sn.correct_troposphere);
}

/// A RINEX navigation or SP3 file named by `key` of `g` (relative to the campaign file).
std::shared_ptr<const gnss::SatelliteSource> load_satellite_file(Section& g, const std::string& key,
                                                                 const std::string& name, const std::string& campaign_file,
                                                                 bool sp3_only) {
  std::filesystem::path path(name);
  if (path.is_relative()) path = std::filesystem::path(campaign_file).parent_path() / path;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    g.fail(key, "cannot open " + path.string() +
                    (sp3_only ? " (an SP3 file)" : " (\"builtin\", or a RINEX navigation or SP3 file)"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::shared_ptr<const gnss::SatelliteSource> out;
  try {
    const std::string t = text.str();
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
  c.true_satellites = c.truth_orbits.empty() ? c.satellites
                                             : load_satellite_file(g, "truth_orbits", c.truth_orbits, c.file, true);
}

void read_filter(Section& s, FilterSpec& f, bool radar) {
  f.covariance_rate_hz = s.r.number("covariance_rate_hz", f.covariance_rate_hz, Range::positive());
  (void)rate_period(s, "covariance_rate_hz", f.covariance_rate_hz);
  f.process_noise_scale = s.r.number("process_noise_scale", f.process_noise_scale, Range::positive());
  f.r_inflation = s.r.number("r_inflation", f.r_inflation, Range::positive());
  if (radar) f.use_attitude = s.r.boolean("use_attitude", f.use_attitude);
  f.init_sigma_pos_m = to_vec(s.r.vec3("init_sigma_pos_m", to_arr(f.init_sigma_pos_m), Range::positive()));
  f.init_sigma_vel_mps = to_vec(s.r.vec3("init_sigma_vel_mps", to_arr(f.init_sigma_vel_mps), Range::positive()));
  f.init_sigma_att_rad =
      to_vec(s.r.vec3("init_sigma_att_deg", to_arr(f.init_sigma_att_rad, 1.0 / kDeg_rad), Range::positive()),
             kDeg_rad);
  f.gate_probability = s.r.number("gate_probability", f.gate_probability, Range::non_negative());
  // nav::InsFilterConfig's rule: the gate is a small tail probability.
  if (!(f.gate_probability < 0.5)) {
    s.fail("gate_probability", "must be in [0, 0.5) (0 = no gate) (got " + num(f.gate_probability) + ")");
  }
}

// ---- dispersions ----------------------------------------------------------------------------

enum class Prefix { none, truth, filter };

/// Splits "truth." / "filter." off a target.
std::pair<Prefix, std::string_view> split_prefix(std::string_view target) {
  if (target.starts_with("truth.")) return {Prefix::truth, target.substr(6)};
  if (target.starts_with("filter.")) return {Prefix::filter, target.substr(7)};
  return {Prefix::none, target};
}

const TargetInfo* find_base(std::string_view base) {
  for (const TargetInfo& t : dispersion_targets()) {
    if (t.target == base) return &t;
  }
  return nullptr;
}

/// A distribution parameter: one number (a scalar target, or broadcast to every component
/// of a vec3 target) or one per component.
struct Param {
  std::array<double, 3> v{};
  bool vector = false;
};

Param read_param(Section& s, std::string_view key, TargetKind kind, std::optional<double> fallback = std::nullopt) {
  const toml::node* n = s.node(key);
  if (!n && fallback) {
    (void)s.r.number(key, 0.0);
    return Param{{*fallback, *fallback, *fallback}, false};
  }
  if (kind == TargetKind::vec3 && n && n->is_array()) return Param{s.r.vec3(key), true};
  if (kind == TargetKind::vec3 && n && !n->is_number()) {
    s.fail(key, "must be a number or an array of 3 numbers (got " + type_name(*n) + ")");
  }
  const double x = s.r.number(key);
  return Param{{x, x, x}, false};
}

/// The text of the kinds for "needs one of".
std::string kinds_text() { return list_text(kKindNames); }

struct ParsedDispersion {
  Dispersion d;
  Prefix prefix = Prefix::none;
  std::string base;
};

/// Reads one [dispersions] entry (phase 1: types, kinds against the target, options).
ParsedDispersion read_dispersion(Section& ds, const std::string& target, SamplingMethod sampling,
                                 const std::string& truth) {
  const auto [prefix, base_view] = split_prefix(target);
  const std::string base(base_view);
  const TargetInfo* info = find_base(base);
  if (!info) {
    std::vector<std::string> known;
    for (const TargetInfo& t : dispersion_targets()) known.push_back(t.target);
    ds.fail(target, "unknown dispersion target (known: " + list_text(known) +
                        "; sensors.* also as truth.sensors.* or filter.sensors.*)");
  }
  if (!info->truth_only.empty() && info->truth_only != truth) {
    ds.fail(target, "applies to truth = \"" + info->truth_only + "\" only (this campaign's scenario.truth is \"" +
                        truth + "\")");
  }
  if (prefix != Prefix::none && !info->prefixable) {
    ds.fail(target, "takes no truth./filter. prefix: only sensors.* targets have a truth and a filter side (\"" +
                        base + "\" is a " + (base.starts_with("scenario.") ? "world" : "filter") + " setting)");
  }
  Section s = ds.sub(target);

  std::vector<std::string> kinds;
  for (const std::string& k : s.r.keys()) {
    if (std::find(kKindNames.begin(), kKindNames.end(), k) != kKindNames.end()) kinds.push_back(k);
  }
  if (kinds.empty()) ds.fail(target, "needs one distribution: " + kinds_text());
  if (kinds.size() > 1) s.fail(kinds[1], "one distribution per dispersion (also has " + kinds[0] + ")");
  const std::string kind = kinds[0];
  for (const std::string& k : kKindNames) {
    if (k != kind) (void)s.r.number(k, 0.0);  // known here, for finish()'s list
  }

  const auto fail_kind = [&](const std::string& rule) { ds.fail(target, rule); };
  switch (info->kind) {
    case TargetKind::preset:
      if (kind != "choice") fail_kind("choice is the only dispersion for a preset target (got " + kind + ")");
      break;
    case TargetKind::time:
      if (kind != "uniform_time") fail_kind("uniform_time is the only dispersion for a time target (got " + kind + ")");
      break;
    case TargetKind::number:
    case TargetKind::vec3: {
      const char* what = info->kind == TargetKind::vec3 ? "a vec3" : "a number";
      if (kind == "choice") fail_kind(std::string("choice is for preset targets only (") + base + " is " + what + ")");
      if (kind == "uniform_time") {
        fail_kind(std::string("uniform_time is for time targets only (") + base + " is " + what + ")");
      }
      if (kind == "grid" && info->kind == TargetKind::vec3) {
        fail_kind("grid is for number targets only: a vec3 target has no single list of values (give its "
                  "nominal vector in its section, or disperse it with a numeric distribution)");
      }
      break;
    }
  }
  if (sampling == SamplingMethod::grid && kind != "grid" && kind != "fixed") {
    fail_kind("grid sampling takes grid and fixed dispersions only (got " + kind + ")");
  }
  if (sampling == SamplingMethod::grid && kind == "fixed" && info->kind == TargetKind::vec3) {
    fail_kind("grid sampling cannot hold a fixed vec3 (a grid value is scalar): set the vector in its section instead");
  }

  // Keys besides the kind.
  const bool vec = info->kind == TargetKind::vec3;
  if (s.has("per_axis") && !vec) s.fail("per_axis", "is for vec3 targets only");
  if (s.has("weights") && kind != "choice") s.fail("weights", "is used with choice only");
  ParsedDispersion out;
  out.prefix = prefix;
  out.base = base;
  Dispersion& d = out.d;
  d.target = target;
  d.components = vec ? 3 : 1;
  d.per_axis = vec ? s.r.boolean("per_axis", true) : false;

  // One distribution per component from the parameters (scalars broadcast).
  bool per_component = false;
  std::array<Distribution, 3> dist;
  const auto set = [&](const std::vector<Param>& params, auto make) {
    for (const Param& p : params) per_component = per_component || p.vector;
    for (int c = 0; c < 3; ++c) dist[c] = make(c);
  };

  if (kind == "fixed") {
    const Param x = read_param(s, "fixed", info->kind);
    set({x}, [&](int c) { return Distribution(Fixed{x.v[c]}); });
    if (sampling == SamplingMethod::grid) {
      dist[0] = GridValues{{x.v[0]}};  // a one-point grid: the same value in every run
    }
  } else if (kind == "uniform") {
    const toml::node* n = s.node("uniform");
    Param lo, hi;
    if (n->is_array()) {
      const std::vector<double> v = s.r.numbers("uniform");
      if (v.size() != 2) s.fail("uniform", "must be [lo, hi] (got " + std::to_string(v.size()) + " elements)");
      lo = Param{{v[0], v[0], v[0]}, false};
      hi = Param{{v[1], v[1], v[1]}, false};
    } else {
      if (!n->is_table()) s.fail("uniform", "must be [lo, hi] or { lo = ..., hi = ... } (got " + type_name(*n) + ")");
      Section u = s.sub("uniform");
      lo = read_param(u, "lo", info->kind);
      hi = read_param(u, "hi", info->kind);
      for (int c = 0; c < (vec ? 3 : 1); ++c) {
        if (!(lo.v[c] < hi.v[c])) {
          u.fail("hi", "must be greater than lo (component " + std::to_string(c) + ": lo = " + num(lo.v[c]) +
                           ", hi = " + num(hi.v[c]) + ")");
        }
      }
    }
    set({lo, hi}, [&](int c) { return Distribution(Uniform{lo.v[c], hi.v[c]}); });
  } else if (kind == "normal") {
    Section p = s.sub("normal");
    const Param mean = read_param(p, "mean", info->kind), sigma = read_param(p, "sigma", info->kind);
    set({mean, sigma}, [&](int c) { return Distribution(Normal{mean.v[c], sigma.v[c]}); });
  } else if (kind == "truncated_normal") {
    Section p = s.sub("truncated_normal");
    const Param mean = read_param(p, "mean", info->kind), sigma = read_param(p, "sigma", info->kind);
    const Param lo = read_param(p, "lo", info->kind, -kInf), hi = read_param(p, "hi", info->kind, kInf);
    set({mean, sigma, lo, hi},
        [&](int c) { return Distribution(TruncatedNormal{mean.v[c], sigma.v[c], lo.v[c], hi.v[c]}); });
  } else if (kind == "lognormal") {
    Section p = s.sub("lognormal");
    const Param mu = read_param(p, "mu", info->kind), sigma = read_param(p, "sigma", info->kind);
    set({mu, sigma}, [&](int c) { return Distribution(LogNormal{mu.v[c], sigma.v[c]}); });
  } else if (kind == "choice") {
    const toml::node* n = s.node("choice");
    s.mark("choice");
    const auto* arr = n->as_array();
    if (!arr) s.fail("choice", "must be an array of option names (got " + type_name(*n) + ")");
    Choice ch;
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const toml::node& e = *arr->get(k);
      const std::string epath = s.path("choice") + "[" + std::to_string(k) + "]";
      if (!e.is_string()) s.fail_node(e, epath, "must be a string (got " + type_name(e) + ")");
      const std::string& option = e.as_string()->get();
      if (std::find(info->options.begin(), info->options.end(), option) == info->options.end()) {
        s.fail_node(e, epath, "must be one of: " + list_text(info->options) + " (got \"" + option + "\")");
      }
      if (std::find(ch.options.begin(), ch.options.end(), option) != ch.options.end()) {
        s.fail_node(e, epath, "lists \"" + option + "\" twice (use weights to favour an option)");
      }
      ch.options.push_back(option);
    }
    ch.weights = s.r.numbers("weights", std::vector<double>(ch.options.size(), 1.0));
    dist[0] = std::move(ch);
  } else if (kind == "uniform_time") {
    const toml::node* n = s.node("uniform_time");
    s.mark("uniform_time");
    const auto* arr = n->as_array();
    if (!arr || arr->size() != 2) {
      s.fail("uniform_time", "must be [t0, t1], two date-times (got " +
                                 (arr ? std::to_string(arr->size()) + " elements" : type_name(*n)) + ")");
    }
    const std::int64_t t0 = read_epoch_node(s, *arr->get(0), s.path("uniform_time") + "[0]");
    const std::int64_t t1 = read_epoch_node(s, *arr->get(1), s.path("uniform_time") + "[1]");
    if (!(t0 < t1)) {
      s.fail_node(*arr->get(1), s.path("uniform_time") + "[1]",
                  "must be later than uniform_time[0] = " + format_epoch_utc(t0) + " (got " +
                      format_epoch_utc(t1) + ")");
    }
    dist[0] = UniformTime{t0, t1};
  } else {  // grid
    dist[0] = GridValues{s.r.numbers("grid")};
  }

  if (per_component) {
    d.per_component.assign(dist.begin(), dist.end());
  }
  d.dist = dist[0];
  return out;
}

// ---- phase 3: rules between keys --------------------------------------------------------------

/// Maps a ConfigError of the kinematic trajectory to the file's key.
[[noreturn]] void trajectory_error(Readers& rd, const ConfigError& e) {
  const std::string& f = e.field();
  const std::string detail = e.rule() + " (" + f + " = " + e.value() + ")";
  if (f.starts_with("legs[") && rd.explicit_legs) {
    const std::size_t close = f.find(']');
    std::size_t i = 0;
    const auto r = std::from_chars(f.data() + 5, f.data() + close, i);
    if (r.ec == std::errc{} && close != std::string::npos && i < rd.legs.size()) {
      const std::string name = close + 2 <= f.size() ? f.substr(close + 2) : "";
      for (const LegKey& k : kLegKeys) {
        if (name == k.field) rd.legs[i].fail(k.file_key, detail);
      }
      rd.legs[i].fail("heading", detail);
    }
  }
  if (f == "legs" && rd.explicit_legs) rd.scenario.fail("legs", detail);
  const std::pair<const char*, std::string> start_keys[] = {
      {"start.pos.lat", "lat_deg"},         {"start.pos.lon", "lon_deg"},     {"start.pos.h", rd.alt_key},
      {"start.heading_rad", "heading_deg"}, {"start.speed_mps", "speed_mps"}, {"start.gamma_rad", "gamma_deg"}};
  for (const auto& [field, key] : start_keys) {
    if (f == field) rd.start.fail(key, detail);
  }
  // A preset's own legs, or a model limit: the route is what the file chose.
  rd.scenario.fail("route", "the flight is not feasible: " + detail);
}

/// The file's key of a FlightConfig field (flight.hpp's validate() names), and whether the
/// file's unit differs from the model's SI one.
std::pair<std::string, bool> six_dof_key(const Readers& rd, const std::string& f) {
  const std::pair<const char*, std::string> start_keys[] = {
      {"start.pos.lat", "lat_deg"},        {"start.pos.lon", "lon_deg"},           {"start.pos.h", rd.alt_key},
      {"start.course_rad", "heading_deg"}, {"start.airspeed_mps", "airspeed_mps"}, {"start.gamma_rad", "gamma_deg"}};
  for (const auto& [field, key] : start_keys) {
    if (f == field) return {"scenario.start." + key, key != "airspeed_mps" && key != "alt_m"};
  }
  if (f.starts_with("route[")) {
    const std::size_t close = f.find(']');
    std::size_t i = 0;
    const auto r = std::from_chars(f.data() + 6, f.data() + std::min(close, f.size()), i);
    if (rd.explicit_waypoints && r.ec == std::errc{} && close != std::string::npos && i < rd.waypoints.size()) {
      const std::string name = close + 2 <= f.size() ? f.substr(close + 2) : "";
      const std::string at = "scenario.waypoints[" + std::to_string(i) + "].";
      if (name == "pos.lat") return {at + "lat_deg", true};
      if (name == "pos.lon") return {at + "lon_deg", true};
      if (name == "pos.h") return {at + rd.waypoint_alt_keys[i], rd.waypoint_alt_keys[i] != "alt_m"};
      if (name == "airspeed_mps") return {at + "airspeed_mps", false};
    }
    return {"scenario.route", false};
  }
  if (f == "route") return {rd.explicit_waypoints ? "scenario.waypoints" : "scenario.route", false};
  if (f == "wind.steady_n_mps") return {"scenario.wind.speed_mps", true};
  if (f == "wind.ground_height_m") return {"scenario.wind.ground_height_m", false};
  if (f.starts_with("dryden.")) return {"scenario.wind.turbulence", true};
  if (f == "xcg") return {"scenario.xcg", false};
  if (f == "dynamics_rate_hz") return {"scenario.dynamics_rate_hz", false};
  if (f == "integration_substeps") return {"scenario.integration_substeps", false};
  if (f == "truth_rate_hz") return {"scenario.truth_rate_hz", false};
  return {"scenario.truth", true};  // the preset airframe or autopilot: not set by the file
}

/// scenario.duration_s must be a whole number of `period` (of `rate_hz`, named `what`).
void check_whole_periods(Section& s, double duration_s, Ticks period, double rate_hz, const char* what) {
  Ticks duration = 0;
  try {
    duration = ticks_from_seconds(duration_s, "duration_s");
  } catch (const ConfigError& e) {
    s.fail("duration_s", e.rule() + " (got " + e.value() + ")");
  }
  if (duration % period != 0) {
    s.fail("duration_s", std::string("must be a whole number of ") + what + " (" + num(to_seconds(period)) +
                             " s at " + num(rate_hz) + " Hz) (got " + num(duration_s) + ")");
  }
}

/// Phase 3 of the 6-DOF truth: rates and duration, the model's validation of the flight,
/// and the trim at the start (an untrimmable start is the file's mistake, found here rather
/// than in every run).
void check_six_dof(Readers& rd, const toml::table& root, const std::string& file, ScenarioSpec& sc) {
  Section& s = rd.scenario;
  const double dyn_hz = sc.six_dof.flight.dynamics_rate_hz;
  const Ticks truth_period = period_from_rate_hz(sc.truth_rate_hz, "truth_rate_hz");
  const Ticks step = period_from_rate_hz(dyn_hz, "dynamics_rate_hz");
  if (step % truth_period != 0) {
    s.fail("dynamics_rate_hz", "must divide truth_rate_hz = " + num(sc.truth_rate_hz) +
                                   " Hz (the truth samples are the dense output of whole dynamics steps) (got " +
                                   num(dyn_hz) + ")");
  }
  if (sc.duration_s == 0.0) sc.duration_s = kSixDofDefaultDuration_s;
  check_whole_periods(s, sc.duration_s, step, dyn_hz, "dynamics steps");
  const aircraft::FlightConfig cfg = flight_config(sc);
  const auto fail_field = [&](const ConfigError& e) {
    const auto [key, si] = six_dof_key(rd, e.field());
    fail_config(root, file, key, si ? ConfigError(e.field(), e.field() + " = " + e.value() + " in SI", e.rule()) : e);
  };
  try {
    cfg.validate();
  } catch (const ConfigError& e) {
    fail_field(e);
  }
  try {
    (void)aircraft::trim_in_wind(cfg.start, cfg.wind.steady_n_mps, cfg.params);
  } catch (const aircraft::f16::TrimError& e) {
    fail_config(root, file, "scenario.start.airspeed_mps",
                ConfigError("start", "airspeed " + num(cfg.start.airspeed_mps) + " m/s at " + num(cfg.start.pos.h) +
                                         " m, xcg " + num(cfg.params.xcg),
                            std::string("the F-16 cannot be trimmed at this start: ") + e.what()));
  } catch (const ConfigError& e) {
    fail_field(e);
  }
}

void check_scenario(Readers& rd, const toml::table& root, const std::string& file, ScenarioSpec& sc) {
  if (sc.is_six_dof()) {
    check_six_dof(rd, root, file, sc);
    return;
  }
  Ticks length = 0;
  try {
    length = aircraft::KinematicTrajectory(sc.trajectory).duration();
  } catch (const ConfigError& e) {
    trajectory_error(rd, e);
  }
  const double length_s = to_seconds(length);
  Section& s = rd.scenario;
  const Ticks truth_period = period_from_rate_hz(sc.truth_rate_hz, "truth_rate_hz");
  if (sc.duration_s == 0.0) {
    sc.duration_s = length_s;
  } else if (sc.duration_s > length_s) {
    s.fail("duration_s", "must be <= the route's length " + num(length_s) + " s (got " + num(sc.duration_s) + ")");
  }
  check_whole_periods(s, sc.duration_s, truth_period, sc.truth_rate_hz, "truth periods");
}

/// `period` (of `key` in `s`) must be a whole multiple of `base` (the rate it must divide).
void require_divides(const Section& s, std::string_view key, Ticks period, Ticks base, const std::string& what) {
  if (period % base != 0) {
    s.fail(key, "must divide " + what + " (its period must be a whole number of " + num(to_seconds(base)) +
                    " s periods; got " + num(to_seconds(period)) + " s)");
  }
}

void check_rates(Readers& rd, const Campaign& c) {
  const RunSetup& n = c.nominal;
  const Ticks truth = period_from_rate_hz(n.scenario.truth_rate_hz, "truth_rate_hz");
  const std::string truth_rate = "truth_rate_hz = " + num(n.scenario.truth_rate_hz) + " Hz";
  const Ticks egi = period_from_rate_hz(n.truth.egi.rate_hz, "rate_hz");
  const Ticks gnss = period_from_rate_hz(n.truth.gnss.rate_hz, "rate_hz");
  const bool lc = n.truth.egi_mode == SensorSpec::EgiMode::loosely_coupled;
  require_divides(rd.egi, "rate_hz", egi, truth, truth_rate);
  if (lc) require_divides(rd.gnss, "rate_hz", gnss, truth, truth_rate);
  require_divides(rd.filters_radar, "covariance_rate_hz",
                  period_from_rate_hz(n.radar_filter.covariance_rate_hz, "covariance_rate_hz"), truth, truth_rate);
  require_divides(rd.filters_egi, "covariance_rate_hz",
                  period_from_rate_hz(n.egi_filter.covariance_rate_hz, "covariance_rate_hz"), truth, truth_rate);
  const Ticks record = period_from_rate_hz(c.record.timeseries_rate_hz, "timeseries_rate_hz");
  require_divides(rd.record, "timeseries_rate_hz", record, egi,
                  "the EGI rate sensors.egi.rate_hz = " + num(n.truth.egi.rate_hz) + " Hz (the radar filter's aiding)");
  if (lc) {
    require_divides(rd.record, "timeseries_rate_hz", record, gnss,
                    "the GNSS rate sensors.gnss.rate_hz = " + num(n.truth.gnss.rate_hz) +
                        " Hz (the loosely coupled EGI's aiding)");
  }
}

/// The models' own validation of the nominal sensors, mapped to the file's keys.
void check_models(const toml::table& root, const std::string& file, const SensorSpec& sn) {
  const auto mapped = [&](const ConfigError& e, const std::string& section,
                          std::initializer_list<std::pair<const char*, const char*>> names) {
    std::string field = e.field();
    for (const auto& [from, to] : names) {
      if (field.starts_with(from)) field = to + field.substr(std::string(from).size());
    }
    // A renamed field holds the value in SI: say so, with the model's field name.
    if (field != e.field()) {
      fail_config(root, file, section + "." + field,
                  ConfigError(e.field(), e.field() + " = " + e.value() + " in SI", e.rule()));
    }
    fail_config(root, file, section + "." + field, e);
  };
  try {
    sn.egi.validate();
  } catch (const ConfigError& e) {
    mapped(e, "sensors.egi", {{"sigma_att_rad", "sigma_att_deg"}});
  }
  try {
    sn.gnss.validate();
  } catch (const ConfigError& e) {
    mapped(e, "sensors.gnss", {});
  }
  try {
    sn.receiver.errors.validate();
  } catch (const ConfigError& e) {
    mapped(e, "sensors.gnss", {});
  }
}

/// Phase 3 for a satellite GNSS receiver on a file's satellites: the flight must lie where
/// the files have data (else every epoch would be an outage).
void check_gnss_coverage(Readers& rd, const Campaign& c, const std::vector<ParsedDispersion>& parsed) {
  const SensorSpec& t = c.nominal.truth;
  if (t.egi_mode != SensorSpec::EgiMode::loosely_coupled || t.gnss_source != SensorSpec::GnssSource::satellites) return;
  std::vector<std::int64_t> starts{c.nominal.scenario.epoch_ns};
  const ParsedDispersion* dispersed = nullptr;
  for (const ParsedDispersion& p : parsed) {
    if (p.base != "scenario.epoch") continue;
    dispersed = &p;
    if (const auto* u = std::get_if<UniformTime>(&p.d.dist.kind)) starts = {u->t0_ns, u->t1_ns - 1};
  }
  const std::int64_t duration = ticks_from_seconds(c.nominal.scenario.duration_s, "duration_s");
  for (const auto& [name, source] : {std::pair{std::string("constellation"), c.satellites},
                                     std::pair{std::string("truth_orbits"), c.true_satellites}}) {
    const std::optional<gnss::SatelliteSource::Span> span = source->coverage();
    if (!span) continue;
    for (const std::int64_t start : starts) {
      for (const std::int64_t utc : {start, start + duration}) {
        const gnss::GpsTime g = gnss::gps_from_utc(utc);
        if (g >= span->first && g <= span->last) continue;
        const std::string rule = "the flight at " + format_epoch_utc(utc) + " is outside the satellite data of sensors.gnss." +
                                 name + " (" + gnss::format_gpst(span->first) + " to " + gnss::format_gpst(span->last) +
                                 "): every GNSS epoch would be an outage; set the epoch within it";
        if (dispersed) rd.dispersions.fail(dispersed->d.target, rule);
        rd.scenario.fail("epoch", rule);
      }
    }
  }
}

/// Phase 3 for dispersions: duplicates, numeric rules and the sampler's settings.
void check_dispersions(Readers& rd, const toml::table& root, const std::string& file,
                       const std::vector<ParsedDispersion>& parsed, const Campaign& c) {
  for (std::size_t i = 0; i < parsed.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const ParsedDispersion &a = parsed[j], &b = parsed[i];
      if (a.base == b.base && (a.prefix == b.prefix || a.prefix == Prefix::none || b.prefix == Prefix::none)) {
        rd.dispersions.fail(b.d.target, "disperses the same setting as dispersions." + key_text(a.d.target) +
                                            " (a target may be dispersed once; truth. and filter. are separate sides)");
      }
    }
  }
  const auto field_error = [&](const ConfigError& e) {
    if (e.field() == "runs") fail_config(root, file, "campaign.runs", e);
    if (e.field() == "grid_repeats") fail_config(root, file, "campaign.grid_repeats", e);
    if (e.field().starts_with("dispersions")) fail_config(root, file, e.field(), e);
    fail_config(root, file, "campaign.sampling", e);
  };
  for (const ParsedDispersion& p : parsed) {
    try {
      p.d.validate();
    } catch (const ConfigError& e) {
      field_error(e);
    }
  }
  try {
    (void)make_sampler(c);
  } catch (const ConfigError& e) {
    field_error(e);
  }
}

// ---- overrides ------------------------------------------------------------------------------

/// Merges one `key.path=value` override into `root`. The value is TOML, or else a string.
void apply_override(toml::table& root, const std::string& text, std::size_t index) {
  const std::string source = "--set[" + std::to_string(index) + "]";
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) {
    throw CampaignError(source, 1, 1, "", "must be key.path=value (got \"" + text + "\")");
  }
  const auto trim = [](std::string s) {
    const auto ws = [](char c) { return c == ' ' || c == '\t'; };
    while (!s.empty() && ws(s.back())) s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && ws(s[b])) ++b;
    return s.substr(b);
  };
  const std::string key = trim(text.substr(0, eq));
  const std::string value = text.substr(eq + 1);
  std::vector<std::string> segments;
  for (std::size_t b = 0;;) {
    const std::size_t dot = key.find('.', b);
    segments.push_back(trim(key.substr(b, dot == std::string::npos ? std::string::npos : dot - b)));
    if (dot == std::string::npos) break;
    b = dot + 1;
  }
  for (const std::string& seg : segments) {
    if (!is_bare_key(seg)) {
      throw CampaignError(source, 1, 1, "",
                          "the key path must be bare keys (letters, digits, _ and -) joined by dots (got \"" +
                              key + "\")");
    }
  }

  toml::table parsed;
  try {
    parsed = parse_toml_string(text.substr(0, eq) + "=" + value, source);
  } catch (const CampaignError& first) {
    // Not TOML: the value is a string (`sensors.radar_imu.grade=tactical_rlg`).
    std::string escaped;
    for (char c : trim(value)) {
      if (c == '"' || c == '\\') {
        escaped += '\\';
        escaped += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
        escaped += buf;
      } else {
        escaped += c;
      }
    }
    try {
      parsed = parse_toml_string(text.substr(0, eq) + "=\"" + escaped + "\"", source);
    } catch (const CampaignError&) {
      throw first;
    }
  }

  toml::table* into = &root;
  toml::table* from = &parsed;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    toml::node* child = from->get(segments[i]);
    if (!child) throw CampaignError(source, 1, 1, "", "could not read the key path \"" + key + "\"");
    toml::node* existing = into->get(segments[i]);
    const bool last = i + 1 == segments.size();
    if (!last && existing && existing->is_table() && child->is_table()) {
      into = existing->as_table();
      from = child->as_table();
      continue;
    }
    // The leaf, or a subtree the file does not have: move it in (nodes keep their source).
    child->visit([&](auto&& n) { into->insert_or_assign(segments[i], std::move(n)); });
    return;
  }
}

// ---- describe -------------------------------------------------------------------------------

std::string deg_note(double rad) { return note(rad / kDeg_rad) + " deg"; }
std::string deg_note(const Vec3& rad) {
  return note(rad[0] / kDeg_rad) + ", " + note(rad[1] / kDeg_rad) + ", " + note(rad[2] / kDeg_rad) + " deg";
}

/// One `key = value  # comment` line, comments aligned.
void line(std::ostringstream& os, const std::string& key, const std::string& value, const std::string& comment = {}) {
  std::string l = key + " = " + value;
  if (!comment.empty()) {
    if (l.size() < 40) l.resize(40, ' ');
    l += "  # " + comment;
  }
  os << l << '\n';
}

std::string bool_text(bool b) { return b ? "true" : "false"; }

/// The kinematic truth's start and legs.
void describe_kinematic(std::ostringstream& os, const ScenarioSpec& sc) {
  const aircraft::KinematicStart& st = sc.trajectory.start;
  os << "\n[scenario.start]\n";
  line(os, "lat_rad", num(st.pos.lat), "rad (" + deg_note(st.pos.lat) + ")");
  line(os, "lon_rad", num(st.pos.lon), "rad (" + deg_note(st.pos.lon) + ")");
  line(os, "alt_m", num(st.pos.h), "m above the WGS-84 ellipsoid (" + note(st.pos.h / kFt_m) + " ft)");
  line(os, "heading_rad", num(st.heading_rad), "rad (" + deg_note(st.heading_rad) + ")");
  line(os, "speed_mps", num(st.speed_mps), "m/s");
  line(os, "gamma_rad", num(st.gamma_rad), "rad (" + deg_note(st.gamma_rad) + ")");
  for (std::size_t i = 0; i < sc.trajectory.legs.size(); ++i) {
    const aircraft::Leg& L = sc.trajectory.legs[i];
    os << "\n[[scenario.legs]]  # " << i << "\n";
    line(os, "duration_s", num(L.duration_s), L.duration_s == 0.0 ? "s (0 = the turn's own length)" : "s");
    line(os, "heading", quoted(kHeadingNames[static_cast<std::size_t>(L.heading)]));
    if (L.heading == aircraft::HeadingManeuver::turn) {
      line(os, "heading_change_rad", num(L.heading_change_rad),
           "rad (" + deg_note(L.heading_change_rad) + "), > 0 right");
      if (L.turn_rate_rps) {
        line(os, "turn_rate_rps", num(*L.turn_rate_rps), "rad/s (" + deg_note(*L.turn_rate_rps) + "/s)");
      }
      if (L.bank_rad) line(os, "bank_rad", num(*L.bank_rad), "rad (" + deg_note(*L.bank_rad) + ")");
      line(os, "ramp_s", num(L.ramp_s), "s");
    }
    if (L.heading == aircraft::HeadingManeuver::weave) {
      line(os, "weave_amplitude_rad", num(L.weave_amplitude_rad),
           "rad (" + deg_note(L.weave_amplitude_rad) + "), > 0 right first");
      line(os, "weave_period_s", num(L.weave_period_s), "s");
    }
    if (L.gamma_rad) {
      line(os, "gamma_rad", num(*L.gamma_rad), "rad (" + deg_note(*L.gamma_rad) + ")");
      line(os, "gamma_ramp_s", num(L.gamma_ramp_s), "s (0 = the whole leg)");
    }
    if (L.speed_mps) {
      line(os, "speed_mps", num(*L.speed_mps), "m/s");
      line(os, "speed_ramp_s", num(L.speed_ramp_s), "s (0 = the whole leg)");
    }
  }
}

/// The 6-DOF truth's scalar keys of [scenario].
void describe_six_dof(std::ostringstream& os, const ScenarioSpec& sc) {
  const aircraft::FlightConfig f = flight_config(sc);
  line(os, "dynamics_rate_hz", num(f.dynamics_rate_hz), "Hz, autopilot and gust rate of the 6-DOF flight");
  line(os, "integration_substeps", std::to_string(f.integration_substeps),
       "RK4 steps per dynamics step (" + num(f.dynamics_rate_hz * f.integration_substeps) + " Hz)");
  line(os, "xcg", num(f.params.xcg), "1, centre of gravity, fraction of the mean chord");
}

/// The 6-DOF truth's start, waypoints (as flown: a relative route moved with its start) and wind.
void describe_six_dof_route(std::ostringstream& os, const ScenarioSpec& sc) {
  const aircraft::FlightConfig f = flight_config(sc);
  const aircraft::FlightStart& st = f.start;
  os << "\n[scenario.start]\n";
  line(os, "lat_rad", num(st.pos.lat), "rad (" + deg_note(st.pos.lat) + ")");
  line(os, "lon_rad", num(st.pos.lon), "rad (" + deg_note(st.pos.lon) + ")");
  line(os, "alt_m", num(st.pos.h), "m above the WGS-84 ellipsoid (" + note(st.pos.h / kFt_m) + " ft)");
  line(os, "heading_rad", num(st.course_rad), "rad (" + deg_note(st.course_rad) + "), ground track");
  line(os, "airspeed_mps", num(st.airspeed_mps), "m/s, true airspeed of the trim");
  line(os, "gamma_rad", num(st.gamma_rad), "rad (" + deg_note(st.gamma_rad) + "), air-relative flight path");
  for (std::size_t i = 0; i < f.route.size(); ++i) {
    const aircraft::Waypoint& w = f.route[i];
    os << "\n[[scenario.waypoints]]  # " << i
       << (sc.six_dof.route_relative ? " (of the preset, relative to the start)" : "") << "\n";
    line(os, "lat_rad", num(w.pos.lat), "rad (" + deg_note(w.pos.lat) + ")");
    line(os, "lon_rad", num(w.pos.lon), "rad (" + deg_note(w.pos.lon) + ")");
    line(os, "alt_m", num(w.pos.h), "m (" + note(w.pos.h / kFt_m) + " ft)");
    line(os, "airspeed_mps", num(w.airspeed_mps), "m/s, commanded on the leg to this point");
  }
  os << "\n[scenario.wind]\n";
  line(os, "speed_mps", num(sc.six_dof.wind_speed_mps), "m/s, steady");
  line(os, "from_rad", num(sc.six_dof.wind_from_rad), "rad (" + deg_note(sc.six_dof.wind_from_rad) + "), blowing from");
  line(os, "steady_n_mps", vec_text(f.wind.steady_n_mps), "m/s, the air's velocity N, E, D");
  const aircraft::DrydenConfig& t = f.wind.turbulence;
  line(os, "turbulence", quoted(turbulence_level_names()[static_cast<std::size_t>(t.level)]),
       t.level == aircraft::DrydenConfig::Level::off ? "no turbulence" : "Dryden, drawn per run");
  line(os, "turbulence_spec", quoted(turbulence_spec_names()[static_cast<std::size_t>(t.spec)]));
  line(os, "ground_height_m", num(f.wind.ground_height_m), "m above the ellipsoid (turbulence height above ground)");
}


void describe_sensors(std::ostringstream& os, const std::string& prefix, const SensorSpec& s) {
  os << "\n[" << prefix << "sensors.radar_imu]\n";
  line(os, "grade", quoted(s.radar_imu.grade));
  line(os, "misalignment", bool_text(s.radar_imu.misalignment), "simulate the triad's mounting misalignment");
  line(os, "lever_arm_m", vec_text(s.radar_lever_arm_m), "m, body axes, from the EGI reference point");
  line(os, "mount_rad", vec_text(s.radar_mount_rad), "rad (" + deg_note(s.radar_mount_rad) + "), roll, pitch, yaw");
  line(os, "vibration", quoted(s.radar_vibration), "structural vibration at the station (the world only)");
  os << "\n[" << prefix << "sensors.egi]\n";
  line(os, "mode", quoted(s.egi_mode == SensorSpec::EgiMode::statistical ? "statistical" : "loosely_coupled"));
  line(os, "rate_hz", num(s.egi.rate_hz), "Hz, EGI output rate");
  line(os, "sigma_pos_m", vec_text(s.egi.sigma_pos_m), "m, 1 sigma N, E, D");
  line(os, "sigma_vel_mps", vec_text(s.egi.sigma_vel_mps), "m/s, 1 sigma N, E, D");
  line(os, "sigma_att_rad", vec_text(s.egi.sigma_att_rad), "rad (" + deg_note(s.egi.sigma_att_rad) + "), 1 sigma");
  line(os, "tau_s", num(s.egi.tau_s), "s (0 = white, inf = constant per run)");
  os << "\n[" << prefix << "sensors.egi_imu]" << "  # loosely coupled mode\n";
  line(os, "grade", quoted(s.egi_imu.grade));
  line(os, "misalignment", bool_text(s.egi_imu.misalignment));
  os << "\n[" << prefix << "sensors.gnss]" << "  # loosely coupled mode\n";
  line(os, "rate_hz", num(s.gnss.rate_hz), "Hz");
  line(os, "sigma_pos_m", vec_text(s.gnss.sigma_pos_m), "m, 1 sigma N, E, D");
  line(os, "sigma_vel_mps", vec_text(s.gnss.sigma_vel_mps), "m/s, 1 sigma N, E, D");
  line(os, "tau_pos_s", num(s.gnss.tau_pos_s), "s");
  line(os, "tau_vel_s", num(s.gnss.tau_vel_s), "s");
  line(os, "antenna_lever_arm_m", vec_text(s.antenna_lever_arm_m), "m, body axes, from the EGI reference point");
  line(os, "source", quoted(s.gnss_source == SensorSpec::GnssSource::satellites ? "satellites" : "gauss_markov"),
       "the sigma/tau keys above are the gauss_markov source's");
  const gnss::GnssErrorBudget& b = s.receiver.errors;
  line(os, "errors", quoted(s.gnss_errors), "budget preset the values below start from");
  line(os, "pr_markov_sigma_m", num(b.pr_markov_sigma_m), "m, per-satellite Gauss-Markov residual");
  line(os, "pr_markov_tau_s", num(b.pr_markov_tau_s), "s");
  line(os, "pr_noise_sigma_m", num(b.pr_noise_sigma_m), "m at zenith, / sin(elevation)");
  line(os, "multipath_sigma_m", num(b.multipath_sigma_m), "m at zenith, / sin(elevation)");
  line(os, "multipath_tau_s", num(b.multipath_tau_s), "s");
  line(os, "prr_common_sigma_mps", num(b.prr_common_sigma_mps), "m/s, eq. 11 common chain");
  line(os, "prr_common_tau_s", num(b.prr_common_tau_s), "s");
  line(os, "prr_sat_sigma_mps", num(b.prr_sat_sigma_mps), "m/s, eq. 11 per-satellite white noise");
  line(os, "mask_rad", num(s.receiver.mask_rad), "rad (" + num(s.receiver.mask_rad / kDeg_rad) + " deg)");
  line(os, "oscillator", quoted(s.oscillator),
       "h0 = " + num(s.receiver.clock.h0) + " s, h-2 = " + num(s.receiver.clock.h_minus2) + " 1/s");
  line(os, "ionosphere", bool_text(s.receiver.ionosphere), "the signal carries the Klobuchar delay");
  line(os, "troposphere", bool_text(s.receiver.troposphere), "the signal carries the Saastamoinen/Niell delay");
  line(os, "correct_ionosphere", bool_text(s.correct_ionosphere));
  line(os, "correct_troposphere", bool_text(s.correct_troposphere));
}

void describe_filter(std::ostringstream& os, const std::string& name, const FilterSpec& f, bool radar) {
  os << "\n[filters." << name << "]\n";
  line(os, "covariance_rate_hz", num(f.covariance_rate_hz), "Hz");
  line(os, "process_noise_scale", num(f.process_noise_scale), "1");
  line(os, "r_inflation", num(f.r_inflation), "1");
  if (radar) line(os, "use_attitude", bool_text(f.use_attitude));
  line(os, "init_sigma_pos_m", vec_text(f.init_sigma_pos_m), "m, 1 sigma N, E, D");
  line(os, "init_sigma_vel_mps", vec_text(f.init_sigma_vel_mps), "m/s");
  line(os, "init_sigma_att_rad", vec_text(f.init_sigma_att_rad), "rad (" + deg_note(f.init_sigma_att_rad) + ")");
  line(os, "gate_probability", num(f.gate_probability), "1 (0 = no gate)");
}

/// A distribution's parameters as (name, value) pairs, in the file's order.
std::vector<std::pair<std::string, double>> params_of(const Distribution& d) {
  if (const auto* k = std::get_if<Fixed>(&d.kind)) return {{"", k->value}};
  if (const auto* k = std::get_if<Uniform>(&d.kind)) return {{"lo", k->lo}, {"hi", k->hi}};
  if (const auto* k = std::get_if<Normal>(&d.kind)) return {{"mean", k->mean}, {"sigma", k->sigma}};
  if (const auto* k = std::get_if<TruncatedNormal>(&d.kind)) {
    return {{"mean", k->mean}, {"sigma", k->sigma}, {"lo", k->lo}, {"hi", k->hi}};
  }
  if (const auto* k = std::get_if<LogNormal>(&d.kind)) return {{"mu", k->mu}, {"sigma", k->sigma}};
  return {};
}

/// A dispersion as the file would write it.
std::string dispersion_text(const Dispersion& d) {
  const Distribution& first = d.component(0);
  const std::string kind = kKindNames[first.kind.index()];
  if (const auto* k = std::get_if<Choice>(&first.kind)) {
    std::string opts;
    for (std::size_t i = 0; i < k->options.size(); ++i) opts += (i ? ", " : "") + quoted(k->options[i]);
    return "{ choice = [" + opts + "], weights = " + vec_text(k->weights) + " }";
  }
  if (const auto* k = std::get_if<UniformTime>(&first.kind)) {
    return "{ uniform_time = [" + format_epoch_utc(k->t0_ns) + ", " + format_epoch_utc(k->t1_ns) + "] }";
  }
  if (const auto* k = std::get_if<GridValues>(&first.kind)) return "{ grid = " + vec_text(k->values) + " }";
  bool same_kind = true;
  for (int c = 0; c < d.components; ++c) same_kind = same_kind && d.component(c).kind.index() == first.kind.index();
  std::string body;
  if (!same_kind) {
    body = "per_component = [";
    for (int c = 0; c < d.components; ++c) {
      Dispersion one;
      one.dist = d.component(c);
      body += (c ? ", " : "") + dispersion_text(one);
    }
    body += "]";
  } else {
    const auto names = params_of(first);
    std::string inner;
    for (std::size_t p = 0; p < names.size(); ++p) {
      std::string value;
      if (d.per_component.empty()) {
        value = num(names[p].second);
      } else {
        std::vector<double> v;
        for (int c = 0; c < d.components; ++c) v.push_back(params_of(d.component(c))[p].second);
        value = vec_text(v);
      }
      if (names[p].first.empty()) {
        inner = value;
      } else {
        inner += (p ? ", " : "") + names[p].first + " = " + value;
      }
    }
    body = kind + " = " + (names.size() == 1 && names[0].first.empty() ? inner : "{ " + inner + " }");
  }
  if (d.components > 1) body += std::string(", per_axis = ") + bool_text(d.per_axis);
  return "{ " + body + " }";
}

std::string side_text(std::string_view target) {
  const auto [prefix, base] = split_prefix(target);
  if (prefix == Prefix::truth) return "world only (the filter keeps the nominal)";
  if (prefix == Prefix::filter) return "filter only (the world keeps the nominal)";
  if (base.starts_with("sensors.")) return "world and filter";
  if (base.starts_with("scenario.")) return "world";
  return "filter";
}

// ---- apply -------------------------------------------------------------------------------------

std::string sample_text(const SampledValue& v) {
  if (!v.label.empty()) return v.label;
  if (v.values.size() == 1) return num(v.values[0]);
  return vec_text(v.values);
}

/// Applies one sampled value; throws ConfigError with the model's field names.
void apply_one(RunSetup& s, const TargetInfo& info, Prefix prefix, const SampledValue& v) {
  const std::string& b = info.target;
  const std::size_t n = info.kind == TargetKind::vec3 ? 3 : 1;
  if ((info.kind == TargetKind::number || info.kind == TargetKind::vec3) && v.values.size() != n) {
    throw ConfigError("values", std::to_string(v.values.size()),
                      "must have " + std::to_string(n) + " component(s) for this target");
  }
  const double x = v.values.empty() ? 0.0 : v.values[0];
  const Vec3 x3 = n == 3 ? Vec3(v.values[0], v.values[1], v.values[2]) : Vec3::Constant(x);
  const auto sides = [&](auto&& f) {
    if (prefix != Prefix::filter) f(s.truth);
    if (prefix != Prefix::truth) f(s.assumed);
  };
  const auto lever = [](const Vec3& l, const char* field) {
    for (int i = 0; i < 3; ++i) {
      require(std::isfinite(l[i]) && std::abs(l[i]) <= kMaxLeverArm_m, field, l[i], "must be finite, |.| <= 1000 m");
    }
  };

  if (b == "sensors.radar_imu.grade" || b == "sensors.egi_imu.grade") {
    (void)imu::grade_preset(v.label, "grade");
    sides([&](SensorSpec& sn) { (b == "sensors.radar_imu.grade" ? sn.radar_imu : sn.egi_imu).grade = v.label; });
  } else if (b == "sensors.radar_imu.lever_arm_m") {
    lever(x3, "lever_arm_m");
    sides([&](SensorSpec& sn) { sn.radar_lever_arm_m = x3; });
  } else if (b == "sensors.radar_imu.vibration") {
    require(v.label == "off" || v.label == "nose", "vibration", v.label, "must be \"off\" or \"nose\"");
    sides([&](SensorSpec& sn) { sn.radar_vibration = v.label; });
  } else if (b == "sensors.radar_imu.mount_deg") {
    for (int i = 0; i < 3; ++i) require(std::abs(x3[i]) <= 180.0, "mount_deg", x3[i], "must be in [-180, 180] deg");
    sides([&](SensorSpec& sn) { sn.radar_mount_rad = x3 * kDeg_rad; });
  } else if (b.starts_with("sensors.egi.")) {
    sides([&](SensorSpec& sn) {
      if (b == "sensors.egi.sigma_pos_m") sn.egi.sigma_pos_m = x3;
      if (b == "sensors.egi.sigma_vel_mps") sn.egi.sigma_vel_mps = x3;
      if (b == "sensors.egi.sigma_att_deg") sn.egi.sigma_att_rad = x3 * kDeg_rad;
      if (b == "sensors.egi.tau_s") sn.egi.tau_s = x;
      sn.egi.validate();
    });
  } else if (b.starts_with("sensors.gnss.")) {
    if (b == "sensors.gnss.antenna_lever_arm_m") lever(x3, "antenna_lever_arm_m");
    sides([&](SensorSpec& sn) {
      if (b == "sensors.gnss.sigma_pos_m") sn.gnss.sigma_pos_m = x3;
      if (b == "sensors.gnss.sigma_vel_mps") sn.gnss.sigma_vel_mps = x3;
      if (b == "sensors.gnss.tau_pos_s") sn.gnss.tau_pos_s = x;
      if (b == "sensors.gnss.tau_vel_s") sn.gnss.tau_vel_s = x;
      if (b == "sensors.gnss.antenna_lever_arm_m") sn.antenna_lever_arm_m = x3;
      gnss::GnssErrorBudget& e = sn.receiver.errors;
      if (b == "sensors.gnss.errors") {
        e = gnss::GnssErrorBudget::preset(v.label);
        sn.gnss_errors = v.label;
      }
      if (b == "sensors.gnss.oscillator") {
        sn.receiver.clock = gnss::ReceiverClockConfig::preset(v.label);
        sn.oscillator = v.label;
      }
      if (b == "sensors.gnss.pr_markov_sigma_m") e.pr_markov_sigma_m = x;
      if (b == "sensors.gnss.pr_markov_tau_s") e.pr_markov_tau_s = x;
      if (b == "sensors.gnss.pr_noise_sigma_m") e.pr_noise_sigma_m = x;
      if (b == "sensors.gnss.multipath_sigma_m") e.multipath_sigma_m = x;
      if (b == "sensors.gnss.multipath_tau_s") e.multipath_tau_s = x;
      if (b == "sensors.gnss.prr_common_sigma_mps") e.prr_common_sigma_mps = x;
      if (b == "sensors.gnss.prr_common_tau_s") e.prr_common_tau_s = x;
      if (b == "sensors.gnss.prr_sat_sigma_mps") e.prr_sat_sigma_mps = x;
      if (b == "sensors.gnss.mask_deg") {
        require(std::isfinite(x) && x >= 0.0 && x <= 89.0, "mask_deg", x, "must be in [0, 89] deg");
        sn.receiver.mask_rad = x * kDeg_rad;
      }
      sn.gnss.validate();
      e.validate();
    });
  } else if (b.starts_with("scenario.start.") && s.scenario.is_six_dof()) {
    aircraft::FlightStart& st = s.scenario.six_dof.flight.start;
    if (b == "scenario.start.lat_deg") st.pos.lat = x * kDeg_rad;
    if (b == "scenario.start.lon_deg") st.pos.lon = x * kDeg_rad;
    if (b == "scenario.start.alt_ft") st.pos.h = x * kFt_m;
    if (b == "scenario.start.heading_deg") st.course_rad = x * kDeg_rad;
    if (b == "scenario.start.airspeed_mps") st.airspeed_mps = x;
    flight_config(s.scenario).validate();
  } else if (b.starts_with("scenario.start.")) {
    aircraft::KinematicStart& st = s.scenario.trajectory.start;
    if (b == "scenario.start.lat_deg") st.pos.lat = x * kDeg_rad;
    if (b == "scenario.start.lon_deg") st.pos.lon = x * kDeg_rad;
    if (b == "scenario.start.alt_ft") st.pos.h = x * kFt_m;
    if (b == "scenario.start.heading_deg") st.heading_rad = x * kDeg_rad;
    if (b == "scenario.start.speed_mps") st.speed_mps = x;
    s.scenario.trajectory.validate();
  } else if (b.starts_with("scenario.wind.") || b == "scenario.xcg") {
    SixDofSpec& d = s.scenario.six_dof;
    if (b == "scenario.wind.speed_mps") {
      require(std::isfinite(x) && x >= 0.0, "speed_mps", x, "must be finite and >= 0 m/s");
      d.wind_speed_mps = x;
    }
    if (b == "scenario.wind.from_deg") {
      require(std::isfinite(x), "from_deg", x, "must be finite");
      d.wind_from_rad = x * kDeg_rad;
    }
    if (b == "scenario.wind.turbulence") {
      const auto& names = turbulence_level_names();
      const auto it = std::find(names.begin(), names.end(), v.label);
      require(it != names.end(), "turbulence", v.label, "must be off, light, moderate or severe");
      d.flight.wind.turbulence.level = static_cast<aircraft::DrydenConfig::Level>(it - names.begin());
    }
    if (b == "scenario.xcg") d.flight.params.xcg = x;
    flight_config(s.scenario).validate();
  } else if (b == "scenario.epoch") {
    s.scenario.epoch_ns = v.time_ns;
  } else if (b.starts_with("filters.")) {
    FilterSpec& f = b.starts_with("filters.radar.") ? s.radar_filter : s.egi_filter;
    const std::string key = b.substr(b.find('.', 8) + 1);
    const auto positive3 = [&](const Vec3& w, const char* field) {
      for (int i = 0; i < 3; ++i) require(std::isfinite(w[i]) && w[i] > 0.0, field, w[i], "must be finite and > 0");
    };
    if (key == "process_noise_scale" || key == "r_inflation") {
      require(std::isfinite(x) && x > 0.0, key, x, "must be finite and > 0");
      (key == "process_noise_scale" ? f.process_noise_scale : f.r_inflation) = x;
    } else if (key == "covariance_rate_hz") {
      const Ticks cov = period_from_rate_hz(x, key);
      const Ticks imu = period_from_rate_hz(s.scenario.truth_rate_hz, "truth_rate_hz");
      require(cov % imu == 0, key, x, ("must divide the IMU rate " + num(s.scenario.truth_rate_hz) + " Hz").c_str());
      f.covariance_rate_hz = x;
    } else if (key == "init_sigma_pos_m") {
      positive3(x3, "init_sigma_pos_m");
      f.init_sigma_pos_m = x3;
    } else if (key == "init_sigma_vel_mps") {
      positive3(x3, "init_sigma_vel_mps");
      f.init_sigma_vel_mps = x3;
    } else if (key == "init_sigma_att_deg") {
      positive3(x3, "init_sigma_att_deg");
      f.init_sigma_att_rad = x3 * kDeg_rad;
    }
  }
}

}  // namespace

// ---- public API ----------------------------------------------------------------------------

Vec3 wind_from_direction_n(double speed_mps, double from_rad) {
  return Vec3(-speed_mps * std::cos(from_rad), -speed_mps * std::sin(from_rad), 0.0);
}

aircraft::FlightConfig flight_config(const ScenarioSpec& sc) {
  const SixDofSpec& d = sc.six_dof;
  aircraft::FlightConfig f = d.flight;
  f.wind.steady_n_mps = wind_from_direction_n(d.wind_speed_mps, d.wind_from_rad);
  f.truth_rate_hz = sc.truth_rate_hz;
  const aircraft::FlightStart& o = d.route_origin;
  const bool moved = f.start.pos.lat != o.pos.lat || f.start.pos.lon != o.pos.lon || f.start.pos.h != o.pos.h ||
                     f.start.course_rad != o.course_rad;
  if (d.route_relative && moved) {
    // Each waypoint's offset from the preset's start, in the curvilinear metres the preset was
    // built with (earth::lla_plus_ned, inverted exactly), turned by the change of course and
    // laid off from the new start.
    const earth::Radii R = earth::radii(o.pos.lat);
    const double turn = f.start.course_rad - o.course_rad;
    const double c = std::cos(turn), sn = std::sin(turn);
    for (aircraft::Waypoint& w : f.route) {
      const Vec3 off((w.pos.lat - o.pos.lat) * (R.meridian + o.pos.h),
                     std::remainder(w.pos.lon - o.pos.lon, 2.0 * std::numbers::pi) * (R.transverse + o.pos.h) *
                         std::cos(o.pos.lat),
                     -(w.pos.h - o.pos.h));
      w.pos = earth::lla_plus_ned(f.start.pos, Vec3(c * off.x() - sn * off.y(), sn * off.x() + c * off.y(), off.z()));
    }
  }
  return f;
}

const std::vector<std::string>& turbulence_level_names() {
  static const std::vector<std::string> kNames = {"off", "light", "moderate", "severe"};
  return kNames;
}

const std::vector<std::string>& turbulence_spec_names() {
  static const std::vector<std::string> kNames = {"mil_f_8785c", "mil_hdbk_1797"};
  return kNames;
}

const std::vector<TargetInfo>& dispersion_targets() {
  static const std::vector<TargetInfo> kTargets = [] {
    const std::vector<std::string> presets = preset_names();
    const auto t = [](std::string target, TargetKind kind, std::string units, bool prefixable = false,
                      bool trajectory = false, std::vector<std::string> options = {}, std::string truth_only = {}) {
      return TargetInfo{std::move(target), kind,      std::move(units), prefixable, trajectory, std::move(options),
                        std::move(truth_only)};
    };
    const std::string six = "aircraft_6dof";
    const TargetKind num = TargetKind::number, vec = TargetKind::vec3;
    std::vector<TargetInfo> v = {
        t("sensors.radar_imu.grade", TargetKind::preset, "", true, false, presets),
        t("sensors.radar_imu.lever_arm_m", vec, "m", true),
        t("sensors.radar_imu.mount_deg", vec, "degree", true),
        t("sensors.radar_imu.vibration", TargetKind::preset, "", true, false, kVibrationNames),
        t("sensors.egi_imu.grade", TargetKind::preset, "", true, false, presets),
        t("sensors.egi.sigma_pos_m", vec, "m", true),
        t("sensors.egi.sigma_vel_mps", vec, "m/s", true),
        t("sensors.egi.sigma_att_deg", vec, "degree", true),
        t("sensors.egi.tau_s", num, "s", true),
        t("sensors.gnss.sigma_pos_m", vec, "m", true),
        t("sensors.gnss.sigma_vel_mps", vec, "m/s", true),
        t("sensors.gnss.tau_pos_s", num, "s", true),
        t("sensors.gnss.tau_vel_s", num, "s", true),
        t("sensors.gnss.antenna_lever_arm_m", vec, "m", true),
        t("sensors.gnss.errors", TargetKind::preset, "", true, false, kGnssErrorNames),
        t("sensors.gnss.pr_markov_sigma_m", num, "m", true),
        t("sensors.gnss.pr_markov_tau_s", num, "s", true),
        t("sensors.gnss.pr_noise_sigma_m", num, "m", true),
        t("sensors.gnss.multipath_sigma_m", num, "m", true),
        t("sensors.gnss.multipath_tau_s", num, "s", true),
        t("sensors.gnss.prr_common_sigma_mps", num, "m/s", true),
        t("sensors.gnss.prr_common_tau_s", num, "s", true),
        t("sensors.gnss.prr_sat_sigma_mps", num, "m/s", true),
        t("sensors.gnss.mask_deg", num, "degree", true),
        t("sensors.gnss.oscillator", TargetKind::preset, "", true, false, kOscillatorNames),
        t("scenario.start.lat_deg", num, "degree", false, true),
        t("scenario.start.lon_deg", num, "degree", false, true),
        t("scenario.start.alt_ft", num, "ft", false, true),
        t("scenario.start.heading_deg", num, "degree", false, true),
        t("scenario.start.speed_mps", num, "m/s", false, true, {}, "kinematic"),
        t("scenario.start.airspeed_mps", num, "m/s", false, true, {}, six),
        t("scenario.wind.speed_mps", num, "m/s", false, true, {}, six),
        t("scenario.wind.from_deg", num, "degree", false, true, {}, six),
        t("scenario.wind.turbulence", TargetKind::preset, "", false, true, turbulence_level_names(), six),
        t("scenario.xcg", num, "1", false, true, {}, six),
        t("scenario.epoch", TargetKind::time, "ns"),
    };
    for (const char* f : {"radar", "egi"}) {
      const std::string p = std::string("filters.") + f + ".";
      v.push_back(t(p + "process_noise_scale", num, "1"));
      v.push_back(t(p + "r_inflation", num, "1"));
      v.push_back(t(p + "covariance_rate_hz", num, "Hz"));
      v.push_back(t(p + "init_sigma_pos_m", vec, "m"));
      v.push_back(t(p + "init_sigma_vel_mps", vec, "m/s"));
      v.push_back(t(p + "init_sigma_att_deg", vec, "degree"));
    }
    return v;
  }();
  return kTargets;
}

const TargetInfo* find_target(std::string_view target) {
  const auto [prefix, base] = split_prefix(target);
  const TargetInfo* info = find_base(base);
  if (info && prefix != Prefix::none && !info->prefixable) return nullptr;
  return info;
}

std::optional<std::int64_t> parse_epoch_utc(const std::string& text) {
  const std::optional<toml::date_time> dt = parse_rfc3339(text);
  if (!dt) return std::nullopt;
  return utc_ns(*dt);
}

std::string format_epoch_utc(std::int64_t epoch_ns) { return format_calendar(epoch_ns) + "Z"; }

Campaign load_campaign(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CampaignError(path.string(), 0, 0, "", "cannot open the campaign file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw CampaignError(path.string(), 0, 0, "", "cannot read the campaign file");
  return parse_campaign(text.str(), path.string(), overrides);
}

Campaign parse_campaign(std::string_view text, std::string file, const std::vector<std::string>& overrides) {
  toml::table root = parse_toml_string(text, file);
  for (std::size_t i = 0; i < overrides.size(); ++i) apply_override(root, overrides[i], i);

  Campaign c;
  c.file = file;
  c.text = std::string(text);
  c.overrides = overrides;
  try {
    // Phase 1: every key, its type and its own range.
    Readers rd;
    rd.root = Section{TableReader(root, file)};
    rd.campaign = rd.root.sub("campaign", Presence::required);
    Section& cs = rd.campaign;
    c.name = cs.r.string("name");
    if (c.name.empty()) cs.fail("name", "must not be empty");
    c.runs = static_cast<std::uint64_t>(cs.r.integer("runs", Range::positive()));
    c.seed = static_cast<std::uint64_t>(cs.r.integer("seed", Range::non_negative()));
    const std::string sampling = cs.r.choice("sampling", kSamplingNames, "monte_carlo");
    c.sampling = sampling == "grid"              ? SamplingMethod::grid
                 : sampling == "latin_hypercube" ? SamplingMethod::latin_hypercube
                                                 : SamplingMethod::monte_carlo;
    const std::int64_t repeats = cs.r.integer("grid_repeats", 1, Range::positive());
    if (repeats > std::numeric_limits<int>::max()) cs.fail("grid_repeats", "must be <= 2147483647");
    c.grid_repeats = static_cast<int>(repeats);

    rd.scenario = rd.root.sub("scenario");
    read_scenario(rd, c.nominal.scenario);

    Section sensors = rd.root.sub("sensors");
    rd.radar_imu = sensors.sub("radar_imu");
    rd.egi = sensors.sub("egi");
    rd.gnss = sensors.sub("gnss");
    read_sensors(rd, c.nominal.truth);
    load_constellation(rd.gnss, c);
    read_imu(sensors.sub("egi_imu"), c.nominal.truth.egi_imu);
    c.nominal.assumed = c.nominal.truth;

    Section filters = rd.root.sub("filters");
    rd.filters_radar = filters.sub("radar");
    rd.filters_egi = filters.sub("egi");
    read_filter(rd.filters_radar, c.nominal.radar_filter, true);
    read_filter(rd.filters_egi, c.nominal.egi_filter, false);

    rd.record = rd.root.sub("record");
    c.record.timeseries_rate_hz =
        rd.record.r.number("timeseries_rate_hz", c.record.timeseries_rate_hz, Range::positive());
    (void)rate_period(rd.record, "timeseries_rate_hz", c.record.timeseries_rate_hz);
    c.record.full_timeseries_runs =
        rd.record.r.integer("full_timeseries_runs", c.record.full_timeseries_runs, Range::non_negative());

    Section analysis = rd.root.sub("analysis");
    Section sf = analysis.sub("scale_factor_converged_ppm");
    c.analysis.sf_threshold_accel =
        sf.r.number("accel", c.analysis.sf_threshold_accel / kPpm, Range::positive()) * kPpm;
    c.analysis.sf_threshold_gyro = sf.r.number("gyro", c.analysis.sf_threshold_gyro / kPpm, Range::positive()) * kPpm;
    c.analysis.chi2_probability = analysis.r.number("chi2_probability", c.analysis.chi2_probability);
    if (!(c.analysis.chi2_probability > 0.0 && c.analysis.chi2_probability < 1.0)) {
      analysis.fail("chi2_probability", "must be in (0, 1) (got " + num(c.analysis.chi2_probability) + ")");
    }

    rd.dispersions = rd.root.sub("dispersions");
    std::vector<ParsedDispersion> parsed;
    for (const std::string& target : rd.dispersions.r.keys()) {
      parsed.push_back(read_dispersion(rd.dispersions, target, c.sampling, c.nominal.scenario.truth));
      c.dispersions.push_back(parsed.back().d);
    }

    // Phase 2: keys never asked for.
    rd.root.r.finish();

    // Phase 3: rules between keys.
    check_scenario(rd, root, file, c.nominal.scenario);
    check_models(root, file, c.nominal.truth);
    check_rates(rd, c);
    check_dispersions(rd, root, file, parsed, c);
    check_gnss_coverage(rd, c, parsed);
  } catch (const CampaignError& e) {
    throw relocate(e, root);
  }
  return c;
}

bool trajectory_shared(const Campaign& campaign) {
  const ScenarioSpec& sc = campaign.nominal.scenario;
  if (sc.is_six_dof() && sc.six_dof.flight.wind.turbulence.level != aircraft::DrydenConfig::Level::off) {
    return false;  // the turbulence stream is the run's own (seed, run)
  }
  return std::none_of(campaign.dispersions.begin(), campaign.dispersions.end(), [](const Dispersion& d) {
    const TargetInfo* t = find_target(d.target);
    return t && t->changes_trajectory;
  });
}

bool radar_truth_shared(const Campaign& campaign) {
  if (!trajectory_shared(campaign)) return false;
  if (campaign.nominal.truth.radar_vibration != "off") return false;  // random per run
  return std::none_of(campaign.dispersions.begin(), campaign.dispersions.end(), [](const Dispersion& d) {
    const auto [prefix, base] = split_prefix(d.target);
    const bool mount = base == "sensors.radar_imu.lever_arm_m" || base == "sensors.radar_imu.mount_deg" ||
                       base == "sensors.radar_imu.vibration";
    return mount && prefix != Prefix::filter;
  });
}

DispersionSampler make_sampler(const Campaign& campaign) {
  return DispersionSampler(campaign.dispersions, campaign.sampling, campaign.seed, campaign.runs,
                           campaign.grid_repeats);
}

RunSetup apply_sample(const Campaign& campaign, const std::vector<SampledValue>& sample) {
  require(sample.size() == campaign.dispersions.size(), "sample", sample.size(),
          ("must hold one value per dispersion (" + std::to_string(campaign.dispersions.size()) + ")").c_str());
  RunSetup setup = campaign.nominal;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const std::string& target = campaign.dispersions[i].target;
    const SampledValue& v = sample[i];
    if (v.target != target) {
      throw ConfigError("sample[" + std::to_string(i) + "].target", v.target,
                        "must be the dispersion's target " + target);
    }
    const TargetInfo* info = find_target(target);
    if (!info) throw ConfigError(target, sample_text(v), "unknown dispersion target");
    try {
      apply_one(setup, *info, split_prefix(target).first, v);
    } catch (const ConfigError& e) {
      const std::string value = info->kind == TargetKind::time ? format_epoch_utc(v.time_ns) : sample_text(v);
      throw ConfigError(target, value, e.what());
    }
  }
  return setup;
}

std::string describe(const Campaign& c) {
  std::ostringstream os;
  os << "# campaign \"" << c.name << "\" from " << c.file << "\n";
  for (std::size_t i = 0; i < c.overrides.size(); ++i) os << "# --set[" << i << "] " << c.overrides[i] << "\n";
  os << "# resolved values in SI units (the unit follows each value); dispersion parameters in the file's units\n";

  os << "\n[campaign]\n";
  line(os, "name", quoted(c.name));
  line(os, "runs", std::to_string(c.runs));
  line(os, "seed", std::to_string(c.seed));
  line(os, "sampling", quoted(kSamplingNames[static_cast<std::size_t>(c.sampling)]));
  line(os, "grid_repeats", std::to_string(c.grid_repeats),
       c.sampling == SamplingMethod::grid ? "" : "unused (not grid)");

  const ScenarioSpec& sc = c.nominal.scenario;
  os << "\n[scenario]\n";
  line(os, "truth", quoted(sc.truth));
  line(os, "route", quoted(sc.route));
  line(os, "duration_s", num(sc.duration_s), "s");
  line(os, "truth_rate_hz", num(sc.truth_rate_hz), "Hz, truth and IMU sample rate");
  if (sc.is_six_dof()) describe_six_dof(os, sc);
  line(os, "epoch", format_epoch_utc(sc.epoch_ns), std::to_string(sc.epoch_ns) + " ns since 1970-01-01T00:00:00Z");
  if (sc.is_six_dof()) describe_six_dof_route(os, sc);
  if (!sc.is_six_dof()) describe_kinematic(os, sc);

  // Truth and assumption agree unless the campaign was built otherwise in code.
  std::ostringstream truth, assumed;
  describe_sensors(truth, "", c.nominal.truth);
  describe_sensors(assumed, "", c.nominal.assumed);
  if (truth.str() == assumed.str()) {
    os << "\n# sensors: the world (truth) and the filters (assumed) agree at the nominal\n" << truth.str();
  } else {
    describe_sensors(os, "truth.", c.nominal.truth);
    describe_sensors(os, "filter.", c.nominal.assumed);
  }
  os << "\n# satellites (sensors.gnss)\n";
  line(os, "constellation", quoted(c.constellation), c.satellites ? c.satellites->describe() : "");
  line(os, "truth_orbits", quoted(c.truth_orbits),
       c.truth_orbits.empty() ? "the true satellites are the constellation's" : c.true_satellites->describe());
  describe_filter(os, "radar", c.nominal.radar_filter, true);
  describe_filter(os, "egi", c.nominal.egi_filter, false);

  os << "\n[record]\n";
  line(os, "timeseries_rate_hz", num(c.record.timeseries_rate_hz), "Hz");
  line(os, "full_timeseries_runs", std::to_string(c.record.full_timeseries_runs),
       "the first " + std::to_string(std::min<std::uint64_t>(c.record.full_timeseries_runs, c.runs)) +
           " run(s) keep their time series");

  os << "\n[analysis]\n";
  line(os, "scale_factor_converged", "{ accel = " + num(c.analysis.sf_threshold_accel) + ", gyro = " +
                                         num(c.analysis.sf_threshold_gyro) + " }",
       "1 (" + note(c.analysis.sf_threshold_accel / kPpm) + ", " + note(c.analysis.sf_threshold_gyro / kPpm) + " ppm)");
  line(os, "chi2_probability", num(c.analysis.chi2_probability), "two-sided");

  os << "\n[dispersions]  # " << c.dispersions.size() << ", sampled by "
     << kSamplingNames[static_cast<std::size_t>(c.sampling)] << "\n";
  int dims = 0;
  std::uint64_t combinations = 1;
  for (const Dispersion& d : c.dispersions) {
    const TargetInfo* info = find_target(d.target);
    const std::string units = info && !info->units.empty() ? info->units : "-";
    os << quoted(d.target) << " = " << dispersion_text(d) << "  # " << units << "; " << side_text(d.target) << "\n";
    dims += d.dimensions();
    if (const auto* g = std::get_if<GridValues>(&d.dist.kind)) combinations *= g->values.size();
    if (const auto* ch = std::get_if<Choice>(&d.dist.kind)) combinations *= ch->options.size();
  }
  os << "# sampling: " << kSamplingNames[static_cast<std::size_t>(c.sampling)] << ", " << c.runs << " runs, seed "
     << c.seed << ", " << dims << " sampled dimension(s)";
  if (c.sampling == SamplingMethod::grid) {
    os << ", " << combinations << " combination(s) x " << c.grid_repeats << " repeat(s)";
  }
  os << "\n# body truth trajectory shared by every run: " << (trajectory_shared(c) ? "yes" : "no")
     << "; radar IMU truth shared: " << (radar_truth_shared(c) ? "yes" : "no") << "\n";
  return os.str();
}

}  // namespace navmc::engine
