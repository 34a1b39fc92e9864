/// @file campaign_read.cpp
/// Phases 1 and 2 of reading a campaign file (campaigns/README.md documents the format key by
/// key), and parse_campaign(), which runs the three phases:
///  1. every key is read with its type and its own range (TableReader, toml_reader.hpp; the
///     simple keys through the parameter table, campaign_params.hpp);
///  2. `finish()` reports any key that was never asked for (misspellings);
///  3. rules between keys (campaign_checks.cpp): the trajectory's feasibility, rates that
///     must divide each other, the sampler's settings (a grid's combinations × repeats = runs).
/// Every error is a CampaignError at the offending value.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "engine/campaign_internal.hpp"
#include "engine/campaign_params.hpp"
#include "engine/groups.hpp"

namespace navmc::engine {
namespace campaign_detail {

// ---- reading -------------------------------------------------------------------------------

const toml::table& empty_table() {
  static const toml::table kEmpty;
  return kEmpty;
}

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

double read_tau(Section& s, std::string_view key, double fallback, const Range& range) {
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
  return s.r.number(key, range);
}

/// The period of a rate key, with period_from_rate_hz's rule as the error.
Ticks rate_period(const Section& s, std::string_view key, double rate_hz) {
  try {
    return period_from_rate_hz(rate_hz, std::string(key));
  } catch (const ConfigError& e) {
    s.fail(key, e.rule() + " (got " + e.value() + ")");
  }
}


namespace {

/// The altitude of a start or a waypoint: `alt_ft` or `alt_m` (not both); `required` makes
/// alt_ft the missing key's name when neither is given.
void read_alt(Section& s, double& h_m, std::string& alt_key, bool required) {
  if (s.has("alt_ft") && s.has("alt_m")) s.fail("alt_m", "give the altitude once: alt_ft or alt_m, not both");
  if (s.has("alt_m")) {
    h_m = s.r.number("alt_m");
    alt_key = "alt_m";
  } else if (s.has("alt_ft") || required) {
    h_m = s.r.number("alt_ft") * units::kFoot_m;
    alt_key = "alt_ft";
  }
  for (const char* k : {"alt_ft", "alt_m"}) (void)s.r.number(k, 0.0);  // known here
}

/// `[scenario.start]` of either truth, through the parameter table. The kinematic start's
/// speed is over the ground (`speed_mps`), the 6-DOF start's is the true airspeed it trims at
/// (`airspeed_mps`); each rejects the other's. `heading_deg` is the ground track for both (the
/// 6-DOF body heading differs from it by the wind-correction angle).
void read_start(Section& s, RunSetup& setup, std::string& alt_key) {
  const bool six = setup.scenario.is_six_dof();
  if (six && s.has("speed_mps")) {
    s.fail("speed_mps", "is the kinematic truth's speed over the ground; the 6-DOF start (truth = \"aircraft_6dof\") "
                        "takes airspeed_mps, the true airspeed it is trimmed at");
  }
  if (!six && s.has("airspeed_mps")) {
    s.fail("airspeed_mps", "is used with truth = \"aircraft_6dof\" only (the kinematic start takes speed_mps, "
                           "the speed over the ground)");
  }
  std::vector<const Param*> keys;
  for (const Param& p : params()) {
    if (p.section() == "scenario.start" && p.applies_to(setup.scenario.truth)) keys.push_back(&p);
  }
  for (const Param* p : keys) {
    if (p->key() == "alt_ft") {
      read_alt(s, p->number(setup, setup.truth), alt_key, false);
    } else if (s.has(p->key())) {
      read_param(s, *p, setup, setup.truth);
    }
  }
  // Mark the keys asked even when absent, so that finish() lists them as known here.
  for (const Param* p : keys) {
    if (p->key() != "alt_ft") s.mark(p->key());
  }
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

aircraft::Leg read_leg(Section& s) {
  aircraft::Leg L;
  const std::string heading = s.r.choice("heading", kHeadingNames, "hold");
  L.heading = enum_of<aircraft::HeadingManeuver>(kHeadingNames, heading);
  L.duration_s = s.r.number("duration_s", 0.0, Range::non_negative());
  // Keys of another maneuver are mistakes, not silently ignored settings.
  const auto only = [&](const char* key, bool used, const char* rule) {
    if (s.has(key) && !used) s.fail(key, rule);
  };
  const bool turn = L.heading == aircraft::HeadingManeuver::turn;
  const bool weave = L.heading == aircraft::HeadingManeuver::weave;
  const bool wing_rock = L.heading == aircraft::HeadingManeuver::wing_rock;
  for (const char* k : {"heading_change_deg", "turn_rate_dps", "bank_deg", "ramp_s"}) {
    only(k, turn, "is used by heading = \"turn\" legs only");
  }
  for (const char* k : {"weave_amplitude_deg", "weave_period_s"}) {
    only(k, weave, "is used by heading = \"weave\" legs only");
  }
  for (const char* k : {"wing_rock_bank_deg", "wing_rock_period_s"}) {
    only(k, wing_rock, "is used by heading = \"wing_rock\" legs only");
  }
  only("gamma_ramp_s", s.has("gamma_deg"), "is used with gamma_deg only");
  only("speed_ramp_s", s.has("speed_mps"), "is used with speed_mps only");

  L.heading_change_rad = s.r.number("heading_change_deg", 0.0) * kDeg_rad;
  if (s.has("turn_rate_dps")) L.turn_rate_rps = s.r.number("turn_rate_dps", Range::positive()) * kDeg_rad;
  if (s.has("bank_deg")) L.bank_rad = s.r.number("bank_deg", Range::positive()) * kDeg_rad;
  L.ramp_s = s.r.number("ramp_s", L.ramp_s, Range::positive());
  L.weave_amplitude_rad = s.r.number("weave_amplitude_deg", 0.0) * kDeg_rad;
  L.weave_period_s = s.r.number("weave_period_s", 0.0, Range::positive());
  L.wing_rock_bank_rad = s.r.number("wing_rock_bank_deg", 0.0) * kDeg_rad;
  L.wing_rock_period_s = s.r.number("wing_rock_period_s", 0.0, Range::positive());
  if (s.has("gamma_deg")) L.gamma_rad = s.r.number("gamma_deg", Range::in_range(-90.0, 90.0)) * kDeg_rad;
  L.gamma_ramp_s = s.r.number("gamma_ramp_s", 0.0, Range::non_negative());
  if (s.has("speed_mps")) L.speed_mps = s.r.number("speed_mps", Range::positive());
  L.speed_ramp_s = s.r.number("speed_ramp_s", 0.0, Range::non_negative());
  for (const char* k : {"turn_rate_dps", "bank_deg", "gamma_deg", "speed_mps"}) (void)s.r.number(k, 0.0);
  return L;
}

/// One `[[scenario.gnss_events]]` table: its kind and the kind's values (the start and the
/// duration are the parameter table's). The keys of another kind are mistakes.
gnss::GnssEvent read_gnss_event(Section& s) {
  using Kind = gnss::GnssEvent::Kind;
  gnss::GnssEvent e;
  e.kind = enum_of<Kind>(gnss_event_kind_names(), s.r.choice("kind", gnss_event_kind_names()));
  const std::pair<const char*, Kind> owners[] = {{"mask_deg", Kind::mask}, {"prns", Kind::remove},
                                                 {"keep", Kind::keep},     {"prn", Kind::step},
                                                 {"step_m", Kind::step}};
  for (const auto& [key, owner] : owners) {
    if (s.has(key) && e.kind != owner) {
      s.fail(key, "is used by kind = \"" + name_of(gnss_event_kind_names(), owner) + "\" events only (this one is \"" +
                      name_of(gnss_event_kind_names(), e.kind) + "\")");
    }
  }
  constexpr double kMaxPrn = gnss::kMaxGpsPrn;
  switch (e.kind) {
    case Kind::mask: e.mask_rad = s.r.number("mask_deg", Range::half_open(0.0, 90.0)) * kDeg_rad; break;
    case Kind::remove: {
      const toml::node* n = s.node("prns");
      s.mark("prns");
      const auto* arr = n ? n->as_array() : nullptr;
      if (!arr) {
        if (!n) s.fail("prns", "is required with kind = \"remove\": the PRNs lost, e.g. prns = [5, 12]");
        s.fail("prns", "must be an array of PRNs (got " + type_name(*n) + ")");
      }
      if (arr->empty()) s.fail("prns", "must name at least one PRN");
      for (std::size_t k = 0; k < arr->size(); ++k) {
        const toml::node& x = *arr->get(k);
        const std::string path = s.path("prns") + "[" + std::to_string(k) + "]";
        const auto* v = x.as_integer();
        if (!v) s.fail_node(x, path, "must be an integer PRN (got " + type_name(x) + ")");
        const std::int64_t prn = v->get();
        if (prn < 1 || prn > gnss::kMaxGpsPrn) {
          s.fail_node(x, path, "must be a GPS PRN in [1, 32] (got " + std::to_string(prn) + ")");
        }
        if (std::find(e.prns.begin(), e.prns.end(), prn) != e.prns.end()) {
          s.fail_node(x, path, "lists PRN " + std::to_string(prn) + " twice");
        }
        e.prns.push_back(static_cast<int>(prn));
      }
      break;
    }
    case Kind::keep: e.keep = static_cast<int>(s.r.integer("keep", Range::in_range(0.0, kMaxPrn))); break;
    case Kind::step:
      e.prn = static_cast<int>(s.r.integer("prn", Range::in_range(0.0, kMaxPrn)));
      e.step_m = s.r.number("step_m");
      break;
  }
  // Known here, for finish()'s list.
  for (const auto& [key, owner] : owners) s.mark(key);
  return e;
}

/// `[scenario.wind]` and the airframe keys of the 6-DOF truth.
void read_six_dof(Readers& rd, RunSetup& setup) {
  Section& s = rd.scenario;
  for (const char* key : {"scenario.dynamics_rate_hz", "scenario.integration_substeps", "scenario.xcg"}) {
    read_param(s, *find_param(key), setup, setup.truth);
  }
  rd.wind = s.sub("wind");
  read_section(rd.wind, "scenario.wind", setup, setup.truth, setup.scenario.truth);
}

void read_scenario(Readers& rd, RunSetup& setup) {
  Section& s = rd.scenario;
  ScenarioSpec& sc = setup.scenario;
  const std::string truth =
      s.r.choice("truth", truth_source_names(), name_of(truth_source_names(), sc.truth));
  sc.truth = enum_of<TruthSource>(truth_source_names(), truth);
  const bool six = sc.is_six_dof();
  const std::vector<std::string>& routes = six ? kSixDofRouteNames : kKinematicRouteNames;
  const std::string route = s.r.choice("route", route_names(), six ? "paper_route" : name_of(route_names(), sc.route));
  sc.route = enum_of<ScenarioSpec::Route>(route_names(), route);
  if (std::find(routes.begin(), routes.end(), route) == routes.end()) {
    s.fail("route", "\"" + route + "\" is a route of truth = \"" + (six ? "kinematic" : "aircraft_6dof") +
                        "\"; truth = \"" + truth + "\" flies: " + list_text(routes));
  }
  rd.explicit_legs = sc.route == ScenarioSpec::Route::legs;
  rd.explicit_waypoints = sc.route == ScenarioSpec::Route::waypoints;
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

  using Route = ScenarioSpec::Route;
  if (!six) {
    if (sc.route == Route::paper_weave_north) sc.trajectory = aircraft::paper_weave_north();
    if (sc.route == Route::closure_2g) sc.trajectory = aircraft::closure_2g();
    if (sc.route == Route::alignment_straight) sc.trajectory = aircraft::alignment_straight();
    if (sc.route == Route::alignment_wing_rock) sc.trajectory = aircraft::alignment_wing_rock();
    if (sc.route == Route::alignment_s_turns) sc.trajectory = aircraft::alignment_s_turns();
  } else {
    // The preset's start, route, airframe, autopilot and rates (paper_route()'s for explicit
    // waypoints, which replace its route).
    switch (sc.route) {
      case Route::alignment_straight: sc.six_dof.flight = aircraft::alignment_straight_route(); break;
      case Route::alignment_wing_rock: sc.six_dof.flight = aircraft::alignment_wing_rock_route(); break;
      case Route::alignment_s_turns: sc.six_dof.flight = aircraft::alignment_s_turns_route(); break;
      default: sc.six_dof.flight = aircraft::paper_route(); break;
    }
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
  read_start(rd.start, setup, rd.alt_key);

  if (!six && !rd.explicit_legs && s.has("legs")) {
    s.fail("legs", "is used with route = \"legs\" only (route = \"" + route + "\" is a preset)");
  }
  if (rd.explicit_legs && !s.has("legs")) s.fail("legs", "is required with route = \"legs\": give [[scenario.legs]]");
  if (rd.explicit_legs) {
    rd.legs = s.subs("legs");
    sc.trajectory.legs.clear();
    for (Section& leg : rd.legs) sc.trajectory.legs.push_back(read_leg(leg));
  }
  if (six && !rd.explicit_waypoints && s.has("waypoints")) {
    s.fail("waypoints", "is used with route = \"waypoints\" only (route = \"" + route + "\" is a preset)");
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

  // duration_s stays 0 when absent: phase 3 sets the truth source's default.
  for (const char* key : {"scenario.truth_rate_hz", "scenario.duration_s"}) {
    read_param(s, *find_param(key), setup, setup.truth);
  }
  if (six) read_six_dof(rd, setup);

  // [[scenario.outages]]: the aiding kind here, the numbers through the table.
  rd.outages = s.subs("outages");
  for (std::size_t i = 0; i < rd.outages.size(); ++i) {
    Section& o = rd.outages[i];
    AidingOutage out;
    out.aiding = enum_of<AidingOutage::Aiding>(outage_aiding_names(), o.r.choice("aiding", outage_aiding_names()));
    sc.outages.push_back(out);
    for (const Param& p : params()) {
      if (p.array == "scenario.outages") read_element_param(o, p, setup, i);
    }
  }

  // [[scenario.gnss_events]]: the kind and its values here, the start and duration through the table.
  rd.gnss_events = s.subs("gnss_events");
  for (std::size_t i = 0; i < rd.gnss_events.size(); ++i) {
    sc.gnss_events.push_back(read_gnss_event(rd.gnss_events[i]));
    for (const Param& p : params()) {
      if (p.array == "scenario.gnss_events") read_element_param(rd.gnss_events[i], p, setup, i);
    }
  }

  sc.epoch_ns = kDefaultEpoch_ns;
  read_param(s, *find_param("scenario.epoch"), setup, setup.truth);
}

void read_sensors(Readers& rd, RunSetup& setup) {
  const TruthSource truth = setup.scenario.truth;
  read_section(rd.radar_imu, "sensors.radar_imu", setup, setup.truth, truth);
  read_section(rd.egi, "sensors.egi", setup, setup.truth, truth);
  read_section(rd.gnss, "sensors.gnss", setup, setup.truth, truth);
}

// ---- dispersions ----------------------------------------------------------------------------

/// The target of a base (no prefix): a table key, or an element key with its index.
const TargetInfo* find_base(std::string_view base) { return find_target(base); }

/// A distribution parameter: one number (a scalar target, or broadcast to every component
/// of a vec3 target) or one per component.
struct DistParam {
  std::array<double, 3> v{};
  bool vector = false;
};

DistParam read_dist_param(Section& s, std::string_view key, TargetKind kind,
                          std::optional<double> fallback = std::nullopt) {
  const toml::node* n = s.node(key);
  if (!n && fallback) {
    (void)s.r.number(key, 0.0);
    return DistParam{{*fallback, *fallback, *fallback}, false};
  }
  if (kind == TargetKind::vec3 && n && n->is_array()) return DistParam{s.r.vec3(key), true};
  if (kind == TargetKind::vec3 && n && !n->is_number()) {
    s.fail(key, "must be a number or an array of 3 numbers (got " + type_name(*n) + ")");
  }
  const double x = s.r.number(key);
  return DistParam{{x, x, x}, false};
}

/// The text of the kinds for "needs one of".
std::string kinds_text() { return list_text(kKindNames); }

/// Reads one [dispersions] entry (phase 1: types, kinds against the target, options).
ParsedDispersion read_dispersion(Section& ds, const std::string& target, SamplingMethod sampling,
                                 const std::string& truth) {
  const auto [prefix, base_view] = split_prefix(target);
  const std::string base(base_view);
  const TargetInfo* info = find_base(base);
  if (!info) {
    std::vector<std::string> known, spellings;  // spellings: with the prefixes a target takes
    for (const TargetInfo& t : dispersion_targets()) {
      known.push_back(t.target);
      spellings.push_back(t.target);
      if (t.prefixable) {
        spellings.push_back("truth." + t.target);
        spellings.push_back("filter." + t.target);
      }
    }
    const std::string hint = did_you_mean(target, spellings);
    ds.fail(target, "unknown dispersion target (" +
                        (hint.empty() ? "known: " + list_text(known) + "; sensors.* also as truth.sensors.* or filter.sensors.*"
                                      : hint) +
                        ")");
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
  const auto set = [&](const std::vector<DistParam>& params, auto make) {
    for (const DistParam& p : params) per_component = per_component || p.vector;
    for (int c = 0; c < 3; ++c) dist[c] = make(c);
  };

  if (kind == "fixed") {
    const DistParam x = read_dist_param(s, "fixed", info->kind);
    set({x}, [&](int c) { return Distribution(Fixed{x.v[c]}); });
    if (sampling == SamplingMethod::grid) {
      dist[0] = GridValues{{x.v[0]}};  // a one-point grid: the same value in every run
    }
  } else if (kind == "uniform") {
    const toml::node* n = s.node("uniform");
    DistParam lo, hi;
    if (n->is_array()) {
      const std::vector<double> v = s.r.numbers("uniform");
      if (v.size() != 2) s.fail("uniform", "must be [lo, hi] (got " + std::to_string(v.size()) + " elements)");
      lo = DistParam{{v[0], v[0], v[0]}, false};
      hi = DistParam{{v[1], v[1], v[1]}, false};
    } else {
      if (!n->is_table()) s.fail("uniform", "must be [lo, hi] or { lo = ..., hi = ... } (got " + type_name(*n) + ")");
      Section u = s.sub("uniform");
      lo = read_dist_param(u, "lo", info->kind);
      hi = read_dist_param(u, "hi", info->kind);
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
    const DistParam mean = read_dist_param(p, "mean", info->kind), sigma = read_dist_param(p, "sigma", info->kind);
    set({mean, sigma}, [&](int c) { return Distribution(Normal{mean.v[c], sigma.v[c]}); });
  } else if (kind == "truncated_normal") {
    Section p = s.sub("truncated_normal");
    const DistParam mean = read_dist_param(p, "mean", info->kind), sigma = read_dist_param(p, "sigma", info->kind);
    const DistParam lo = read_dist_param(p, "lo", info->kind, -kInf), hi = read_dist_param(p, "hi", info->kind, kInf);
    set({mean, sigma, lo, hi},
        [&](int c) { return Distribution(TruncatedNormal{mean.v[c], sigma.v[c], lo.v[c], hi.v[c]}); });
  } else if (kind == "lognormal") {
    Section p = s.sub("lognormal");
    const DistParam mu = read_dist_param(p, "mu", info->kind), sigma = read_dist_param(p, "sigma", info->kind);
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
}  // namespace
}  // namespace campaign_detail

using namespace campaign_detail;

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
    read_campaign_section(rd.campaign, "campaign", c);

    rd.scenario = rd.root.sub("scenario");
    read_scenario(rd, c.nominal);

    Section sensors = rd.root.sub("sensors");
    rd.radar_imu = sensors.sub("radar_imu");
    rd.egi = sensors.sub("egi");
    rd.gnss = sensors.sub("gnss");
    read_sensors(rd, c.nominal);
    load_constellation(rd.gnss, c);
    Section egi_imu = sensors.sub("egi_imu");
    read_section(egi_imu, "sensors.egi_imu", c.nominal, c.nominal.truth, c.nominal.scenario.truth);
    c.nominal.assumed = c.nominal.truth;

    Section filters = rd.root.sub("filters");
    rd.filters_radar = filters.sub("radar");
    rd.filters_egi = filters.sub("egi");
    read_section(rd.filters_radar, "filters.radar", c.nominal, c.nominal.truth, c.nominal.scenario.truth);
    read_section(rd.filters_egi, "filters.egi", c.nominal, c.nominal.truth, c.nominal.scenario.truth);

    rd.record = rd.root.sub("record");
    read_campaign_section(rd.record, "record", c);
    Section analysis = rd.root.sub("analysis");
    read_campaign_section(analysis, "analysis", c);
    Section sf = analysis.sub("scale_factor_converged_ppm");
    read_campaign_section(sf, "analysis.scale_factor_converged_ppm", c);
    Section limits = rd.root.sub("limits");
    read_campaign_section(limits, "limits", c);

    rd.dispersions = rd.root.sub("dispersions");
    std::vector<ParsedDispersion> parsed;
    for (const std::string& target : rd.dispersions.r.keys()) {
      parsed.push_back(read_dispersion(rd.dispersions, target, c.sampling,
                                       name_of(truth_source_names(), c.nominal.scenario.truth)));
      c.dispersions.push_back(parsed.back().d);
    }

    // Phase 2: keys never asked for.
    rd.root.r.finish();

    // Phase 3: rules between keys.
    check_scenario(rd, root, file, c.nominal.scenario);
    check_models(root, file, c.nominal.truth);
    check_rates(rd, c);
    check_analysis(analysis, c);
    check_outages(rd, c);
    check_gnss_events(rd, c);
    check_dispersions(rd, root, file, parsed, c);
    check_gnss_coverage(rd, c, parsed);
    try {
      (void)make_groupings(c);
    } catch (const ConfigError& e) {
      analysis.fail("group_by", e.value() + " " + e.rule());
    }
    check_navigators(root, file, c);
    check_limits(rd, c);
  } catch (const CampaignError& e) {
    throw relocate(e, root);
  }
  return c;
}

}  // namespace navmc::engine
