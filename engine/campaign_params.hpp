#pragma once
/// @file campaign_params.hpp
/// The campaign's parameter table (engine-private): every simple key of the file — the
/// sensors, the filters' tuning, the scenario's rates and duration, the start, the wind and
/// the airframe, and the epoch — declared once, with its unit and SI conversion, its range, its side, its kind,
/// whether it moves the trajectory, the truth source it belongs to, and how it reaches the
/// field of a RunSetup. The reader (campaign_read.cpp), the description (campaign_describe.cpp),
/// the dispersion targets and apply_sample (campaign_params.cpp) all iterate it, and
/// tests/engine/campaign_readme_test.cpp checks campaigns/README.md's key tables against it.
///
/// The keys of the sections outside a RunSetup ([campaign], [record], [analysis]) are in the
/// same table and reach the Campaign instead (campaign_level()); they are never dispersible.
/// Keys that are not one field (the truth source and the route, which decide what the other
/// keys mean, the legs and waypoint arrays, the satellite files, the dispersions) keep their
/// own reading code. The start and duration of the `[[scenario.outages]]` and
/// `[[scenario.gnss_events]]` arrays are in the table as element keys (Param::array): one
/// entry serves every element, and its dispersion target names the element
/// (`scenario.outages[0].start_s`).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/campaign.hpp"
#include "engine/campaign_internal.hpp"
#include "engine/toml_reader.hpp"

namespace navmc::engine::campaign_detail {

/// A file unit and its conversion to SI: si = file × to_si.
struct Unit {
  std::string udunits;  ///< of the file's value ("degree", "ft", "m", "1"); "" for presets and flags
  std::string short_name;  ///< as campaigns/README.md and the messages write it ("deg", "ft", "m/s")
  std::string si;          ///< the SI unit the RunSetup holds ("rad", "m")
  double to_si = 1.0;
  /// Key-name suffixes of the file unit and of the SI unit ("_deg" and "_rad"; equal when the
  /// file unit is SI): the description names each value by its SI key.
  std::string file_suffix, si_suffix;
};

/// Which side of a RunSetup a key sets.
enum class Side {
  world,    ///< scenario.*: the world only, no prefix
  filter,   ///< filters.*: the software only, no prefix
  sensors,  ///< sensors.*: both, or one with a truth./filter. prefix
};

enum class ParamKind { number, integer, vec3, preset, flag, time, string, strings, numbers };

/// One key of the file.
struct Param {
  std::string path;  ///< e.g. "sensors.gnss.mask_deg"
  ParamKind kind = ParamKind::number;
  Unit unit;
  /// The value's range in the file's unit (each component of a vec3): the reader, the
  /// dispersion application and the documentation share this one rule.
  Range range = Range::any();
  bool allow_inf = false;  ///< correlation times: also inf (TOML's inf or "inf"), a constant per run
  bool is_rate = false;    ///< a rate [Hz] whose period must be a whole number of ns
  Side side = Side::sensors;
  bool dispersible = true;
  bool changes_trajectory = false;  ///< a dispersion of it moves the body truth trajectory
  std::optional<TruthSource> truth_only;  ///< the truth source it belongs to; nullopt: both
  std::vector<std::string> options;       ///< presets: the allowed names
  /// The description's comment after the unit; "{file}" is replaced by the value in the
  /// file's unit ("rad ({file}), roll, pitch, yaw" → "rad (0, 3, 1 deg), roll, pitch, yaw").
  std::string comment;
  std::string comment_six_dof;  ///< the comment with the 6-DOF truth, if different

  // How the key reaches a RunSetup: `sensors` is the side being read or applied (truth or
  // assumed; unused by scenario.* and filters.* keys). One of these is set, by kind.
  std::function<double&(RunSetup&, SensorSpec&)> number;
  std::function<int&(RunSetup&, SensorSpec&)> integer;
  std::function<Vec3&(RunSetup&, SensorSpec&)> vec3;
  std::function<bool&(RunSetup&, SensorSpec&)> flag;
  std::function<std::int64_t&(RunSetup&, SensorSpec&)> time;
  std::function<std::string(RunSetup&, SensorSpec&)> get_preset;
  std::function<void(RunSetup&, SensorSpec&, const std::string&)> set_preset;
  /// A comment computed from the setting (replaces `comment`), e.g. the oscillator's h0, h-2.
  std::function<std::string(const RunSetup&, const SensorSpec&)> dynamic_comment;
  /// The model's own validation after a dispersion set the value; throws ConfigError.
  std::function<void(RunSetup&, SensorSpec&)> validate;

