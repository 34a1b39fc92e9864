/// @file campaign_spec.cpp
/// The campaign's shared helpers (campaign_internal.hpp): value text, key paths and the
/// positions of errors, RFC 3339 time; and the public helpers of campaign.hpp that are not
/// reading, checking or describing: the wind vector, the 6-DOF flight configuration, the
/// enum names, epochs as text, the sharing rules and the sampler.

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/text_file.hpp"
#include "earth/earth.hpp"
#include "engine/campaign_internal.hpp"

namespace navmc::engine {
namespace campaign_detail {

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

namespace {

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

}  // namespace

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


}  // namespace campaign_detail

using namespace campaign_detail;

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

bool record_period_fits(Ticks record_period, Ticks aiding_period, Ticks covariance_period) {
  return record_period % aiding_period == 0 ||
         (aiding_period % covariance_period == 0 && record_period % covariance_period == 0);
}

const std::vector<std::string>& outage_aiding_names() {
  static const std::vector<std::string> kNames = {"egi", "gnss"};
  return kNames;
}

const std::vector<std::string>& gnss_event_kind_names() {
  static const std::vector<std::string> kNames = {"mask", "remove", "keep", "step"};
  return kNames;
}

const std::vector<std::string>& truth_source_names() {
  static const std::vector<std::string> kNames = {"kinematic", "aircraft_6dof"};
  return kNames;
}

const std::vector<std::string>& route_names() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names = kRouteNames;
    names.insert(names.end(), kSixDofRouteNames.begin(), kSixDofRouteNames.end());
    return names;
  }();
  return kNames;
}

const std::vector<std::string>& estimator_type_names() {
  static const std::vector<std::string> kNames = {nav::to_string(nav::EstimatorType::ekf),
                                                  nav::to_string(nav::EstimatorType::ukf)};
  return kNames;
}

const std::vector<std::string>& aiding_error_model_names() {
  static const std::vector<std::string> kNames = {
      nav::to_string(nav::AidingErrorModel::white), nav::to_string(nav::AidingErrorModel::inflated),
      nav::to_string(nav::AidingErrorModel::augmented), nav::to_string(nav::AidingErrorModel::schmidt)};
  return kNames;
}

const std::vector<std::string>& vibration_names() {
  static const std::vector<std::string> kNames = {"off", "nose"};
  return kNames;
}

std::optional<std::int64_t> parse_epoch_utc(const std::string& text) {
  const std::optional<toml::date_time> dt = parse_rfc3339(text);
  if (!dt) return std::nullopt;
  return utc_ns(*dt);
}

std::string format_epoch_utc(std::int64_t epoch_ns) { return format_calendar(epoch_ns) + "Z"; }

std::string campaign_name_violation(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > 200) return "must be at most 200 bytes (it names the results file)";
  if (name.front() == '.') return "must not start with '.' (it names the file results/<name>.h5)";
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '/' || ch == '\\') return "must not contain '/' or '\\' (it names the file results/<name>.h5, in that folder)";
    if (u < 0x20 || u == 0x7f) return "must not contain control characters (it names the file results/<name>.h5)";
  }
  return "";
}

Campaign load_campaign(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  std::string text;
  try {
    text = read_text_file(path, path.string(), kMaxCampaignFileBytes, "a campaign file");
  } catch (const DataFileError& e) {
    throw CampaignError(path.string(), 0, 0, "", e.rule());
  }
  return parse_campaign(text, path.string(), overrides);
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
  if (campaign.nominal.truth.radar_vibration != SensorSpec::Vibration::off) return false;  // random per run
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

}  // namespace navmc::engine
