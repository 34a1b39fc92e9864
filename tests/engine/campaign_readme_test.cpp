/// campaigns/README.md's key tables against the campaign's parameter table
/// (engine/campaign_params.hpp), which the reader, `navmc validate` and the dispersions use:
/// every key of the table is documented in its section with the same type, unit and range
/// (and its options, for presets), every dispersible key is listed under "Targets" with its
/// kind, unit, prefix and trajectory flag (an element key of an array of tables as its
/// pattern, `scenario.outages[i].start_s`), and every listed target is a dispersible key of
/// the table. The documentation follows the code: a failure here means README.md is stale.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/campaign_params.hpp"

namespace navmc::engine {
namespace {

using campaign_detail::Param;
using campaign_detail::ParamKind;
using campaign_detail::params;

/// One row of a markdown table: its cells by column header.
using Row = std::map<std::string, std::string>;

/// The cells of a `| a | b |` line; `\|` inside a cell is a literal bar.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (line[i] == '|') {
      const std::size_t b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return out;
}

/// The `backticked` words of a text, in order.
std::vector<std::string> code_spans(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t b = text.find('`'); b != std::string::npos; b = text.find('`', b)) {
    const std::size_t e = text.find('`', b + 1);
    if (e == std::string::npos) break;
    out.push_back(text.substr(b + 1, e - b - 1));
    b = e + 1;
  }
  return out;
}

struct Readme {
  std::map<std::string, Row> keys;     ///< "sensors.gnss.mask_deg" → its row in the section's table
  std::map<std::string, Row> targets;  ///< the rows of "### Targets"
};

/// The key tables of the README: a heading naming sections (`[sensors.gnss]`, or two as in
/// `[filters.radar]`, `[filters.egi]`) owns the next table whose first column is `key`;
/// "### Targets" owns the table whose first column is `target`.
Readme read_readme() {
  const std::filesystem::path path = std::filesystem::path(NAVMC_SOURCE_DIR) / "campaigns" / "README.md";
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot open " << path;
  Readme out;
  std::vector<std::string> sections;
  std::vector<std::string> header;
  std::string line;
  while (std::getline(in, line)) {
    if (line.starts_with("#")) {
      sections.clear();
      header.clear();
      for (const std::string& span : code_spans(line)) {
        if (span.size() > 2 && span.front() == '[') {
          sections.push_back(span.substr(span.find_first_not_of('['),
                                         span.find_last_not_of(']') - span.find_first_not_of('[') + 1));
        }
      }
      if (line == "### Targets") sections = {""};
      continue;
    }
    if (!line.starts_with("|")) {
      header.clear();
      continue;
    }
    const std::vector<std::string> c = cells(line);
    if (header.empty()) {
      header = c;
      continue;
    }
    if (c.empty() || c[0].starts_with("---")) continue;
    Row row;
    for (std::size_t i = 0; i < c.size() && i < header.size(); ++i) row[header[i]] = c[i];
    if (header[0] == "target") {
      for (const std::string& t : code_spans(c[0])) out.targets[t] = row;
    } else if (header[0] == "key") {
      // One row may document several keys: `ionosphere`, `troposphere` or `alt_ft` / `alt_m`.
      for (const std::string& s : sections) {
        for (const std::string& k : code_spans(c[0])) out.keys[s + "." + k] = row;
      }
    }
  }
  return out;
}

/// A range rule ("must be in [-90, 90]") as the README writes it ("[−90, 90]").
std::string readme_rule(const Param& p) {
  std::string r = p.range.rule();
  if (r.empty()) return r;
  r = r.substr(std::string("must be ").size());
  if (r.starts_with("in ")) r = r.substr(3);
  if (r.starts_with(">= ")) r = "≥ " + r.substr(3);
  std::string out;
  for (char ch : r) out += ch == '-' ? std::string("−") : std::string(1, ch);
  return out;
}

