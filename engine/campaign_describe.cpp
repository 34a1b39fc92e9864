/// @file campaign_describe.cpp
/// The resolved campaign as readable text (`navmc validate`): every value in SI with its unit
/// and, for file units that are not SI, the value in the file's unit. The simple keys come
/// from the parameter table (campaign_params.hpp); the route, its legs or waypoints, and the
/// dispersions are described here.

#include <algorithm>
#include <sstream>

#include "engine/campaign_internal.hpp"
#include "engine/campaign_params.hpp"

namespace navmc::engine {
namespace campaign_detail {
namespace {

std::string deg_note(double rad) { return note(rad / kDeg_rad) + " deg"; }

/// One `key = value  # comment` line, comments aligned.
void line(std::ostringstream& os, const std::string& key, const std::string& value, const std::string& comment = {}) {
  std::string l = key + " = " + value;
  if (!comment.empty()) {
    if (l.size() < 40) l.resize(40, ' ');
    l += "  # " + comment;
  }
  os << l << '\n';
}

/// The keys of `section` that apply to the campaign's truth source, from the table.
void describe_section(std::ostringstream& os, const std::string& section, RunSetup& setup, SensorSpec& sensors) {
  for (const Param& p : params()) {
    if (p.section() != section || !p.applies_to(setup.scenario.truth)) continue;
    line(os, p.si_key(), param_value_text(p, setup, sensors), param_comment(p, setup, sensors));
    if (p.path == "scenario.wind.from_deg") {
      line(os, "steady_n_mps", vec_text(flight_config(setup.scenario).wind.steady_n_mps),
           "m/s, the air's velocity N, E, D");
    }
  }
}

/// The keys of a section outside a RunSetup, from the table.
void describe_campaign_section(std::ostringstream& os, const std::string& section, const Campaign& c) {
  for (const Param& p : params()) {
    if (p.section() == section && p.campaign_level()) {
      line(os, p.key(), campaign_value_text(p, c), campaign_param_comment(p, c));
    }
  }
}

/// The kinematic truth's start and legs.
void describe_kinematic(std::ostringstream& os, RunSetup& setup) {
  const ScenarioSpec& sc = setup.scenario;
  os << "\n[scenario.start]\n";
  describe_section(os, "scenario.start", setup, setup.truth);
  for (std::size_t i = 0; i < sc.trajectory.legs.size(); ++i) {
    const aircraft::Leg& L = sc.trajectory.legs[i];
    os << "\n[[scenario.legs]]  # " << i << "\n";
    line(os, "duration_s", num(L.duration_s), L.duration_s == 0.0 ? "s (0 = the turn's own length)" : "s");
    line(os, "heading", quoted(name_of(kHeadingNames, L.heading)));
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
    if (L.heading == aircraft::HeadingManeuver::wing_rock) {
      line(os, "wing_rock_bank_rad", num(L.wing_rock_bank_rad),
           "rad (" + deg_note(L.wing_rock_bank_rad) + "), peak bank, > 0 right first");
      line(os, "wing_rock_period_s", num(L.wing_rock_period_s), "s");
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



/// The 6-DOF truth's start, waypoints (as flown: a relative route moved with its start) and wind.
void describe_six_dof_route(std::ostringstream& os, RunSetup& setup) {
  const ScenarioSpec& sc = setup.scenario;
  const aircraft::FlightConfig f = flight_config(sc);
  os << "\n[scenario.start]\n";
  describe_section(os, "scenario.start", setup, setup.truth);
  for (std::size_t i = 0; i < f.route.size(); ++i) {
    const aircraft::Waypoint& w = f.route[i];
    os << "\n[[scenario.waypoints]]  # " << i
       << (sc.six_dof.route_relative ? " (of the preset, relative to the start)" : "") << "\n";
    line(os, "lat_rad", num(w.pos.lat), "rad (" + deg_note(w.pos.lat) + ")");
    line(os, "lon_rad", num(w.pos.lon), "rad (" + deg_note(w.pos.lon) + ")");
    line(os, "alt_m", num(w.pos.h), "m (" + note(w.pos.h / units::kFoot_m) + " ft)");
    line(os, "airspeed_mps", num(w.airspeed_mps), "m/s, commanded on the leg to this point");
  }
  const aircraft::WingRockConfig& rock = f.autopilot.wing_rock;
  if (rock.bank_rad != 0.0) {
    os << "\n# the route's wing rock (AutopilotConfig::wing_rock), superimposed on the autopilot's bank\n";
    line(os, "# bank_rad", num(rock.bank_rad), "rad (" + deg_note(rock.bank_rad) + "), peak bank, > 0 right first");
    line(os, "# period_s", num(rock.period_s), "s");
    line(os, "# start_s", num(rock.start_s), "s from the flight's start");
    line(os, "# end_s", num(rock.end_s), "s (" + note((rock.end_s - rock.start_s) / rock.period_s) + " cycles)");
  }
  os << "\n[scenario.wind]\n";
  describe_section(os, "scenario.wind", setup, setup.truth);
}

/// The aiding outages: the kind, and the numbers from the table.
void describe_outages(std::ostringstream& os, RunSetup& setup) {
  for (std::size_t i = 0; i < setup.scenario.outages.size(); ++i) {
    const AidingOutage& o = setup.scenario.outages[i];
    os << "\n[[scenario.outages]]  # " << i << "\n";
    line(os, "aiding", quoted(name_of(outage_aiding_names(), o.aiding)),
         o.aiding == AidingOutage::Aiding::egi ? "the radar filter gets no EGI outputs"
                                               : "the EGI filter gets no GNSS fixes");
    for (const Param& p : params()) {
      if (p.array != "scenario.outages") continue;
      const bool end = p.key() == "duration_s";
      line(os, p.key(), num(p.element_number(setup, i)),
           end ? p.comment + ", until " + note(o.start_s + o.duration_s) + " s (a message then is delivered)" : p.comment);
    }
  }
}

/// The GNSS events: the kind and its values, and the numbers from the table.
void describe_gnss_events(std::ostringstream& os, RunSetup& setup) {
  using Kind = gnss::GnssEvent::Kind;
  for (std::size_t i = 0; i < setup.scenario.gnss_events.size(); ++i) {
    const gnss::GnssEvent& e = setup.scenario.gnss_events[i];
    os << "\n[[scenario.gnss_events]]  # " << i << "\n";
    line(os, "kind", quoted(name_of(gnss_event_kind_names(), e.kind)));
    switch (e.kind) {
      case Kind::mask:
        line(os, "mask_rad", num(e.mask_rad), "rad (" + deg_note(e.mask_rad) + "), satellites below not tracked");
        break;
      case Kind::remove: {
        std::string prns;
        for (const int p : e.prns) {
          if (!prns.empty()) prns += ", ";
          prns += std::to_string(p);
        }
        line(os, "prns", "[" + prns + "]", "not tracked");
        break;
      }
      case Kind::keep: line(os, "keep", std::to_string(e.keep), "only the highest satellites tracked (0: none)"); break;
      case Kind::step:
        line(os, "prn", std::to_string(e.prn), e.prn == 0 ? "the highest tracked at the event's first epoch" : "");
        line(os, "step_m", num(e.step_m), "m added to its pseudorange");
        break;
    }
    for (const Param& p : params()) {
      if (p.array != "scenario.gnss_events") continue;
      const bool end = p.key() == "duration_s";
      line(os, p.key(), num(p.element_number(setup, i)),
           end ? p.comment + ", until " + note(e.start_s + e.duration_s) + " s (an epoch then is not affected)"
               : p.comment);
    }
  }
}

void describe_sensors(std::ostringstream& os, const std::string& prefix, RunSetup& setup, SensorSpec& s) {
  os << "\n[" << prefix << "sensors.radar_imu]\n";
  describe_section(os, "sensors.radar_imu", setup, s);
  os << "\n[" << prefix << "sensors.egi]\n";
  describe_section(os, "sensors.egi", setup, s);
  os << "\n[" << prefix << "sensors.egi_imu]" << "  # loosely coupled mode\n";
  describe_section(os, "sensors.egi_imu", setup, s);
  os << "\n[" << prefix << "sensors.gnss]" << "  # loosely coupled mode\n";
  describe_section(os, "sensors.gnss", setup, s);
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

}  // namespace
}  // namespace campaign_detail

using namespace campaign_detail;

std::string describe(const Campaign& c) {
  std::ostringstream os;
  os << "# campaign \"" << c.name << "\" from " << c.file << "\n";
  for (std::size_t i = 0; i < c.overrides.size(); ++i) os << "# --set[" << i << "] " << c.overrides[i] << "\n";
  os << "# resolved values in SI units (the unit follows each value); dispersion parameters in the file's units\n";

  os << "\n[campaign]\n";
  describe_campaign_section(os, "campaign", c);

  // The table's accessors serve the reader too; the description reads through them on a copy.
  RunSetup nominal = c.nominal;
  const ScenarioSpec& sc = nominal.scenario;
  os << "\n[scenario]\n";
  line(os, "truth", quoted(name_of(truth_source_names(), sc.truth)));
  line(os, "route", quoted(name_of(route_names(), sc.route)));
  describe_section(os, "scenario", nominal, nominal.truth);
  if (sc.is_six_dof()) describe_six_dof_route(os, nominal);
  if (!sc.is_six_dof()) describe_kinematic(os, nominal);
  describe_outages(os, nominal);
  describe_gnss_events(os, nominal);

  // Truth and assumption agree unless the campaign was built otherwise in code.
  std::ostringstream truth, assumed;
  describe_sensors(truth, "", nominal, nominal.truth);
  describe_sensors(assumed, "", nominal, nominal.assumed);
  if (truth.str() == assumed.str()) {
    os << "\n# sensors: the world (truth) and the filters (assumed) agree at the nominal\n" << truth.str();
  } else {
    describe_sensors(os, "truth.", nominal, nominal.truth);
    describe_sensors(os, "filter.", nominal, nominal.assumed);
  }
  os << "\n# satellites (sensors.gnss)\n";
  line(os, "constellation", quoted(c.constellation), c.satellites ? c.satellites->describe() : "");
  line(os, "truth_orbits", quoted(c.truth_orbits),
       c.truth_orbits.empty() ? "the true satellites are the constellation's" : c.true_satellites->describe());
  for (const char* name : {"radar", "egi"}) {
    os << "\n[filters." << name << "]\n";
    describe_section(os, std::string("filters.") + name, nominal, nominal.truth);
  }

  os << "\n[record]\n";
  describe_campaign_section(os, "record", c);
  os << "\n[analysis]\n";
  describe_campaign_section(os, "analysis", c);
  os << "\n[analysis.scale_factor_converged]  # SI (the file's scale_factor_converged_ppm)\n";
  describe_campaign_section(os, "analysis.scale_factor_converged_ppm", c);
  os << "\n[limits]\n";
  describe_campaign_section(os, "limits", c);

  os << "\n[dispersions]  # " << c.dispersions.size() << ", sampled by "
     << name_of(kSamplingNames, c.sampling) << "\n";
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
  os << "# sampling: " << name_of(kSamplingNames, c.sampling) << ", " << c.runs << " runs, seed "
     << c.seed << ", " << dims << " sampled dimension(s)";
  if (c.sampling == SamplingMethod::grid) {
    os << ", " << combinations << " combination(s) x " << c.grid_repeats << " repeat(s)";
  }
  os << "\n# body truth trajectory shared by every run: " << (trajectory_shared(c) ? "yes" : "no")
     << "; radar IMU truth shared: " << (radar_truth_shared(c) ? "yes" : "no") << "\n";
  return os.str();
}

}  // namespace navmc::engine
