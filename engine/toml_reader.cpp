/// @file toml_reader.cpp
/// CampaignError, TOML parsing with positioned errors, and the strict TableReader.

#include "engine/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

namespace navmc::engine {
namespace {

std::string format_message(const std::string& file, std::uint32_t line, std::uint32_t column,
                           const std::string& key_path, const std::string& rule) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line << ':' << column;  // a whole-file error has no position
  os << ": ";
  if (!key_path.empty()) os << key_path << ": ";
  os << rule;
  return os.str();
}

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

/// A key as written in a key path: bare if it can be, else quoted (dispersion targets such
/// as "sensors.radar_imu.grade" contain dots).
std::string key_text(std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-';
  });
  if (bare) return std::string(key);
  std::string quoted = "\"";
  for (char c : key) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + '"';
}

std::string join_path(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? key_text(key) : prefix + '.' + key_text(key);
}

std::string index_path(const std::string& path, std::size_t i) {
  return path + '[' + std::to_string(i) + ']';
}

std::string type_name(const toml::node& node) {
  std::ostringstream os;
  os << node.type();
  return os.str();
}

CampaignError parse_failure(const toml::parse_error& e, const std::string& fallback_name) {
  const toml::source_region& where = e.source();
  const std::string file = where.path ? *where.path : fallback_name;
  return CampaignError(file, where.begin.line, where.begin.column, "",
                       std::string(e.description()));
}

const toml::table& empty_table() {
  static const toml::table kEmpty;
  return kEmpty;
}

/// The optimal-string-alignment distance between `a` and `b` (Boytsev, "Indexing methods for
/// approximate dictionary searching", J. Exp. Algorithmics 16, 2011, §2.2): Levenshtein's
/// insertions, deletions and substitutions plus transpositions of adjacent characters, each
/// costing 1, on three rolling rows. No dependency of the project offers one.
std::size_t osa_distance(std::string_view a, std::string_view b) {
  const std::size_t m = a.size(), n = b.size();
  std::vector<std::size_t> before(n + 1), prev(n + 1), cur(n + 1);
  for (std::size_t j = 0; j <= n; ++j) prev[j] = j;
  for (std::size_t i = 1; i <= m; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= n; ++j) {
      const std::size_t substitution = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        cur[j] = std::min(cur[j], before[j - 2] + 1);
      }
    }
    std::swap(before, prev);
    std::swap(prev, cur);
  }
  return prev[n];
}

}  // namespace

std::vector<std::string> closest_names(std::string_view word, const std::vector<std::string>& known,
                                       std::size_t max_names) {
  // A third of the word: one slip in a short key, a few in a long dotted target.
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 5);
  std::size_t best = limit + 1;
  std::vector<std::string> out;
  for (const std::string& k : known) {
    const std::size_t d = osa_distance(word, k);
    if (d == 0 || d > limit || d > best) continue;  // d == 0: the word itself is not a suggestion
    if (d < best) {
      best = d;
      out.clear();
    }
    if (out.size() < max_names && std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  return out;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& known) {
  const std::vector<std::string> names = closest_names(word, known);
  if (names.empty()) return "";
  return "did you mean " + names[0] + (names.size() > 1 ? " or " + names[1] : std::string()) + "?";
}

CampaignError::CampaignError(std::string file, std::uint32_t line, std::uint32_t column,
                             std::string key_path, std::string rule)
    : std::runtime_error(format_message(file, line, column, key_path, rule)),
      file_(std::move(file)), line_(line), column_(column),
      key_path_(std::move(key_path)), rule_(std::move(rule)) {}

toml::table parse_toml_file(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw parse_failure(e, path.string());
  }
}

toml::table parse_toml_string(std::string_view text, std::string source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw parse_failure(e, source_name);
  }
}

// ---------------------------------------------------------------------------------------
// Range

Range Range::positive() {
  Range r;
  r.has_lo_ = true;
  r.lo_open_ = true;
  r.rule_ = "must be > 0";
  return r;
}

Range Range::non_negative() {
  Range r;
  r.has_lo_ = true;
  r.rule_ = "must be >= 0";
  return r;
}