/// The type column of a key: "number [deg]", "[3] numbers [m]", "bool", "string", "date-time".
std::string readme_type(const Param& p) {
  switch (p.kind) {
    case ParamKind::number: return "number [" + p.unit.short_name + "]";
    case ParamKind::integer: return "integer";
    case ParamKind::vec3: return "[3] numbers [" + p.unit.short_name + "]";
    case ParamKind::preset: return "string";
    case ParamKind::flag: return "bool";
    case ParamKind::time: return "date-time";
    case ParamKind::string: return "string";
    case ParamKind::strings: return "[strings]";
    case ParamKind::numbers: return "[numbers] [" + p.unit.short_name + "]";
  }
  return {};
}

std::string kind_name(ParamKind k) {
  switch (k) {
    case ParamKind::number: return "number";
    case ParamKind::integer: return "integer";
    case ParamKind::vec3: return "vec3";
    case ParamKind::preset: return "preset";
    case ParamKind::flag: return "flag";
    case ParamKind::time: return "time";
    case ParamKind::string: return "string";
    case ParamKind::strings: return "strings";
    case ParamKind::numbers: return "numbers";
  }
  return {};
}

TEST(CampaignReadme, EveryTableKeyIsDocumentedWithItsTypeUnitAndRange) {
  const Readme readme = read_readme();
  ASSERT_FALSE(readme.keys.empty());
  for (const Param& p : params()) {
    const auto it = readme.keys.find(p.path);
    ASSERT_TRUE(it != readme.keys.end()) << p.path << " is not in a key table of campaigns/README.md";
    const Row& row = it->second;
    EXPECT_EQ(row.at("type"), readme_type(p)) << p.path;
    const std::string rule = row.count("rule") ? row.at("rule") : "";
    EXPECT_NE(rule.find(readme_rule(p)), std::string::npos)
        << p.path << ": the rule \"" << rule << "\" does not state the range " << readme_rule(p);
    if (p.allow_inf) {
      EXPECT_NE(rule.find("inf"), std::string::npos) << p.path << ": inf is allowed";
    }
    for (const std::string& option : p.options) {
      EXPECT_NE(rule.find("`" + option + "`"), std::string::npos) << p.path << ": option " << option;
    }
  }
}

TEST(CampaignReadme, TargetsListTheDispersibleKeysExactly) {
  const Readme readme = read_readme();
  ASSERT_FALSE(readme.targets.empty());
  for (const Param& p : params()) {
    // An element key of an array of tables is listed as its pattern, scenario.outages[i].start_s.
    const auto it = readme.targets.find(p.element() ? p.element_path("i") : p.path);
    if (!p.dispersible) {
      EXPECT_TRUE(it == readme.targets.end()) << p.path << " is listed as a target but cannot be dispersed";
      continue;
    }
    ASSERT_TRUE(it != readme.targets.end()) << p.path << " is not listed under Targets";
    const Row& row = it->second;
    EXPECT_TRUE(row.at("kind").starts_with(kind_name(p.kind))) << p.path << ": " << row.at("kind");
    const std::string unit = p.unit.udunits.empty() ? "—" : p.unit.udunits;
    EXPECT_TRUE(row.at("unit") == unit || row.at("unit").starts_with(unit + " ")) << p.path << ": " << row.at("unit");
    const bool prefix = p.side == campaign_detail::Side::sensors;
    EXPECT_TRUE(row.at("prefix").starts_with(prefix ? "yes" : "no")) << p.path << ": " << row.at("prefix");
    EXPECT_EQ(row.at("changes the trajectory") == "yes", p.changes_trajectory) << p.path;
    if (p.truth_only) {
      const std::string only = *p.truth_only == TruthSource::aircraft_6dof ? "6-DOF only" : "kinematic only";
      EXPECT_NE(row.at("kind").find(only), std::string::npos) << p.path << ": " << row.at("kind");
    }
  }
  for (const auto& [target, row] : readme.targets) {
    // A pattern's element i stands for any element: element 0 here.
    std::string concrete = target;
    if (const std::size_t at = concrete.find("[i]"); at != std::string::npos) concrete.replace(at, 3, "[0]");
    const Param* p = campaign_detail::find_target_param(concrete).first;
    EXPECT_TRUE(p && p->dispersible) << target << " is listed under Targets but is not a dispersible key";
    EXPECT_NE(find_target(concrete), nullptr) << target;
  }
}

}  // namespace
}  // namespace navmc::engine
