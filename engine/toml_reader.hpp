#pragma once
/// @file toml_reader.hpp
/// A strict reader over toml++ tables for campaign files. It turns every problem a user can
/// make in a campaign file (a TOML syntax error, an unknown or misspelt key, a wrong type, a
/// value out of range, a missing required key) into one CampaignError that names the file,
/// the line and column of the offending value and its key path, e.g.
///
///     paper.toml:12:15: sensors.radar_imu.lever_arm_m[2]: must be a number (got string)
///
/// Usage: parse the file, wrap the root table in a TableReader, read every key the campaign
/// knows (with a default or as required), then call `finish()` on the root reader: any key
/// present in the file but never asked for, in the root or in any sub-table reached through
/// `table()` / `tables()`, is reported as "unknown key (did you mean KEY?)" when a key known
/// there is a likely misspelling of it (closest_names()), else "unknown key (known here: ...)".
///
/// This layer knows nothing of navmc's models and does no unit conversion: values come back
/// exactly as written (degrees stay degrees); the caller converts to SI once, and can report
/// a rule it checks itself at the value's position with `fail()`.
///
/// Lifetime: a TableReader refers to the toml::table it reads; the table must outlive every
/// reader made from it.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace navmc::engine {

/// A campaign file broke a rule. The message reads `FILE:LINE:COL: KEY_PATH: RULE`
/// (`FILE:LINE:COL: RULE` for syntax errors, which have no key path).
class CampaignError : public std::runtime_error {
 public:
  CampaignError(std::string file, std::uint32_t line, std::uint32_t column,
                std::string key_path, std::string rule);
  const std::string& file() const noexcept { return file_; }
  std::uint32_t line() const noexcept { return line_; }      ///< 1-based; 0 if unknown
  std::uint32_t column() const noexcept { return column_; }  ///< 1-based; 0 if unknown
  const std::string& key_path() const noexcept { return key_path_; }
  const std::string& rule() const noexcept { return rule_; }

 private:
  std::string file_;
  std::uint32_t line_, column_;
  std::string key_path_, rule_;
};

/// Parses a TOML file; a syntax error (or an unreadable file) becomes a CampaignError at
/// toml++'s position with toml++'s description as the rule.
toml::table parse_toml_file(const std::filesystem::path& path);

/// Parses TOML text; `source_name` is the file name used in positions and errors.
toml::table parse_toml_string(std::string_view text, std::string source_name);

/// The names of `known` closest to `word` by edit distance, for "did you mean" messages: the
/// optimal-string-alignment distance (insertions, deletions, substitutions and transpositions of
/// two adjacent characters, each counting 1; Damerau 1964, Boytsev 2011), over bytes and case
/// sensitive. A name is a likely misspelling when its distance is at most a third of the
/// word's length (at least 1, at most 5). Returns the closest such names, at most `max_names`
/// (those at the smallest distance, in `known`'s order); empty if none is close.
std::vector<std::string> closest_names(std::string_view word, const std::vector<std::string>& known,
                                       std::size_t max_names = 2);

/// "did you mean a?" or "did you mean a or b?" for closest_names(word, known); "" if none.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& known);

/// An allowed interval for a number, checked after the type. Built only by the named
/// constructors, so that a braced list never silently converts into one.
class Range {
 public:
  static Range any() { return Range{}; }
  static Range positive();      ///< > 0
  static Range non_negative();  ///< >= 0
  static Range in_range(double lo, double hi);  ///< [lo, hi], inclusive
  static Range half_open(double lo, double hi);  ///< [lo, hi)
  static Range open_closed(double lo, double hi);  ///< (lo, hi]
  static Range greater_than(double lo);            ///< > lo
  static Range open(double lo, double hi);         ///< (lo, hi)

  bool contains(double v) const noexcept;
  const std::string& rule() const noexcept { return rule_; }  ///< e.g. "must be > 0"

 private:
  Range() = default;
  double lo_ = 0.0, hi_ = 0.0;
  bool has_lo_ = false, lo_open_ = false, has_hi_ = false, hi_open_ = false;
  std::string rule_;
};

/// Whether a sub-table may be absent.
enum class Presence { optional, required };

