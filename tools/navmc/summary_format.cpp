// navmc summarize's text and JSON: the pooled tables, a verdict on every consistency line,
// every declared grouping as a compact table (or, with --by, full tables per group), in the
// units a navigation engineer reads (deg, deg/h, µg, ppm, cm); the JSON keeps SI.

#include "summary_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "commands.hpp"
#include "core/units.hpp"

namespace navmc::cli {

std::string table_number(double v, const char* f) {
  if (!std::isfinite(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

namespace {

std::string fmt(double v, const char* f = "%.4g") { return table_number(v, f); }

/// A block's display unit: the SI unit of the file, scaled to what the plots use.
struct Display {
  std::string unit;
  double scale = 1.0;
};

Display display_of(const engine::BlockSummary& b) {
  if (b.units == "rad") return {"deg", units::kRad_deg};
  if (b.units == "rad/s") return {"deg/h", 1.0 / units::kDegPerHour_radps};
  if (b.units == "m/s2") return {"µg", 1.0 / units::kMicroG_mps2};
  if (b.units == "1") return {"ppm", 1.0 / units::kPpm};
  if (b.units == "m" && b.rms_median < 1.0) return {"cm", 100.0};
  if (b.units == "m/s" && b.rms_median < 0.1) return {"cm/s", 100.0};
  return {b.units, 1.0};
}

/// Display units per block, chosen on the pooled summary so that groups compare in one unit.
std::vector<Display> displays(const engine::FilterSummary& pooled) {
  std::vector<Display> d;
  for (const engine::BlockSummary& b : pooled.blocks) d.push_back(display_of(b));
  return d;
}

const char* verdict_meaning(const std::string& v) {
  if (v == "consistent") return "errors as the filter's covariance claims";
  if (v == "optimistic") return "errors larger than the filter's covariance claims";
  if (v == "pessimistic") return "errors smaller than the filter's covariance claims";
  if (v == "marginal") return "partly inside its bounds";
  return "";
}

/// The alignment table of a filter (AlignmentSummary), in mrad.
void alignment_text(std::ostringstream& o, const engine::FilterSummary& f, const std::string& indent) {
  const engine::AlignmentSummary& a = f.alignment;
  if (!a.has) return;
  const std::uint64_t all = a.aligned + a.not_aligned + a.lost;
  o << indent << "alignment: " << a.aligned << " of " << all << " runs aligned (on every attitude axis, 3 sigma "
    << "and the error within the threshold to the end), " << a.not_aligned << " ok runs not aligned, " << a.lost
    << " diverged or failed\n";
  o << indent << "axis          time to align [s]: by error (aligned runs)  by covariance (fraction of ok runs)\n";
  static const char* kAxis[3] = {"north tilt", "east tilt", "heading"};
  for (const engine::ConvergenceSummary& c : f.convergence) {
    if (c.state != "att" || c.axis < 0 || c.axis > 2) continue;
    const auto x = static_cast<std::size_t>(c.axis);
    char line[200];
    std::snprintf(line, sizeof line, "%s%-12s  %28s  %12s (%s %%)\n", indent.c_str(), kAxis[x],
                  fmt(a.median_by_error_s[x], "%.1f").c_str(), fmt(c.median_by_covariance_s, "%.1f").c_str(),
                  fmt(100.0 * c.fraction_by_covariance, "%.1f").c_str());
    o << line;
  }
  if (a.at.empty()) return;
  o << indent << "attitude error at fixed times (ok runs) [mrad]: RMS / p95 |e| / median sigma\n";
  o << indent << "  t [s]        north tilt             east tilt               heading\n";
  for (const engine::AlignmentSummary::At& t : a.at) {
    o << indent << fmt(t.t_s, "%7.1f");
    for (std::size_t x = 0; x < 3; ++x) {
      o << "  " << fmt(1e3 * t.rms[x], "%6.3g") << " / " << fmt(1e3 * t.p95[x], "%6.3g") << " / "
        << fmt(1e3 * t.sigma_median[x], "%6.3g");
    }
    o << "\n";
  }
}


void filter_tables(std::ostringstream& o, const engine::FilterSummary& f, const std::vector<Display>& disp,
                   const std::string& indent) {
  o << indent << "block  unit    RMS median      mean       p95  final median  max median\n";
  for (std::size_t i = 0; i < f.blocks.size(); ++i) {
    const engine::BlockSummary& b = f.blocks[i];
    const double k = disp[i].scale;
    char line[200];
    std::snprintf(line, sizeof line, "%s%-5s  %-6s %10s %9s %9s %13s %11s\n", indent.c_str(), b.block.c_str(),
                  disp[i].unit.c_str(), fmt(k * b.rms_median).c_str(), fmt(k * b.rms_mean).c_str(),
                  fmt(k * b.rms_p95).c_str(), fmt(k * b.final_median).c_str(), fmt(k * b.max_median).c_str());
    o << line;
  }
  o << indent << "median of per-run mean NEES: " << fmt(f.nees_mean_median, "%.3f") << " (dof " << f.states << ")\n";
  if (f.has_prior && !disp.empty()) {
    o << indent << "a priori (just before each update): position RMS median " << fmt(disp[0].scale * f.rms_prior_pos_median)
      << " " << disp[0].unit << ", median of per-run mean NEES " << fmt(f.nees_prior_mean_median, "%.3f") << "\n";
  }
  for (const engine::OutageSummary& u : f.outages) {
    o << indent << "outage " << u.index << ": position error at its end median " << fmt(u.final_pos_median, "%.3g")
      << ", p95 " << fmt(u.final_pos_p95, "%.3g") << ", RMS " << fmt(u.final_pos_rms, "%.3g") << " " << u.units
      << "; max through it (median) " << fmt(u.max_pos_median, "%.3g") << " " << u.units << "; mean NEES at its end "
      << fmt(u.nees_end_mean, "%.1f") << " (dof " << f.states << ")\n";
  }
  if (f.has_stats) {
    o << indent << "consistency (per-epoch averages over ok runs, two-sided bounds)\n";
    o << indent << "statistic            dof   time avg   bounds (last epoch)   epochs inside  verdict\n";
    const auto row = [&](const std::string& label, const engine::Chi2Summary& c) {
      char line[240];
      std::snprintf(line, sizeof line, "%s%-20s %3lld %10s   [%7s, %7s]   %6s %% of %-4lld  %s\n", indent.c_str(),
                    label.c_str(), static_cast<long long>(c.dof), fmt(c.time_average, "%.3f").c_str(),
                    fmt(c.lo, "%.3f").c_str(), fmt(c.hi, "%.3f").c_str(), fmt(100.0 * c.fraction_inside, "%.1f").c_str(),
                    static_cast<long long>(c.epochs), c.verdict.c_str());
      o << line;
    };
    row("ANEES", f.anees);
    if (f.has_inertial) row("ANEES inertial", f.anees_inertial);
    for (const auto& c : f.anees_block) row("ANEES " + c.name, c);
    for (const auto& c : f.anis) row("ANIS " + c.name, c);
    o << indent << "verdict: " << f.anees.verdict;
    if (const char* m = verdict_meaning(f.anees.verdict); *m) o << " (" << m << ")";
    if (!f.inconsistent_blocks.empty()) {
      o << "; not consistent at";
      for (std::size_t i = 0; i < f.inconsistent_blocks.size(); ++i) o << (i ? "," : "") << " " << f.inconsistent_blocks[i];
    }
    o << "\n";
  } else {
    o << indent << "(no per-epoch consistency statistics here)\n";
  }
  const bool scale_factors = std::any_of(f.convergence.begin(), f.convergence.end(),
                                         [](const engine::ConvergenceSummary& c) { return c.state != "att"; });
  if (scale_factors) {
    o << indent << "scale-factor convergence (ok runs): fraction converged, median time [s]\n";
    o << indent << "state axis  by covariance        by error\n";
    for (const auto& c : f.convergence) {
      if (c.state == "att") continue;  // the alignment's table below
      char line[200];
      std::snprintf(line, sizeof line, "%s%-5s %4d  %5s %% %8s   %5s %% %8s\n", indent.c_str(), c.state.c_str(), c.axis,
                    fmt(100.0 * c.fraction_by_covariance, "%.1f").c_str(), fmt(c.median_by_covariance_s, "%.1f").c_str(),
                    fmt(100.0 * c.fraction_by_error, "%.1f").c_str(), fmt(c.median_by_error_s, "%.1f").c_str());
      o << line;
    }
  }
  alignment_text(o, f, indent);
}

std::string lost_warning(const engine::GroupSummary& g) {
  const std::uint64_t lost = g.diverged + g.failed, all = g.ok + lost;
  if (lost == 0) return {};
  char line[240];
  std::snprintf(line, sizeof line,
                "warning: %llu of %llu runs diverged or failed (%.0f %%): the statistics are over the survivors, "
                "biased toward the runs the filter handled",
                static_cast<unsigned long long>(lost), static_cast<unsigned long long>(all),
                100.0 * static_cast<double>(lost) / static_cast<double>(all));
  return line;
}

void grouping_heading(std::ostringstream& o, const engine::GroupingSummary& gs) {
  o << "\nby " << gs.name << " (" << gs.method;
  if (gs.post_hoc) {
    o << ", grouped after the fact from /runs/params: per-run metrics only; declare analysis.group_by for per-group "
         "χ² statistics";
  } else {
    o << "; each group's χ² bounds are for its own number of runs";
  }
  o << ")\n";
}

/// One row per group and filter: run counts, the first three blocks' RMS medians, the ANEES.
void compact_grouping(std::ostringstream& o, const engine::GroupingSummary& gs,
                      const std::vector<std::vector<Display>>& disp, const std::vector<engine::FilterSummary>& pooled) {
  grouping_heading(o, gs);
  std::size_t width = 5;
  for (const engine::GroupSummary& g : gs.groups) width = std::max(width, g.label.size());
  for (std::size_t fi = 0; fi < pooled.size(); ++fi) {
    const engine::FilterSummary& pf = pooled[fi];
    std::string head = "  " + std::string("group") + std::string(width - 5, ' ') + "   ok  div fail  EGI out [m]";
    const std::size_t nb = std::min<std::size_t>(3, pf.blocks.size());
    for (std::size_t b = 0; b < nb; ++b) {
      std::string h = pf.blocks[b].block + " RMS [" + disp[fi][b].unit + "]";
      if (h.size() < 14) h.insert(0, 14 - h.size(), ' ');
      head += "  " + h;
    }
    for (const engine::OutageSummary& u : pf.outages) {
      head += "  outage " + std::to_string(u.index) + " end [" + u.units + "]  NEES end";
    }
    o << "  " << pf.name << " filter (RMS: median over the group's ok runs"
      << (pf.outages.empty() ? "" : "; outage: median position error at its end, mean NEES there") << ")\n"
      << head << "      ANEES  verdict\n";
    for (const engine::GroupSummary& g : gs.groups) {
      const engine::FilterSummary& f = g.filters[fi];
      std::string label = g.label;
      label.resize(width, ' ');
      char line[400];
      int at = std::snprintf(line, sizeof line, "  %s %5llu %4llu %4llu  %11s", label.c_str(),
                             static_cast<unsigned long long>(g.ok), static_cast<unsigned long long>(g.diverged),
                             static_cast<unsigned long long>(g.failed), fmt(g.egi_output_pos_rms_median, "%.3f").c_str());
      for (std::size_t b = 0; b < nb; ++b) {
        at += std::snprintf(line + at, sizeof line - static_cast<std::size_t>(at), "  %14s",
                            fmt(disp[fi][b].scale * f.blocks[b].rms_median).c_str());
      }
      for (const engine::OutageSummary& u : f.outages) {
        const std::string w = "  outage " + std::to_string(u.index) + " end [" + u.units + "]";
        at += std::snprintf(line + at, sizeof line - static_cast<std::size_t>(at), "  %*s  %8s",
                            static_cast<int>(w.size()) - 2, fmt(u.final_pos_median, "%.3g").c_str(),
                            fmt(u.nees_end_mean, "%.1f").c_str());
      }
      std::snprintf(line + at, sizeof line - static_cast<std::size_t>(at), "  %9s  %s%s\n",
                    f.has_stats ? fmt(f.anees.time_average, "%.3f").c_str() : "-",
                    f.has_stats ? f.anees.verdict.c_str() : "-",
                    g.diverged + g.failed > 0 ? "  (runs lost: survivors only)" : "");
      o << line;
    }
  }
}

std::string chi_json(const engine::Chi2Summary& c) {
  std::ostringstream q;
  q << "{\"dof\": " << c.dof << ", \"time_average\": " << json_number(c.time_average) << ", \"lo\": " << json_number(c.lo)
    << ", \"hi\": " << json_number(c.hi) << ", \"fraction_inside\": " << json_number(c.fraction_inside)
    << ", \"fraction_above\": " << json_number(c.fraction_above)
    << ", \"fraction_below\": " << json_number(c.fraction_below) << ", \"epochs\": " << c.epochs
    << ", \"verdict\": " << json_string(c.verdict) << "}";
  return q.str();
}

std::string filter_json(const engine::FilterSummary& f) {
  std::ostringstream o;
  o << "{\"blocks\": {";
  for (std::size_t i = 0; i < f.blocks.size(); ++i) {
    const auto& b = f.blocks[i];
    o << (i ? ", " : "") << json_string(b.block) << ": {\"units\": " << json_string(b.units)
      << ", \"rms_median\": " << json_number(b.rms_median) << ", \"rms_mean\": " << json_number(b.rms_mean)
      << ", \"rms_p95\": " << json_number(b.rms_p95) << ", \"final_median\": " << json_number(b.final_median)
      << ", \"max_median\": " << json_number(b.max_median) << "}";
  }
  o << "}, \"states\": " << f.states << ", \"nees_mean_median\": " << json_number(f.nees_mean_median);
  if (f.has_prior) {
    o << ", \"rms_prior_pos_median\": " << json_number(f.rms_prior_pos_median)
      << ", \"nees_prior_mean_median\": " << json_number(f.nees_prior_mean_median);
  }
  o << ", \"outages\": [";
  for (std::size_t i = 0; i < f.outages.size(); ++i) {
    const engine::OutageSummary& u = f.outages[i];
    o << (i ? ", " : "") << "{\"index\": " << u.index << ", \"units\": " << json_string(u.units)
      << ", \"final_pos_median\": " << json_number(u.final_pos_median)
      << ", \"final_pos_p95\": " << json_number(u.final_pos_p95) << ", \"final_pos_rms\": " << json_number(u.final_pos_rms)
      << ", \"max_pos_median\": " << json_number(u.max_pos_median) << ", \"nees_end_mean\": " << json_number(u.nees_end_mean)
      << "}";
  }
  o << "]";
  if (f.has_stats) {
    o << ", \"anees\": " << chi_json(f.anees);
    if (f.has_inertial) o << ", \"anees_inertial\": " << chi_json(f.anees_inertial);
    o << ", \"anees_block\": {";
    for (std::size_t i = 0; i < f.anees_block.size(); ++i) {
      o << (i ? ", " : "") << json_string(f.anees_block[i].name) << ": " << chi_json(f.anees_block[i]);
    }
    o << "}, \"anis\": {";
    for (std::size_t i = 0; i < f.anis.size(); ++i) {
      o << (i ? ", " : "") << json_string(f.anis[i].name) << ": " << chi_json(f.anis[i]);
    }
    o << "}, \"inconsistent_blocks\": [";
    for (std::size_t i = 0; i < f.inconsistent_blocks.size(); ++i) {
      o << (i ? ", " : "") << json_string(f.inconsistent_blocks[i]);
    }
    o << "]";
  }
  o << ", \"convergence\": [";
  for (std::size_t i = 0; i < f.convergence.size(); ++i) {
    const auto& c = f.convergence[i];
    o << (i ? ", " : "") << "{\"state\": " << json_string(c.state) << ", \"axis\": " << c.axis
      << ", \"fraction_by_covariance\": " << json_number(c.fraction_by_covariance)
      << ", \"median_by_covariance_s\": " << json_number(c.median_by_covariance_s)
      << ", \"fraction_by_error\": " << json_number(c.fraction_by_error)
      << ", \"median_by_error_s\": " << json_number(c.median_by_error_s) << "}";
  }
  o << "]";
  if (const engine::AlignmentSummary& a = f.alignment; a.has) {
    const auto triple = [](const std::array<double, 3>& v) {
      return "[" + json_number(v[0]) + ", " + json_number(v[1]) + ", " + json_number(v[2]) + "]";
    };
    o << ", \"alignment\": {\"aligned\": " << a.aligned << ", \"not_aligned\": " << a.not_aligned
      << ", \"lost\": " << a.lost << ", \"median_by_error_s\": " << triple(a.median_by_error_s)
      << ", \"at\": [";
    for (std::size_t k = 0; k < a.at.size(); ++k) {
      o << (k ? ", " : "") << "{\"t_s\": " << json_number(a.at[k].t_s) << ", \"rms_rad\": " << triple(a.at[k].rms)
        << ", \"p95_rad\": " << triple(a.at[k].p95) << ", \"sigma_median_rad\": " << triple(a.at[k].sigma_median)
        << "}";
    }
    o << "]}";
  }
  o << "}";
  return o.str();
}

}  // namespace

std::string summary_text(const engine::ResultsSummary& s, bool full_groups) {
  std::ostringstream o;
  o << "campaign " << s.campaign << " (" << s.file << "): status " << s.status << ", " << s.runs_in_file << " of "
    << s.runs_requested << " runs, seed " << s.seed << "\n";
  o << "runs: ok " << s.ok << ", diverged " << s.diverged << ", failed " << s.failed << "; mean wall time per run "
    << fmt(1e3 * s.run_wall_mean_s, "%.2f") << " ms\n";
  for (const auto& [run, why] : s.first_failures) o << "  run " << run << ": " << why << "\n";
  if (s.has_gnss) {
    o << "gnss receiver: " << s.gnss_fixes << " fixes, " << s.gnss_outages << " outage epochs; mean satellites "
      << fmt(s.gnss_mean_satellites, "%.2f") << ", mean PDOP " << fmt(s.gnss_mean_pdop, "%.2f") << "\n";
  }
  if (s.has_flight) {
    o << "6-DOF flights: " << s.flight_routes_complete << " routes complete; worst waypoint miss "
      << fmt(s.flight_max_lateral_miss_m, "%.2f") << " m lateral, " << fmt(s.flight_max_vertical_miss_m, "%.2f")
      << " m vertical; " << s.flight_runs_saturated << " runs with a saturated control\n";
  }
  o << "EGI output (the radar filter's aiding): position error RMS, median over ok runs "
    << fmt(s.egi_output_pos_rms_median, "%.3f") << " m\n";
  std::vector<std::vector<Display>> disp;
  for (const engine::FilterSummary& f : s.filters) disp.push_back(displays(f));
  const bool grouped = !s.groupings.empty();
  if (!full_groups) {
    for (std::size_t fi = 0; fi < s.filters.size(); ++fi) {
      const engine::FilterSummary& f = s.filters[fi];
      o << "\n" << f.name << " filter — error over ok runs (RMS over each run's record epochs)"
        << (grouped ? ", pooled over every group" : "") << "\n";
      filter_tables(o, f, disp[fi], "  ");
    }
    if (s.status == "running" && !s.filters.empty() && !s.filters.front().has_stats) {
      o << "  (no /stats: the file was not finished; run with --resume to complete it)\n";
    }
    for (const engine::GroupingSummary& gs : s.groupings) compact_grouping(o, gs, disp, s.filters);
    return o.str();
  }
  for (const engine::GroupingSummary& gs : s.groupings) {
    grouping_heading(o, gs);
    for (const engine::GroupSummary& g : gs.groups) {
      o << "\n  group " << g.label << ": ok " << g.ok << ", diverged " << g.diverged << ", failed " << g.failed << "\n";
      if (const std::string w = lost_warning(g); !w.empty()) o << "  " << w << "\n";
      for (std::size_t fi = 0; fi < g.filters.size(); ++fi) {
        o << "  " << g.filters[fi].name << " filter\n";
        filter_tables(o, g.filters[fi], disp[fi], "    ");
      }
    }
  }
  return o.str();
}

std::string summary_json(const engine::ResultsSummary& s) {
  std::ostringstream o;
  o << "{\"file\": " << json_string(s.file) << ", \"campaign\": " << json_string(s.campaign)
    << ", \"status\": " << json_string(s.status) << ", \"seed\": " << s.seed
    << ", \"runs_requested\": " << s.runs_requested << ", \"runs_in_file\": " << s.runs_in_file
    << ", \"ok\": " << s.ok << ", \"diverged\": " << s.diverged << ", \"failed\": " << s.failed
    << ", \"run_wall_mean_s\": " << json_number(s.run_wall_mean_s)
    << ", \"egi_output_pos_rms_median_m\": " << json_number(s.egi_output_pos_rms_median);
  if (s.has_gnss) {
    o << ", \"gnss\": {\"fixes\": " << s.gnss_fixes << ", \"outages\": " << s.gnss_outages
      << ", \"mean_satellites\": " << json_number(s.gnss_mean_satellites)
      << ", \"mean_pdop\": " << json_number(s.gnss_mean_pdop) << "}";
  }
  if (s.has_flight) {
    o << ", \"flight\": {\"routes_complete\": " << s.flight_routes_complete
      << ", \"max_lateral_miss_m\": " << json_number(s.flight_max_lateral_miss_m)
      << ", \"max_vertical_miss_m\": " << json_number(s.flight_max_vertical_miss_m)
      << ", \"runs_saturated\": " << s.flight_runs_saturated << "}";
  }
  o << ", \"first_failures\": [";
  for (std::size_t i = 0; i < s.first_failures.size(); ++i) {
    o << (i ? ", " : "") << "{\"run\": " << s.first_failures[i].first
      << ", \"reason\": " << json_string(s.first_failures[i].second) << "}";
  }
  o << "], \"filters\": {";
  for (std::size_t k = 0; k < s.filters.size(); ++k) {
    o << (k ? ", " : "") << json_string(s.filters[k].name) << ": " << filter_json(s.filters[k]);
  }
  o << "}, \"groupings\": [";
  for (std::size_t gi = 0; gi < s.groupings.size(); ++gi) {
    const engine::GroupingSummary& gs = s.groupings[gi];
    o << (gi ? ", " : "") << "{\"name\": " << json_string(gs.name) << ", \"target\": " << json_string(gs.target)
      << ", \"method\": " << json_string(gs.method) << ", \"post_hoc\": " << (gs.post_hoc ? "true" : "false")
      << ", \"groups\": [";
    for (std::size_t k = 0; k < gs.groups.size(); ++k) {
      const engine::GroupSummary& g = gs.groups[k];
      o << (k ? ", " : "") << "{\"label\": " << json_string(g.label) << ", \"ok\": " << g.ok
        << ", \"egi_output_pos_rms_median_m\": " << json_number(g.egi_output_pos_rms_median)
        << ", \"diverged\": " << g.diverged << ", \"failed\": " << g.failed << ", \"filters\": {";
      for (std::size_t fi = 0; fi < g.filters.size(); ++fi) {
        o << (fi ? ", " : "") << json_string(g.filters[fi].name) << ": " << filter_json(g.filters[fi]);
      }
      o << "}}";
    }
    o << "]}";
  }
  o << "]}\n";
  return o.str();
}

}  // namespace navmc::cli