  // Keys outside a RunSetup ([campaign], [record], [analysis]) reach the Campaign instead.
  bool required = false;  ///< the file must give it (no default)
  std::function<double&(Campaign&)> campaign_number;
  std::function<std::int64_t(const Campaign&)> get_campaign_integer;
  std::function<void(Campaign&, std::int64_t)> set_campaign_integer;
  std::function<std::string(const Campaign&)> get_campaign_text;  ///< string and preset kinds
  std::function<void(Campaign&, const std::string&)> set_campaign_text;
  std::function<std::vector<std::string>&(Campaign&)> campaign_strings;  ///< strings kind
  std::function<std::vector<double>&(Campaign&)> campaign_numbers;       ///< numbers kind (SI; range in the file's unit)
  /// A rule of the value beyond its range (e.g. a name must not be empty): "" if it holds.
  std::function<std::string(const Campaign&)> campaign_rule;
  /// The description's comment computed from the campaign (replaces `comment`).
  std::function<std::string(const Campaign&)> campaign_comment;
  bool campaign_level() const {
    return campaign_number || get_campaign_integer || get_campaign_text || campaign_strings || campaign_numbers;
  }

  // Keys of an element of an array of tables (`[[scenario.outages]]`): `array` is the
  // array's path (= section()); element i's key and dispersion target is `array[i].key`.
  std::string array;
  /// The value of element i (number kind); throws ConfigError if the setup has no element i.
  std::function<double&(RunSetup&, std::size_t)> element_number;
  bool element() const { return !array.empty(); }
  /// `array[index].key`; with index "i" the pattern campaigns/README.md lists under Targets.
  std::string element_path(const std::string& index) const { return array + "[" + index + "]." + key(); }

  std::string section() const { return path.substr(0, path.rfind('.')); }
  std::string key() const { return path.substr(path.rfind('.') + 1); }
  /// The key the description names the SI value by ("mask_deg" → "mask_rad").
  std::string si_key() const;
  /// Whether the key belongs to a campaign with this truth source.
  bool applies_to(TruthSource truth) const { return !truth_only || *truth_only == truth; }
};

/// The table, in the order keys are read within each section and dispersion targets listed.
const std::vector<Param>& params();
/// The entry of `path` (no prefix); nullptr if the table has none.
const Param* find_param(std::string_view path);
/// The entry a dispersion target (no prefix) sets, and for an element key its index:
/// "scenario.outages[2].start_s" → (scenario.outages.start_s, 2). Null if none.
std::pair<const Param*, std::size_t> find_target_param(std::string_view target);

/// The rule outage `i` of `setup` breaks, as (its key, the rule with the values), or nullopt:
/// start + duration ≤ scenario.duration_s, and `gnss` only with the loosely coupled EGI (the
/// ranges are the table's). Shared by phase 3 and apply_sample (a dispersed start or duration).
std::optional<std::pair<std::string, std::string>> outage_violation(const RunSetup& setup, std::size_t i);
/// The same for GNSS event `i`: start + duration ≤ scenario.duration_s (key duration_s), and
/// the satellite receiver under an EGI filter (key kind). The kind's own values are checked
/// when read.
std::optional<std::pair<std::string, std::string>> gnss_event_violation(const RunSetup& setup, std::size_t i);
/// The number of elements of the array of tables `array` ("scenario.outages",
/// "scenario.gnss_events") in `setup`.
std::size_t element_count(const RunSetup& setup, const std::string& array);
/// Phase 1 of one element key of element `index` of its array into `setup`.
void read_element_param(Section& s, const Param& p, RunSetup& setup, std::size_t index);

/// Phase 1 of one key into `setup` (`sensors`: the side read, normally setup.truth): its
/// type, range, options, and for rates a whole-ns period. An absent key keeps the value
/// the setup already holds.
void read_param(Section& s, const Param& p, RunSetup& setup, SensorSpec& sensors);
/// Every key of `section` that applies to `truth`, in table order.
void read_section(Section& s, const std::string& section, RunSetup& setup, SensorSpec& sensors, TruthSource truth);

/// Phase 1 of every key of a section outside a RunSetup ("campaign", "record", "analysis",
/// "analysis.scale_factor_converged_ppm") into `c`, in table order.
void read_campaign_section(Section& s, const std::string& section, Campaign& c);
/// The description's value of such a key (SI) and its comment.
std::string campaign_value_text(const Param& p, const Campaign& c);
std::string campaign_param_comment(const Param& p, const Campaign& c);

/// The description's value of a key (SI; presets quoted, epochs as RFC 3339) and its comment.
/// They only read, through the same accessors the reader writes with (the description works
/// on a copy of the nominal setup).
std::string param_value_text(const Param& p, RunSetup& setup, SensorSpec& sensors);
std::string param_comment(const Param& p, RunSetup& setup, SensorSpec& sensors);

}  // namespace navmc::engine::campaign_detail