Range Range::in_range(double lo, double hi) {
  Range r;
  r.has_lo_ = r.has_hi_ = true;
  r.lo_ = lo;
  r.hi_ = hi;
  r.rule_ = "must be in [" + number_text(lo) + ", " + number_text(hi) + "]";
  return r;
}

Range Range::half_open(double lo, double hi) {
  Range r = in_range(lo, hi);
  r.hi_open_ = true;
  r.rule_ = "must be in [" + number_text(lo) + ", " + number_text(hi) + ")";
  return r;
}

Range Range::open_closed(double lo, double hi) {
  Range r = in_range(lo, hi);
  r.lo_open_ = true;
  r.rule_ = "must be in (" + number_text(lo) + ", " + number_text(hi) + "]";
  return r;
}

Range Range::open(double lo, double hi) {
  Range r = in_range(lo, hi);
  r.lo_open_ = r.hi_open_ = true;
  r.rule_ = "must be in (" + number_text(lo) + ", " + number_text(hi) + ")";
  return r;
}

Range Range::greater_than(double lo) {
  Range r;
  r.has_lo_ = true;
  r.lo_open_ = true;
  r.lo_ = lo;
  r.rule_ = "must be > " + number_text(lo);
  return r;
}

bool Range::contains(double v) const noexcept {
  if (std::isnan(v)) return !has_lo_ && !has_hi_;
  if (has_lo_ && (lo_open_ ? !(v > lo_) : !(v >= lo_))) return false;
  if (has_hi_ && (hi_open_ ? !(v < hi_) : !(v <= hi_))) return false;
  return true;
}

// ---------------------------------------------------------------------------------------
// TableReader

struct TableReader::State {
  const toml::table* table = nullptr;
  std::string file;
  std::string prefix;              // key path of this table ("" for the root)
  toml::source_region where;       // this table's position (the parent's if absent)
  std::vector<std::string> asked;  // keys asked for, in the order asked
  std::vector<std::shared_ptr<State>> children;
};

TableReader::TableReader(const toml::table& root, std::string file)
    : state_(std::make_shared<State>()) {
  state_->table = &root;
  state_->where = root.source();
  if (file.empty()) file = root.source().path ? *root.source().path : "<toml>";
  state_->file = std::move(file);
}

TableReader::TableReader(std::shared_ptr<State> state) : state_(std::move(state)) {}

const std::string& TableReader::path() const noexcept { return state_->prefix; }
const std::string& TableReader::file() const noexcept { return state_->file; }

const toml::node* TableReader::find(std::string_view key) {
  auto& asked = state_->asked;
  if (std::find(asked.begin(), asked.end(), key) == asked.end()) asked.emplace_back(key);
  return state_->table->get(key);
}

bool TableReader::has(std::string_view key) const { return state_->table->contains(key); }

const toml::node* TableReader::node(std::string_view key) { return find(key); }

const toml::node* TableReader::peek(std::string_view key) const { return state_->table->get(key); }

std::vector<std::string> TableReader::keys() const {
  std::vector<std::pair<toml::source_position, std::string>> found;
  for (auto&& [k, v] : *state_->table) found.emplace_back(v.source().begin, std::string(k.str()));
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first.line, a.first.column) < std::tie(b.first.line, b.first.column);
  });
  std::vector<std::string> out;
  out.reserve(found.size());
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

void TableReader::fail_at(const toml::node* node, const std::string& key_path,
                          const std::string& rule) const {
  const toml::source_region& where = node ? node->source() : state_->where;
  throw CampaignError(state_->file, where.begin.line, where.begin.column, key_path, rule);
}

void TableReader::fail_missing(std::string_view key) const {
  fail_at(nullptr, join_path(state_->prefix, key), "required key is missing");
}

void TableReader::fail(std::string_view key, const std::string& rule) const {
  fail_at(state_->table->get(key), join_path(state_->prefix, key), rule);
}

double TableReader::to_number(const toml::node& node, const std::string& key_path,
                              const Range& range, const char* type_rule) const {
  double v = 0.0;
  if (const auto* f = node.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    fail_at(&node, key_path, std::string(type_rule) + " (got " + type_name(node) + ")");
  }
  if (!std::isfinite(v)) fail_at(&node, key_path, "must be a finite number");
  if (!range.contains(v)) fail_at(&node, key_path, range.rule() + " (got " + number_text(v) + ")");
  return v;
}

