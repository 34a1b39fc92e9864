/// @file campaign_checks.cpp
/// Phase 3 of reading a campaign file: the rules between keys. The trajectory's feasibility
/// (the kinematic route's length, the 6-DOF flight's validation and trim), rates that must
/// divide each other, the models' own validation of the nominal sensors, the satellite data's
/// coverage of the flight, and the dispersions' sampler settings. Errors that models report as
/// ConfigError (field names in SI, e.g. "legs[1].bank_rad") are mapped back to the file's key
/// (scenario.legs[1].bank_deg) and keep the model's field and rule in the rule text.

#include <algorithm>
#include <charconv>
#include <cmath>

#include "aircraft/f16_trim.hpp"
#include "core/text_file.hpp"
#include "engine/campaign_internal.hpp"
#include "engine/campaign_params.hpp"
#include "engine/navigator_factory.hpp"
#include "gnss/constellation.hpp"

namespace navmc::engine::campaign_detail {
namespace {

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

/// `period` (of `key` in `s`) must be a whole multiple of `base` (the rate it must divide).
void require_divides(const Section& s, std::string_view key, Ticks period, Ticks base, const std::string& what) {
  if (period % base != 0) {
    s.fail(key, "must divide " + what + " (its period must be a whole number of " + num(to_seconds(base)) +
                    " s periods; got " + num(to_seconds(period)) + " s)");
  }
}

}  // namespace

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

void check_rates(Readers& rd, const Campaign& c) {
  const RunSetup& n = c.nominal;
  const Ticks truth = period_from_rate_hz(n.scenario.truth_rate_hz, "truth_rate_hz");
  const std::string truth_rate = "truth_rate_hz = " + num(n.scenario.truth_rate_hz) + " Hz";
  const Ticks egi = period_from_rate_hz(n.truth.egi.rate_hz, "rate_hz");
  const Ticks gnss = period_from_rate_hz(n.truth.gnss.rate_hz, "rate_hz");
  const bool lc = n.truth.egi_filter();
  if (n.truth.egi_mode == SensorSpec::EgiMode::tightly_coupled &&
      n.truth.gnss_source != SensorSpec::GnssSource::satellites) {
    rd.egi.fail("mode", "\"tightly_coupled\" needs sensors.gnss.source = \"satellites\" (its filter takes each "
                        "satellite's pseudorange and rate)");
  }
  require_divides(rd.egi, "rate_hz", egi, truth, truth_rate);
  if (lc) require_divides(rd.gnss, "rate_hz", gnss, truth, truth_rate);
  require_divides(rd.filters_radar, "covariance_rate_hz",
                  period_from_rate_hz(n.radar_filter.covariance_rate_hz, "covariance_rate_hz"), truth, truth_rate);
  require_divides(rd.filters_egi, "covariance_rate_hz",
                  period_from_rate_hz(n.egi_filter.covariance_rate_hz, "covariance_rate_hz"), truth, truth_rate);
  const Ticks record = period_from_rate_hz(c.record.timeseries_rate_hz, "timeseries_rate_hz");
  require_divides(rd.record, "timeseries_rate_hz", record, truth, truth_rate);
  // The covariance must be current at every record epoch (record_period_fits()).
  const auto fits = [&](const char* filter, Ticks aiding, const std::string& aiding_key, double aiding_hz,
                        double cov_hz) {
    const Ticks cov = period_from_rate_hz(cov_hz, "covariance_rate_hz");
    if (record_period_fits(record, aiding, cov)) return;
    rd.record.fail("timeseries_rate_hz",
                   "its period must be a whole number of the " + std::string(filter) + " filter's aiding periods (" +
                       aiding_key + " = " + num(aiding_hz) + " Hz), or of its covariance periods (filters." + filter +
                       ".covariance_rate_hz = " + num(cov_hz) +
                       " Hz) when those divide the aiding period: the filter's covariance must be current at "
                       "every record epoch (got " + num(to_seconds(record)) + " s)");
  };
  fits("radar", egi, "sensors.egi.rate_hz", n.truth.egi.rate_hz, n.radar_filter.covariance_rate_hz);
  if (lc) fits("egi", gnss, "sensors.gnss.rate_hz", n.truth.gnss.rate_hz, n.egi_filter.covariance_rate_hz);
}

void check_analysis(Section& analysis, const Campaign& c) {
  const std::vector<double>& at = c.analysis.attitude_at_s;
  const Ticks record = period_from_rate_hz(c.record.timeseries_rate_hz, "timeseries_rate_hz");
  const double duration_s = c.nominal.scenario.duration_s;
  for (std::size_t i = 0; i < at.size(); ++i) {
    const std::string rule_prefix = "attitude_at_s[" + std::to_string(i) + "] = " + num(at[i]) + " s: ";
    const auto ticks = static_cast<Ticks>(std::llround(at[i] * static_cast<double>(kTicksPerSecond)));
    if (std::abs(to_seconds(ticks) - at[i]) > 1e-9 || ticks % record != 0) {
      analysis.fail("attitude_at_s", rule_prefix + "must be a record epoch, a whole number of record periods (" +
                                         num(to_seconds(record)) + " s, record.timeseries_rate_hz)");
    }
    if (at[i] > duration_s) {
      analysis.fail("attitude_at_s", rule_prefix + "must be <= scenario.duration_s = " + num(duration_s) + " s");
    }
    if (i > 0 && at[i] <= at[i - 1]) analysis.fail("attitude_at_s", rule_prefix + "the times must increase");
  }
}

void check_outages(Readers& rd, const Campaign& c) {
  for (std::size_t i = 0; i < c.nominal.scenario.outages.size(); ++i) {
    if (const auto bad = outage_violation(c.nominal, i)) rd.outages[i].fail(bad->first, bad->second);
  }
}

void check_gnss_events(Readers& rd, const Campaign& c) {
  for (std::size_t i = 0; i < c.nominal.scenario.gnss_events.size(); ++i) {
    if (const auto bad = gnss_event_violation(c.nominal, i)) rd.gnss_events[i].fail(bad->first, bad->second);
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

/// The nominal navigators built as `navmc run` builds them (navigator_plans()): a rule between
/// the filter and the sensor keys that only the navigators check (an unscented filter asked to
/// carry aiding errors as states, a lever arm whose components are each within range but whose
/// length is not) is reported here, at its key, instead of by the run with no line.
void check_navigators(const toml::table& root, const std::string& file, const Campaign& c) {
  try {
    (void)navigator_plans(c);
  } catch (const ConfigError& e) {
    const auto carries_states = [](const FilterSpec& f) {
      return f.type == nav::EstimatorType::ukf && (f.aiding_errors == nav::AidingErrorModel::augmented ||
                                                   f.aiding_errors == nav::AidingErrorModel::schmidt);
    };
    std::string key = "filters.radar";
    if (e.field() == "aiding_errors") {
      key = carries_states(c.nominal.radar_filter) ? "filters.radar.aiding_errors" : "filters.egi.aiding_errors";
      fail_config(root, file, key,
                  ConfigError(e.field(), nav::to_string(carries_states(c.nominal.radar_filter)
                                                            ? c.nominal.radar_filter.aiding_errors
                                                            : c.nominal.egi_filter.aiding_errors),
                              "needs type = \"ekf\": aiding-error states are the extended filter's (the "
                              "unscented filter treats the aiding errors as white)"));
    }
    if (e.field() == "use_position") {
      fail_config(root, file, "filters.radar.use_position", ConfigError(e.field(), "false", e.rule()));
    }
    if (e.field() == "lever_arm_to_egi_s") key = "sensors.radar_imu.lever_arm_m";
    if (e.field() == "antenna_lever_arm_b") key = "sensors.gnss.antenna_lever_arm_m";
    fail_config(root, file, key, ConfigError(e.field(), e.field() + " = " + e.value() + " in SI", e.rule()));
  }
}

/// Phase 3 for a satellite GNSS receiver on a file's satellites: the flight must lie where
/// the files have data (else every epoch would be an outage).
void check_gnss_coverage(Readers& rd, const Campaign& c, const std::vector<ParsedDispersion>& parsed) {
  const SensorSpec& t = c.nominal.truth;
  if (!t.egi_filter() || t.gnss_source != SensorSpec::GnssSource::satellites) return;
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
    if (const auto [param, index] = find_target_param(p.base); param && param->element()) {
      const std::size_t have = element_count(c.nominal, param->array);
      if (index >= have) {
        rd.dispersions.fail(p.d.target, "names element " + std::to_string(index) + " of " + param->array + ", which has " +
                                            std::to_string(have) + " element(s) (counted from 0)");
      }
    }
  }
  for (const ParsedDispersion& p : parsed) {
    try {
      p.d.validate();
    } catch (const ConfigError& e) {
      field_error(e);
    }
  }
  // A Latin hypercube holds a permutation of the runs per dimension: checked against the
  // memory limit before the sampler is built.
  if (c.sampling == SamplingMethod::latin_hypercube && c.runs <= (std::uint64_t{1} << 32)) {  // more: the sampler's rule
    double dims = 0;
    for (const Dispersion& d : c.dispersions) dims += d.dimensions();
    const double bytes = 4.0 * static_cast<double>(c.runs) * dims, limit = memory_limit_bytes(c);
    if (limit > 0 && bytes > limit) {
      rd.campaign.fail("runs", "Latin hypercube sampling of " + std::to_string(c.runs) + " runs in " +
                                   to_error_string(dims) + " dimensions holds " + format_bytes(bytes) +
                                   " of permutations, more than the limit of " + format_bytes(limit) +
                                   " (limits.memory_gib): fewer runs, sampling = \"monte_carlo\", or raise limits.memory_gib");
    }
  }
  try {
    // the sampler's rules, without its O(runs x dimensions) permutations
    (void)DispersionSampler::check(c.dispersions, c.sampling, c.runs, c.grid_repeats);
  } catch (const ConfigError& e) {
    field_error(e);
  }
}
}  // namespace navmc::engine::campaign_detail