/// Reads typed values from one TOML table and records which keys were asked for.
/// Every getter has two forms: without a fallback the key is required (missing → error at
/// the enclosing table's position); with a fallback a missing key yields the fallback (the
/// fallback itself is not range-checked). A present value of the wrong type or out of range
/// is always an error at the value's position. Numbers must be finite.
class TableReader {
 public:
  /// Reads `root`; `file` names it in errors (defaults to the path toml++ recorded when
  /// parsing, or "<toml>").
  explicit TableReader(const toml::table& root, std::string file = {});

  /// A floating-point number; TOML integers are accepted and converted.
  double number(std::string_view key, const Range& range = Range::any());
  double number(std::string_view key, double fallback, const Range& range = Range::any());

  /// A TOML integer (a float such as 100.0 is rejected).
  std::int64_t integer(std::string_view key, const Range& range = Range::any());
  std::int64_t integer(std::string_view key, std::int64_t fallback,
                       const Range& range = Range::any());

  bool boolean(std::string_view key);
  bool boolean(std::string_view key, bool fallback);

  std::string string(std::string_view key);
  std::string string(std::string_view key, std::string fallback);

  /// A string that must be one of `allowed` ("must be one of: a, b, c").
  std::string choice(std::string_view key, const std::vector<std::string>& allowed);
  std::string choice(std::string_view key, const std::vector<std::string>& allowed,
                     std::string fallback);

  /// An array of exactly 3 numbers; `range` applies to each element.
  std::array<double, 3> vec3(std::string_view key, const Range& range = Range::any());
  std::array<double, 3> vec3(std::string_view key, const std::array<double, 3>& fallback,
                             const Range& range = Range::any());

  /// An array of numbers of any length; `range` applies to each element.
  std::vector<double> numbers(std::string_view key, const Range& range = Range::any());
  std::vector<double> numbers(std::string_view key, std::vector<double> fallback,
                              const Range& range = Range::any());

  /// An array of strings of any length (each element's position in errors).
  std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback);

  /// A sub-table (a `[section]` or an inline table). Missing: an empty reader if optional,
  /// an error if required. Its keys are checked by this reader's `finish()`.
  TableReader table(std::string_view key, Presence presence = Presence::optional);

  /// An array of tables (`[[section]]`); missing → empty. Element i has path `key[i]`.
  std::vector<TableReader> tables(std::string_view key);

  /// Whether `key` is present. Does not count as reading it.
  bool has(std::string_view key) const;

  /// The raw value of `key` (nullptr if absent), counted as read: for values no getter here
  /// reads (date-times, arrays of strings, `inf` written as text). Report a rule it breaks
  /// with `fail()`.
  const toml::node* node(std::string_view key);
  /// The raw value of `key` (nullptr if absent), not counted as read.
  const toml::node* peek(std::string_view key) const;

  /// Every key present, in file order. Does not count as reading them (for tables whose
  /// keys are data, e.g. dispersion targets: read each one, or `table()` it, as usual).
  std::vector<std::string> keys() const;

  /// Throws a CampaignError for `key` with `rule`, at the key's value if present, else at
  /// this table. For rules the caller checks itself (e.g. after converting units).
  [[noreturn]] void fail(std::string_view key, const std::string& rule) const;

  /// Throws a CampaignError for the first key in the file (in this table or any sub-table
  /// reached through this reader) that was never asked for: "unknown key (did you mean b?)"
  /// when a key asked for there is close to it (closest_names()), else
  /// "unknown key (known here: a, b, c)".
  void finish() const;

  const std::string& path() const noexcept;  ///< this table's key path ("" for the root)
  const std::string& file() const noexcept;

 private:
  struct State;
  explicit TableReader(std::shared_ptr<State> state);

  const toml::node* find(std::string_view key);  // marks `key` as asked
  [[noreturn]] void fail_at(const toml::node* node, const std::string& key_path,
                            const std::string& rule) const;
  [[noreturn]] void fail_missing(std::string_view key) const;
  double to_number(const toml::node& node, const std::string& key_path, const Range& range,
                   const char* type_rule) const;
  std::array<double, 3> read_vec3(const toml::node& node, std::string_view key,
                                  const Range& range) const;
  std::vector<double> read_numbers(const toml::node& node, std::string_view key,
                                   const Range& range) const;
  TableReader child(const toml::table* table, const std::string& prefix,
                    const toml::source_region& where);

  std::shared_ptr<State> state_;
};

}  // namespace navmc::engine