double TableReader::number(std::string_view key, const Range& range) {
  const toml::node* node = find(key);
  if (!node) fail_missing(key);
  return to_number(*node, join_path(state_->prefix, key), range, "must be a number");
}

double TableReader::number(std::string_view key, double fallback, const Range& range) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  return to_number(*node, join_path(state_->prefix, key), range, "must be a number");
}

std::int64_t TableReader::integer(std::string_view key, const Range& range) {
  if (!has(key)) {
    find(key);
    fail_missing(key);
  }
  return integer(key, 0, range);
}

std::int64_t TableReader::integer(std::string_view key, std::int64_t fallback,
                                  const Range& range) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const std::string key_path = join_path(state_->prefix, key);
  const auto* i = node->as_integer();
  if (!i) fail_at(node, key_path, "must be an integer (got " + type_name(*node) + ")");
  const std::int64_t v = i->get();
  if (!range.contains(static_cast<double>(v))) {
    fail_at(node, key_path, range.rule() + " (got " + std::to_string(v) + ")");
  }
  return v;
}

bool TableReader::boolean(std::string_view key) {
  if (!has(key)) {
    find(key);
    fail_missing(key);
  }
  return boolean(key, false);
}

bool TableReader::boolean(std::string_view key, bool fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const auto* b = node->as_boolean();
  if (!b) {
    fail_at(node, join_path(state_->prefix, key),
            "must be a boolean (got " + type_name(*node) + ")");
  }
  return b->get();
}

std::string TableReader::string(std::string_view key) {
  if (!has(key)) {
    find(key);
    fail_missing(key);
  }
  return string(key, std::string{});
}

std::string TableReader::string(std::string_view key, std::string fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const auto* s = node->as_string();
  if (!s) {
    fail_at(node, join_path(state_->prefix, key),
            "must be a string (got " + type_name(*node) + ")");
  }
  return s->get();
}

std::string TableReader::choice(std::string_view key, const std::vector<std::string>& allowed) {
  if (!has(key)) {
    find(key);
    fail_missing(key);
  }
  return choice(key, allowed, std::string{});
}

std::string TableReader::choice(std::string_view key, const std::vector<std::string>& allowed,
                                std::string fallback) {
  if (!has(key)) {
    find(key);
    return fallback;
  }
  std::string v = string(key, std::string{});
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    std::string rule = "must be one of: ";
    for (std::size_t i = 0; i < allowed.size(); ++i) rule += (i ? ", " : "") + allowed[i];
    fail_at(state_->table->get(key), join_path(state_->prefix, key),
            rule + " (got \"" + v + "\")");
  }
  return v;
}

std::vector<double> TableReader::read_numbers(const toml::node& node, std::string_view key,
                                              const Range& range) const {
  const std::string key_path = join_path(state_->prefix, key);
  const auto* arr = node.as_array();
  if (!arr) {
    fail_at(&node, key_path, "must be an array of numbers (got " + type_name(node) + ")");
  }
  std::vector<double> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    out.push_back(to_number((*arr)[i], index_path(key_path, i), range, "must be a number"));
  }
  return out;
}

std::array<double, 3> TableReader::read_vec3(const toml::node& node, std::string_view key,
                                             const Range& range) const {
  const auto* arr = node.as_array();
  if (!arr || arr->size() != 3) {
    const std::string got =
        arr ? std::to_string(arr->size()) + " elements" : type_name(node);
    fail_at(&node, join_path(state_->prefix, key),
            "must be an array of 3 numbers (got " + got + ")");
  }
  const std::vector<double> v = read_numbers(node, key, range);
  return {v[0], v[1], v[2]};
}

std::array<double, 3> TableReader::vec3(std::string_view key, const Range& range) {
  const toml::node* node = find(key);
  if (!node) fail_missing(key);
  return read_vec3(*node, key, range);
}

std::array<double, 3> TableReader::vec3(std::string_view key,
                                        const std::array<double, 3>& fallback,
                                        const Range& range) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  return read_vec3(*node, key, range);
}

