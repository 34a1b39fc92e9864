// navmc export: a results file's per-run table as CSV, one row per committed run, one column
// per value and component of every dataset under /runs and /timing (results/README.md,
// "Export"). The columns come from what the file holds, not from a list kept here.

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "outputs.hpp"
#include "results_input.hpp"

namespace navmc::cli {
namespace {

/// Rows read and written at a time: memory stays flat for any number of runs.
constexpr std::size_t kBlockRows = 4096;

/// A CSV field (RFC 4180): quoted, with quotes doubled, when it holds a comma, a quote, a line
/// break or leading/trailing blanks (which readers may strip); as is otherwise.
std::string csv_field(const std::string& s) {
  const bool quote = s.find_first_of(",\"\r\n") != std::string::npos ||
                     (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.back() == ' ' || s.back() == '\t'));
  if (!quote) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

/// A double that reads back bit for bit: %.17g, and nan / inf / -inf (what Python's float(),
/// numpy and pandas read).
void append_double(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
  } else {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out += buf;
  }
}

/// A column's values for rows [first, first + n), already formatted, row-major.
std::vector<std::string> formatted_rows(const RunColumn& c, std::size_t first, std::size_t n) {
  std::vector<std::string> out;
  out.reserve(n * c.width);
  char buf[32];
  switch (c.kind) {
    case io::ElementKind::floating:
      for (double v : io::read_rows<double>(c.dataset, first, n).data) {
        std::string s;
        append_double(s, v);
        out.push_back(std::move(s));
      }
      break;
    case io::ElementKind::signed_integer:
      for (std::int64_t v : io::read_rows<std::int64_t>(c.dataset, first, n).data) {
        std::snprintf(buf, sizeof buf, "%" PRId64, v);
        out.emplace_back(buf);
      }
      break;
    case io::ElementKind::unsigned_integer:
      for (std::uint64_t v : io::read_rows<std::uint64_t>(c.dataset, first, n).data) {
        std::snprintf(buf, sizeof buf, "%" PRIu64, v);
        out.emplace_back(buf);
      }
      break;
    case io::ElementKind::string:
      for (const std::string& v : io::read_rows<std::string>(c.dataset, first, n).data) out.push_back(csv_field(v));
      break;
    case io::ElementKind::other: break;  // rejected by run_columns()
  }
  return out;
}

/// The header: one name per column, `NAME [UNIT]` for numbers ("radar/rms/pos [m]",
/// "params/sensors.egi.sigma_pos_m[2] [m]"), the bare name for strings.
std::string header(const std::vector<RunColumn>& columns) {
  std::string h;
  for (const RunColumn& c : columns) {
    for (const std::string& comp : c.components) {
      std::string name = c.name + comp;
      if (c.kind != io::ElementKind::string) name += " [" + (c.units.empty() ? std::string("1") : c.units) + "]";
      h += (h.empty() ? "" : ",") + csv_field(name);
    }
  }
  return h + "\n";
}

void write_csv(const io::File& f, std::ostream& os) {
  const std::size_t runs = committed_runs(f);
  const std::vector<RunColumn> columns = run_columns(f, runs);
  os << header(columns);
  for (std::size_t first = 0; first < runs; first += kBlockRows) {
    const std::size_t n = std::min(kBlockRows, runs - first);
    std::vector<std::vector<std::string>> block;
    block.reserve(columns.size());
    for (const RunColumn& c : columns) block.push_back(formatted_rows(c, first, n));
    std::string text;
    for (std::size_t r = 0; r < n; ++r) {
      bool lead = true;
      for (std::size_t k = 0; k < columns.size(); ++k) {
        for (std::size_t j = 0; j < columns[k].width; ++j) {
          if (!lead) text += ',';
          lead = false;
          text += block[k][r * columns[k].width + j];
        }
      }
      text += '\n';
    }
    os << text;
  }
}

struct ExportArgs {
  std::string results, output;
  bool csv = false, overwrite = false;
};

int do_export(const ExportArgs& a) {
  const io::File f = open_results_file(a.results);
  if (a.output.empty() || a.output == "-") {
    write_csv(f, std::cout);
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("writing the CSV to standard output failed");
    return 0;
  }
  refuse_output_over_input(a.output, "-o", {a.results});
  // Written beside the output and renamed when complete, so a failed export leaves no half file.
  PendingOutput out(a.output, "-o", a.overwrite);
  {
    std::ofstream os(out.path(), std::ios::binary | std::ios::trunc);
    if (!os) throw ConfigError("-o", a.output, "cannot be written");
    write_csv(f, os);
    os.close();
    if (!os) throw std::runtime_error(a.output + ": writing failed");
  }
  out.commit();
  return 0;
}

}  // namespace

void register_export(CLI::App& app, std::vector<Command>& commands) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "Write a results file's per-run table (every /runs and /timing value) as CSV");
  cmd->add_option("results", args->results, "Results file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--csv", args->csv, "Comma-separated values, a header line of NAME [UNIT] (the only format)")->required();
  cmd->add_option("-o,--output", args->output, "Output file (default: standard output)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  commands.push_back({cmd, [args] { return do_export(*args); }});
}

}  // namespace navmc::cli
