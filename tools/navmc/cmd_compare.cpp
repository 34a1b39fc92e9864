// navmc compare A.h5 B.h5 …: the same campaign metrics of several results files side by side,
// for the filters they share, refusing what is not comparable (other filters, measurement
// types or record epochs, or layouts that differ in their 21 inertial states) with the reason.
// Layouts that differ only in what they carry beyond the inertial states (aiding-error, clock,
// vibration states: one treatment against another) compare on the blocks they share and on
// the inertial states' ANEES. The overlay figures are tools/plot_compare.py's.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/state_layout.hpp"
#include "engine/io/hdf5.hpp"
#include "nav/error_state.hpp"
#include "engine/summary.hpp"
#include "results_input.hpp"
#include "summary_format.hpp"

namespace navmc::cli {
namespace {

std::string fmt(double v, const char* f = "%.4g") { return table_number(v, f); }

/// The first `n` entries of a layout list (all of it if shorter).
std::vector<std::string> head(std::vector<std::string> v, std::size_t n) {
  if (v.size() > n) v.resize(n);
  return v;
}

/// Throws ConfigError naming `files` unless every file has the first one's filters,
/// measurement types, inertial blocks (the layout's first ins_error_layout() blocks, pos … s_g) and record epochs
/// (/stats/<filter>/t_s, or the record rate for files without /stats).
void check_comparable(const std::vector<std::string>& files) {
  const io::File a = open_results_file(files.front());
  const std::string filters = io::read_attribute_string(io::Group::open(a, "layout"), "filters");
  for (std::size_t i = 1; i < files.size(); ++i) {
    const io::File b = open_results_file(files[i]);
    const auto refuse = [&](const std::string& why) {
      throw ConfigError("files", files.front() + " and " + files[i], "are not comparable: " + why);
    };
    const std::string fb = io::read_attribute_string(io::Group::open(b, "layout"), "filters");
    if (fb != filters) refuse("their filters differ (" + filters + " / " + fb + ")");
    std::istringstream names(filters);
    for (std::string f; names >> f;) {
      for (const char* d : {"block", "block_unit", "measurement_type"}) {
        const std::string p = "layout/" + f + "/" + d;
        const std::vector<std::string> la = io::read_dataset<std::string>(a, p).data, lb = io::read_dataset<std::string>(b, p).data;
        // The blocks beyond the inertial seven may differ: the rows take the blocks every file has.
        const auto inertial = static_cast<std::size_t>(ins_error_layout().num_blocks());
        const bool same = std::string(d) == "measurement_type" ? la == lb : head(la, inertial) == head(lb, inertial);
        if (!same) refuse("the " + f + " filter's " + d + " lists differ (another state layout)");
      }
      const std::string t = "stats/" + f + "/t_s";
      if (io::exists(a, t) && io::exists(b, t)) {
        const auto ta = io::read_dataset<double>(a, t).data, tb = io::read_dataset<double>(b, t).data;
        if (ta != tb) {
          refuse("the " + f + " filter's record epochs differ (" + std::to_string(ta.size()) + " epochs to " +
                 fmt(ta.empty() ? NAN : ta.back(), "%g") + " s / " + std::to_string(tb.size()) + " to " +
                 fmt(tb.empty() ? NAN : tb.back(), "%g") + " s)");
        }
      } else if (io::read_attribute_double(a, "record_rate_hz") != io::read_attribute_double(b, "record_rate_hz")) {
        refuse("their record rates differ");
      }
    }
  }
}

struct Row {
  std::string name, unit;
  std::vector<double> values;
  std::vector<std::string> text;  ///< for verdicts (values NaN)
};

std::vector<Row> rows_of(const std::vector<engine::ResultsSummary>& s, std::size_t fi) {
  std::vector<Row> out;
  const auto add = [&](std::string name, std::string unit, auto get) {
    Row r{std::move(name), std::move(unit), {}, {}};
    for (const engine::ResultsSummary& x : s) r.values.push_back(get(x.filters[fi]));
    out.push_back(std::move(r));
  };
  const engine::FilterSummary& f0 = s.front().filters[fi];
  const auto block_of = [](const engine::FilterSummary& f, const std::string& name) -> const engine::BlockSummary* {
    const auto it = std::find_if(f.blocks.begin(), f.blocks.end(), [&](const engine::BlockSummary& b) { return b.block == name; });
    return it == f.blocks.end() ? nullptr : &*it;
  };
  for (const engine::BlockSummary& b0 : f0.blocks) {
    const std::string name = b0.block;
    const bool everywhere = std::all_of(s.begin(), s.end(), [&](const engine::ResultsSummary& x) {
      return block_of(x.filters[fi], name) != nullptr;
    });
    if (!everywhere) continue;  // a state only some treatments carry
    add(name + " RMS median", b0.units, [&, name](const engine::FilterSummary& f) { return block_of(f, name)->rms_median; });
    add(name + " RMS p95", b0.units, [&, name](const engine::FilterSummary& f) { return block_of(f, name)->rms_p95; });
  }
  add("per-run mean NEES, median", "1", [](const engine::FilterSummary& f) { return f.nees_mean_median; });
  for (std::size_t k = 0; k < f0.outages.size(); ++k) {
    add("outage " + std::to_string(k) + " pos error at end, median", f0.outages[k].units,
        [k](const engine::FilterSummary& f) { return k < f.outages.size() ? f.outages[k].final_pos_median : NAN; });
  }
  if (f0.has_stats) {
    add("states", "1", [](const engine::FilterSummary& f) { return static_cast<double>(f.states); });
    add("ANEES time average", "1", [](const engine::FilterSummary& f) { return f.has_stats ? f.anees.time_average : NAN; });
    add("ANEES epochs inside", "%", [](const engine::FilterSummary& f) { return f.has_stats ? 100.0 * f.anees.fraction_inside : NAN; });
    Row v{"ANEES verdict", "", {}, {}};
    for (const engine::ResultsSummary& x : s) {
      v.values.push_back(NAN);
      v.text.push_back(x.filters[fi].has_stats ? x.filters[fi].anees.verdict : "-");
    }
    out.push_back(std::move(v));
    // The 21 inertial states' ANEES, where a filter carries other states too: the one figure
    // that compares treatments of different layouts.
    const bool any_inertial = std::any_of(s.begin(), s.end(), [fi](const engine::ResultsSummary& x) {
      return x.filters[fi].has_inertial;
    });
    if (any_inertial) {
      add("ANEES inertial (21 states)", "1", [](const engine::FilterSummary& f) {
        if (f.has_inertial) return f.anees_inertial.time_average;
        return f.has_stats && f.states <= nav::kNumStates ? f.anees.time_average : NAN;
      });
    }
    for (std::size_t t = 0; t < f0.anis.size(); ++t) {
      add("ANIS " + f0.anis[t].name, "1", [t](const engine::FilterSummary& f) { return f.has_stats ? f.anis[t].time_average : NAN; });
    }
  }
  return out;
}

int do_compare(const std::vector<std::string>& files, bool json) {
  if (files.size() < 2) throw ConfigError("files", std::to_string(files.size()), "compare needs at least two results files");
  check_comparable(files);
  std::vector<engine::ResultsSummary> s;
  for (const std::string& f : files) s.push_back(engine::summarize_results(f));
  std::ostringstream o;
  if (json) {
    o << "{\"files\": [";
    for (std::size_t i = 0; i < s.size(); ++i) {
      o << (i ? ", " : "") << "{\"file\": " << json_string(s[i].file) << ", \"campaign\": " << json_string(s[i].campaign)
        << ", \"ok\": " << s[i].ok << ", \"diverged\": " << s[i].diverged << ", \"failed\": " << s[i].failed << "}";
    }
    o << "], \"filters\": {";
  } else {
    for (std::size_t i = 0; i < s.size(); ++i) {
      o << "[" << i << "] " << s[i].file << ": campaign " << s[i].campaign << ", ok " << s[i].ok << ", diverged "
        << s[i].diverged << ", failed " << s[i].failed << "\n";
    }
  }
  for (std::size_t fi = 0; fi < s.front().filters.size(); ++fi) {
    const std::vector<Row> rows = rows_of(s, fi);
    if (json) {
      o << (fi ? ", " : "") << json_string(s.front().filters[fi].name) << ": [";
      for (std::size_t r = 0; r < rows.size(); ++r) {
        o << (r ? ", " : "") << "{\"metric\": " << json_string(rows[r].name) << ", \"unit\": " << json_string(rows[r].unit)
          << ", \"values\": [";
        for (std::size_t i = 0; i < rows[r].values.size(); ++i) {
          o << (i ? ", " : "") << (rows[r].text.empty() ? json_number(rows[r].values[i]) : json_string(rows[r].text[i]));
        }
        o << "]}";
      }
      o << "]";
      continue;
    }
    o << "\n" << s.front().filters[fi].name << " filter (SI units; relative change against [0])\n";
    o << "  metric                                     unit ";
    for (std::size_t i = 0; i < s.size(); ++i) o << "       [" << i << "]" << (i ? "   change" : "");
    o << "\n";
    for (const Row& r : rows) {
      char line[120];
      std::snprintf(line, sizeof line, "  %-42s %-5s", r.name.c_str(), r.unit.c_str());
      o << line;
      for (std::size_t i = 0; i < r.values.size(); ++i) {
        if (!r.text.empty()) {
          std::snprintf(line, sizeof line, " %10s%s", r.text[i].c_str(), i ? "         " : "");
        } else if (i == 0) {
          std::snprintf(line, sizeof line, " %10s", fmt(r.values[i]).c_str());
        } else {
          const double rel = r.values[0] != 0.0 ? r.values[i] / r.values[0] - 1.0 : NAN;
          std::snprintf(line, sizeof line, " %10s %7s%%", fmt(r.values[i]).c_str(), fmt(100.0 * rel, "%+.1f").c_str());
        }
        o << line;
      }
      o << "\n";
    }
  }
  if (json) o << "}}\n";
  std::cout << o.str();
  return 0;
}

}  // namespace

void register_compare(CLI::App& app, std::vector<Command>& commands) {
  struct Args {
    std::vector<std::string> files;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("compare", "The same campaign metrics of several results files side by side");
  c->add_option("files", a->files, "Results files (two or more; the first is the reference)")->required()->check(CLI::ExistingFile);
  c->add_flag("--json", a->json, "Machine-readable output");
  commands.push_back({c, [a] { return do_compare(a->files, a->json); }});
}

}  // namespace navmc::cli