std::vector<double> TableReader::numbers(std::string_view key, const Range& range) {
  const toml::node* node = find(key);
  if (!node) fail_missing(key);
  return read_numbers(*node, key, range);
}

std::vector<double> TableReader::numbers(std::string_view key, std::vector<double> fallback,
                                         const Range& range) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  return read_numbers(*node, key, range);
}

std::vector<std::string> TableReader::strings(std::string_view key, std::vector<std::string> fallback) {
  const toml::node* node = find(key);
  if (!node) return fallback;
  const std::string key_path = join_path(state_->prefix, key);
  const auto* arr = node->as_array();
  if (!arr) fail_at(node, key_path, "must be an array of strings (got " + type_name(*node) + ")");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node* e = arr->get(i);
    const auto* s = e->as_string();
    if (!s) fail_at(e, key_path + "[" + std::to_string(i) + "]", "must be a string (got " + type_name(*e) + ")");
    out.push_back(s->get());
  }
  return out;
}

TableReader TableReader::child(const toml::table* table, const std::string& prefix,
                               const toml::source_region& where) {
  for (const auto& c : state_->children) {
    if (c->prefix == prefix) return TableReader(c);
  }
  auto state = std::make_shared<State>();
  state->table = table;
  state->file = state_->file;
  state->prefix = prefix;
  state->where = where;
  state_->children.push_back(state);
  return TableReader(std::move(state));
}

TableReader TableReader::table(std::string_view key, Presence presence) {
  const toml::node* node = find(key);
  const std::string key_path = join_path(state_->prefix, key);
  if (!node) {
    if (presence == Presence::required) fail_missing(key);
    return child(&empty_table(), key_path, state_->where);
  }
  const auto* t = node->as_table();
  if (!t) fail_at(node, key_path, "must be a table (got " + type_name(*node) + ")");
  return child(t, key_path, t->source());
}

std::vector<TableReader> TableReader::tables(std::string_view key) {
  const toml::node* node = find(key);
  std::vector<TableReader> out;
  if (!node) return out;
  const std::string key_path = join_path(state_->prefix, key);
  const auto* arr = node->as_array();
  if (!arr) fail_at(node, key_path, "must be an array of tables (got " + type_name(*node) + ")");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& element = (*arr)[i];
    const auto* t = element.as_table();
    if (!t) {
      fail_at(&element, index_path(key_path, i),
              "must be a table (got " + type_name(element) + ")");
    }
    out.push_back(child(t, index_path(key_path, i), t->source()));
  }
  return out;
}

void TableReader::finish() const {
  struct Unknown {
    const State* state;
    std::string key;
    toml::source_region where;
  };
  std::vector<Unknown> unknown;
  std::vector<const State*> pending{state_.get()};
  while (!pending.empty()) {
    const State* s = pending.back();
    pending.pop_back();
    for (auto&& [k, v] : *s->table) {
      const std::string key(k.str());
      if (std::find(s->asked.begin(), s->asked.end(), key) != s->asked.end()) continue;
      // The key's own position when toml++ recorded it, else its value's.
      const toml::source_region& where = k.source().begin.line ? k.source() : v.source();
      unknown.push_back({s, key, where});
    }
    for (const auto& c : s->children) pending.push_back(c.get());
  }
  if (unknown.empty()) return;
  const auto first = std::min_element(unknown.begin(), unknown.end(), [](const auto& a, const auto& b) {
    return std::tie(a.where.begin.line, a.where.begin.column) <
           std::tie(b.where.begin.line, b.where.begin.column);
  });
  const std::vector<std::string>& asked = first->state->asked;
  std::string hint = did_you_mean(first->key, asked);
  if (hint.empty()) {
    hint = "known here: ";
    for (std::size_t i = 0; i < asked.size(); ++i) hint += (i ? ", " : "") + asked[i];
    if (asked.empty()) hint += "none";
  }
  throw CampaignError(state_->file, first->where.begin.line, first->where.begin.column,
                      join_path(first->state->prefix, first->key), "unknown key (" + hint + ")");
}

}  // namespace navmc::engine
