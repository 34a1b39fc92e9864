/// @file campaign_overrides.cpp
/// `--set key.path=value` overrides, merged into the parsed file before it is read. An error
/// in an override names `--set[i]` as the file: the merged nodes keep the override's source.

#include <cstdio>

#include "engine/campaign_internal.hpp"

namespace navmc::engine::campaign_detail {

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

}  // namespace navmc::engine::campaign_detail
