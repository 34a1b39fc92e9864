#pragma once
/// @file fuzz_mutators.hpp
/// The mutations of the fuzz targets (tools/fuzz/README.md), shared by the standalone driver
/// (mutate_main.cpp, which is the whole engine when no fuzzing engine is used) and by the
/// targets' custom mutators (which libFuzzer calls too). Everything is deterministic: a
/// mutation depends only on its input and on the Rng it is given.
///
/// Three levels, each a function that changes a buffer in place (never beyond `max_size`):
///  - bytes, as libFuzzer and AFL mutate: bit and byte flips, interesting bytes and integers,
///    insert / delete / duplicate / overwrite a range, truncate, a dictionary token;
///  - lines and numbers, for text formats: swap, delete, duplicate, move or repeat lines (a
///    line repeated thousands of times), CR LF, a long line, a number replaced by a boundary
///    value (0, -1, 1e308, nan, inf, 2^63, huge counts), also keeping the field's width
///    (RINEX and SP3 are fixed-column formats);
///  - TOML, for campaign files: a value replaced by one of another type or by an extreme
///    number, a table duplicated, a key line deleted, a table header turned into an array of
///    tables, a known key or a dispersion inserted into its table.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace navmc::fuzz {

/// splitmix64 (Steele, Lea & Flood 2014): a small generator with a 64-bit state; every
/// mutation draws from one, seeded from the driver's seed and the input's index.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n); 0 when n is 0.
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  /// Uniform in [lo, hi].
  std::size_t between(std::size_t lo, std::size_t hi) { return lo + below(hi - lo + 1); }
  /// True once in `n` draws on average.
  bool one_in(std::size_t n) { return below(n) == 0; }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[below(v.size())];
  }

 private:
  std::uint64_t state_;
};

/// The seed of input `index` of a run seeded with `seed` (any index, any order).
inline std::uint64_t input_seed(std::uint64_t seed, std::uint64_t index) {
  Rng r(seed ^ (index * 0xd1b54a32d192ed03ULL));
  r.next();
  return r.next();
}

// ---------------------------------------------------------------- values

/// Numbers at the edges: zeros, ±1, the double range and beyond, NaN and infinities, the
/// integer limits of 8 to 64 bits and one past them, GPS week and day lengths, huge counts,
/// and malformed numbers.
inline const std::vector<std::string>& boundary_numbers() {
  static const std::vector<std::string> v = {
      "0", "-0", "1", "-1", "2", "3", "0.5", "-0.5", "0.0", "-0.0", "1e308", "-1e308", "1e309", "-1e309",
      "1.7976931348623157e308", "4.9e-324", "1e-320", "2.2250738585072014e-308", "nan", "-nan", "+nan", "inf",
      "-inf", "+inf", "9223372036854775807", "-9223372036854775808", "9223372036854775808", "18446744073709551615",
      "18446744073709551616", "4294967295", "4294967296", "2147483647", "2147483648", "-2147483648", "-2147483649",
      "65535", "65536", "32767", "255", "256", "127", "128", "1023", "1024", "604800", "604799.999999999", "86400",
      "9999999", "99999999", "1e9", "1e12", "1e15", "1e18", "1e19", "9007199254740993", "0.1", "1e-9", "1e-300",
      "360", "-360", "90", "-90", "180", "1e6", "99999999999999999999", "0x7fffffffffffffff", "0o777", "0b1",
      "1_000", "1.", "-.5", ".5", "1e", "1e+", "--1", "1.2.3", "9.9e999", "00", "007", "+1", "1e-5", "0.001"};
  return v;
}

/// RINEX-style numbers (D exponents, no leading digit), as fixed-width fields use them.
inline const std::vector<std::string>& rinex_numbers() {
  static const std::vector<std::string> v = {
      "0.000000000000D+00", "-0.000000000000D+00", ".999999999999D+09", "9.999999999999D+99", "-9.999999999999D+99",
      "1.797693134862D+308", "1.000000000000D+309", "4.940656458412D-324", "1.000000000000d-400", "0.100000000000E+01",
      "1.000000000000e+19", "9.223372036855D+18", "1.844674407371D+19", "6.048000000000D+05", "-1.000000000000D+00",
      "1.0D", "1.0D+", "NaN", "Inf", "1.2.3", "                   ", "9999999999999999999", "0x10", "1e1000"};
  return v;
}

// ---------------------------------------------------------------- helpers

/// Buffer edits that respect `max_size` (a buffer never grows beyond it).
inline bool fits(const std::string& s, std::size_t extra, std::size_t max_size) { return s.size() + extra <= max_size; }

/// Start offsets of every line (a line ends after its '\n'; the last may have none).
inline std::vector<std::size_t> line_starts(const std::string& s) {
  std::vector<std::size_t> v;
  if (s.empty()) return v;
  v.push_back(0);
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    if (s[i] == '\n') v.push_back(i + 1);
  }
  return v;
}

/// Line `k` (with its '\n', if any) as [begin, end).
inline std::pair<std::size_t, std::size_t> line_range(const std::string& s, const std::vector<std::size_t>& starts,
                                                      std::size_t k) {
  const std::size_t b = starts[k];
  const std::size_t e = k + 1 < starts.size() ? starts[k + 1] : s.size();
  return {b, e};
}

/// The number tokens of `s`: maximal runs of digits, signs, points and exponent letters that
/// hold a digit (an exponent letter only after a digit or point).
inline std::vector<std::pair<std::size_t, std::size_t>> number_tokens(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    const bool start = digit(c) || ((c == '-' || c == '+' || c == '.') && i + 1 < s.size() &&
                                    (digit(s[i + 1]) || s[i + 1] == '.'));
    const bool after_word = i > 0 && ((s[i - 1] >= 'a' && s[i - 1] <= 'z') || (s[i - 1] >= 'A' && s[i - 1] <= 'Z') ||
                                      s[i - 1] == '_');
    if (!start || after_word) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size()) {
      const char d = s[j];
      if (digit(d) || d == '.' || d == '_') {
        ++j;
      } else if ((d == 'e' || d == 'E' || d == 'd' || d == 'D') && j + 1 < s.size() &&
                 (digit(s[j + 1]) || s[j + 1] == '+' || s[j + 1] == '-')) {
        j += 2;
      } else {
        break;
      }
    }
    out.emplace_back(i, j);
    i = j;
  }
  return out;
}

/// `v` right-aligned in `width` columns (cut to the width if longer).
inline std::string fit_width(const std::string& v, std::size_t width) {
  if (v.size() >= width) return v.substr(0, width);
  return std::string(width - v.size(), ' ') + v;
}

// ---------------------------------------------------------------- bytes

/// One byte-level mutation, as libFuzzer's and AFL's: `dictionary` tokens are inserted or
/// written over the text.
inline void mutate_bytes(std::string& s, Rng& r, std::size_t max_size, const std::vector<std::string>& dictionary) {
  static const char kBytes[] = {'\0', '\x01', '\x7f', '\x80', '\xff', '\n', '\r', ' ',  '\t', '"', '\'', '[',
                                ']',  '=',    '#',    '.',    ',',    '{',  '}',  '\\', '-',  '+', 'D',  'E',
                                'e',  '0',    '9',    ':',    '*',    'P',  '%',  '/'};
  static const std::uint64_t kIntegers[] = {0,
                                            1,
                                            0x7f,
                                            0x80,
                                            0xff,
                                            0x7fff,
                                            0xffff,
                                            0x7fffffff,
                                            0x80000000,
                                            0xffffffff,
                                            0x7fffffffffffffffULL,
                                            0x8000000000000000ULL,
                                            0xffffffffffffffffULL,
                                            0x100000000ULL,
                                            0xfffffffffffffffeULL};
  switch (r.below(11)) {
    case 0:  // flip a bit
      if (!s.empty()) s[r.below(s.size())] ^= static_cast<char>(1u << r.below(8));
      break;
    case 1:  // a random byte
      if (!s.empty()) s[r.below(s.size())] = static_cast<char>(r.below(256));
      break;
    case 2:  // an interesting byte, written or inserted
      if (!s.empty() && r.one_in(2)) {
        s[r.below(s.size())] = kBytes[r.below(sizeof kBytes)];
      } else if (fits(s, 1, max_size)) {
        s.insert(s.begin() + static_cast<std::ptrdiff_t>(r.below(s.size() + 1)), kBytes[r.below(sizeof kBytes)]);
      }
      break;
    case 3: {  // insert random bytes
      const std::size_t n = r.between(1, 8);
      if (!fits(s, n, max_size)) break;
      std::string ins;
      for (std::size_t k = 0; k < n; ++k) ins += static_cast<char>(r.below(256));
      s.insert(r.below(s.size() + 1), ins);
      break;
    }
    case 4: {  // delete a range
      if (s.empty()) break;
      const std::size_t b = r.below(s.size());
      const std::size_t n = std::min(s.size() - b, r.one_in(4) ? r.between(1, 4096) : r.between(1, 16));
      s.erase(b, n);
      break;
    }
    case 5: {  // duplicate a range at another place
      if (s.empty()) break;
      const std::size_t b = r.below(s.size());
      const std::size_t n = std::min(s.size() - b, r.between(1, 256));
      if (!fits(s, n, max_size)) break;
      const std::string piece = s.substr(b, n);
      s.insert(r.below(s.size() + 1), piece);
      break;
    }
    case 6: {  // overwrite a range with another range
      if (s.size() < 2) break;
      const std::size_t from = r.below(s.size());
      const std::size_t to = r.below(s.size());
      const std::size_t n = std::min({s.size() - from, s.size() - to, r.between(1, 64)});
      const std::string piece = s.substr(from, n);
      s.replace(to, n, piece);
      break;
    }
    case 7: {  // an interesting integer, little-endian, 1 to 8 bytes
      const std::uint64_t v = kIntegers[r.below(sizeof kIntegers / sizeof kIntegers[0])];
      const std::size_t w = std::size_t{1} << r.below(4);
      if (s.size() < w) break;
      const std::size_t at = r.below(s.size() - w + 1);
      for (std::size_t k = 0; k < w; ++k) s[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
      break;
    }
    case 8:  // truncate
      s.resize(r.below(s.size() + 1));
      break;
    case 9: {  // a dictionary token, inserted or written over
      if (dictionary.empty()) break;
      const std::string& t = r.pick(dictionary);
      if (!s.empty() && r.one_in(2) && t.size() <= s.size()) {
        s.replace(r.below(s.size() - t.size() + 1), t.size(), t);
      } else if (fits(s, t.size(), max_size)) {
        s.insert(r.below(s.size() + 1), t);
      }
      break;
    }
    default: {  // change an ASCII digit
      std::vector<std::size_t> digits;
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] >= '0' && s[i] <= '9') digits.push_back(i);
      }
      if (!digits.empty()) s[r.pick(digits)] = static_cast<char>('0' + r.below(10));
      break;
    }
  }
}

// ---------------------------------------------------------------- lines and numbers

/// A number token replaced by a boundary value; `keep_width`: right-aligned in the token's
/// columns (with its leading blanks), as a fixed-column format needs. `numbers` defaults to
/// boundary_numbers().
inline void replace_number(std::string& s, Rng& r, std::size_t max_size, bool keep_width,
                           const std::vector<std::string>& numbers = boundary_numbers()) {
  const auto tokens = number_tokens(s);
  if (tokens.empty()) return;
  auto [b, e] = r.pick(tokens);
  const std::string& v = r.pick(numbers);
  if (keep_width) {
    while (b > 0 && s[b - 1] == ' ') --b;  // the field's leading blanks belong to it
    s.replace(b, e - b, fit_width(v, e - b));
  } else if (fits(s, v.size(), max_size)) {
    s.replace(b, e - b, v);
  }
}

/// One line-level mutation.
inline void mutate_lines(std::string& s, Rng& r, std::size_t max_size) {
  const std::vector<std::size_t> starts = line_starts(s);
  if (starts.empty()) return;
  const std::size_t n = starts.size();
  const auto [b, e] = line_range(s, starts, r.below(n));
  const std::string line = s.substr(b, e - b);
  const std::string line_nl = line.ends_with('\n') ? line : line + '\n';
  switch (r.below(11)) {
    case 0: {  // swap two lines
      const auto [b2, e2] = line_range(s, starts, r.below(n));
      if (b2 == b) break;
      const std::string other = s.substr(b2, e2 - b2);
      if (!line.ends_with('\n') || !other.ends_with('\n')) break;
      if (b < b2) {
        s.replace(b2, e2 - b2, line);
        s.replace(b, e - b, other);
      } else {
        s.replace(b, e - b, other);
        s.replace(b2, e2 - b2, line);
      }
      break;
    }
    case 1:  // delete a line
      s.erase(b, e - b);
      break;
    case 2:  // duplicate a line
      if (fits(s, line_nl.size(), max_size)) s.insert(e, line.ends_with('\n') ? line : '\n' + line);
      break;
    case 3: {  // repeat a line many times
      const std::size_t times = r.one_in(3) ? r.between(100, 20000) : r.between(2, 50);
      if (line_nl.empty() || !fits(s, line_nl.size() * times, max_size)) break;
      std::string rep;
      rep.reserve(line_nl.size() * times);
      for (std::size_t k = 0; k < times; ++k) rep += line_nl;
      s.insert(b, rep);
      break;
    }
    case 4: {  // move a line
      s.erase(b, e - b);
      const std::vector<std::size_t> st = line_starts(s);
      const std::size_t at = st.empty() ? 0 : st[r.below(st.size())];
      s.insert(at, line_nl);
      break;
    }
    case 5:  // a blank line, or an empty one
      if (fits(s, 2, max_size)) s.insert(b, r.one_in(2) ? "\n" : "   \n");
      break;
    case 6:  // truncate at a line boundary (or inside the last kept line)
      s.resize(r.one_in(2) ? b : b + r.below(e - b + 1));
      break;
    case 7: {  // CR LF: every line, or one
      if (r.one_in(2)) {
        std::string t;
        for (char c : s) {
          if (c == '\n') t += '\r';
          t += c;
        }
        if (t.size() <= max_size) s = std::move(t);
      } else if (line.ends_with('\n') && fits(s, 1, max_size)) {
        s.insert(e - 1, "\r");
      }
      break;
    }
    case 8:  // no final newline, or a NUL inside a line
      if (r.one_in(2)) {
        while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
      } else if (e > b) {
        s[b + r.below(e - b)] = '\0';
      }
      break;
    case 9: {  // a very long line
      const std::size_t len = r.one_in(2) ? r.between(81, 200) : r.between(4096, 100000);
      if (!fits(s, len + 1, max_size)) break;
      std::string longline(len, r.one_in(2) ? ' ' : '9');
      s.insert(b, longline + '\n');
      break;
    }
    default: {  // the line cut at a random column (the rest of the file kept)
      const std::size_t end = line.ends_with('\n') ? e - 1 : e;
      if (end > b) {
        const std::size_t cut = b + r.below(end - b);
        s.erase(cut, end - cut);
      }
      break;
    }
  }
}

/// A splice: the head of `a` up to a random line, then the tail of `b` from a random line.
inline std::string splice_lines(const std::string& a, const std::string& b, Rng& r, std::size_t max_size) {
  const std::vector<std::size_t> sa = line_starts(a), sb = line_starts(b);
  const std::size_t cut_a = sa.empty() ? 0 : sa[r.below(sa.size())];
  const std::size_t cut_b = sb.empty() ? 0 : sb[r.below(sb.size())];
  std::string out = a.substr(0, cut_a) + b.substr(cut_b);
  if (out.size() > max_size) out.resize(max_size);
  return out;
}

// ---------------------------------------------------------------- TOML

/// What TOML mutations draw from.
struct TomlVocabulary {
  std::vector<std::string> keys;     ///< dotted key paths of the leaves ("sensors.gnss.mask_deg")
  std::vector<std::string> targets;  ///< dispersion targets ("sensors.radar_imu.lever_arm_m")
  std::vector<std::string> presets;  ///< every preset name a key may take ("tactical_rlg")
};

/// TOML values of every type: strings (preset names, paths, dates as text), booleans, arrays
/// of every length and mixed types, inline tables, dates and times, and boundary numbers.
inline std::string toml_value(Rng& r, const TomlVocabulary& v) {
  static const std::vector<std::string> kOthers = {
      "true", "false", "\"\"", "\"x\"", "''", "'lit'", "\"\"\"\nmulti\nline\"\"\"", "[]", "[1]", "[1, 2]",
      "[1, 2, 3]", "[1, 2, 3, 4]", "[0.0, 0.0, 0.0]", "[1e308, -1e308, 1e308]", "[nan, inf, -inf]",
      "[\"a\", 1]", "[[1, 2], [3]]", "[[1, 2, 3], [4, 5, 6], [7, 8, 9]]", "{}", "{ a = 1 }",
      "{ normal = { mean = 0.0, sigma = 1.0 } }", "1979-05-27T07:32:00Z", "1979-05-27T00:32:00.999999-07:00",
      "1979-05-27T07:32:00", "1979-05-27", "07:32:00", "2262-04-11T23:47:16.854775807Z", "2262-04-12T00:00:00Z",
      "1677-09-21T00:12:43Z", "9999-12-31T23:59:59Z", "0000-01-01T00:00:00Z", "2020-06-25T12:00:00+23:59",
      "\"2020-06-25T12:00:00Z\"", "\"inf\"", "\"nan\"", "\"/dev/null\"", "\"/nonexistent\"", "\"..\"",
      "\"../data/gnss/brdc1820.10n\"", "\"../data/gnss/igs15904.sp3\"", "\"builtin\"", "\"../x\"", "\"a/b\"",
      "\".hidden\"", "\"\\u0000\"", "\"\\n\"", "\"\\u00e9t\\u00e9\""};
  switch (r.below(4)) {
    case 0: return r.pick(boundary_numbers());
    case 1:
      if (!v.presets.empty()) return "\"" + r.pick(v.presets) + "\"";
      return r.pick(kOthers);
    case 2: {  // an array of boundary numbers
      const std::size_t n = r.below(5);
      std::string a = "[";
      for (std::size_t k = 0; k < n; ++k) a += (k ? ", " : "") + r.pick(boundary_numbers());
      return a + "]";
    }
    default: return r.pick(kOthers);
  }
}

/// A dispersion entry for `[dispersions]`: a target with a random prefix, a random kind and
/// random parameters.
inline std::string toml_dispersion(Rng& r, const TomlVocabulary& v) {
  static const std::vector<std::string> kPrefixes = {"", "", "truth.", "filter.", "world.", "truth.truth."};
  static const std::vector<std::string> kKinds = {"fixed", "uniform", "normal", "truncated_normal", "lognormal",
                                                  "choice", "uniform_time", "grid", "bogus"};
  const std::string target = v.targets.empty() ? std::string("scenario.duration_s") : r.pick(v.targets);
  const std::string& kind = r.pick(kKinds);
  const auto num = [&] { return r.one_in(3) ? r.pick(boundary_numbers()) : std::to_string(r.below(100)); };
  std::string params;
  if (kind == "fixed") {
    params = r.one_in(2) ? num() : "[" + num() + ", " + num() + ", " + num() + "]";
  } else if (kind == "uniform") {
    params = r.one_in(2) ? "[" + num() + ", " + num() + "]" : "{ lo = " + num() + ", hi = [" + num() + ", 1, 2] }";
  } else if (kind == "normal") {
    params = "{ mean = " + num() + ", sigma = " + num() + " }";
  } else if (kind == "truncated_normal") {
    params = "{ mean = " + num() + ", sigma = " + num() + ", lo = " + num() + ", hi = " + num() + " }";
  } else if (kind == "lognormal") {
    params = "{ mu = " + num() + ", sigma = " + num() + " }";
  } else if (kind == "choice") {
    const std::size_t n = r.below(4);
    params = "[";
    for (std::size_t k = 0; k < n; ++k) {
      params += (k ? ", \"" : "\"") + (v.presets.empty() ? std::string("x") : r.pick(v.presets)) + "\"";
    }
    params += "]";
    if (r.one_in(2)) params += ", weights = [" + num() + ", " + num() + "]";
  } else if (kind == "uniform_time") {
    params = r.one_in(2) ? "[2020-06-25T00:00:00Z, 2020-06-26T00:00:00Z]"
                         : "[\"2262-04-11T00:00:00Z\", 1677-09-22T00:00:00Z]";
  } else if (kind == "grid") {
    const std::size_t n = r.below(6);
    params = "[";
    for (std::size_t k = 0; k < n; ++k) params += (k ? ", " : "") + num();
    params += "]";
  } else {
    params = toml_value(r, v);
  }
  std::string line = "\"" + r.pick(kPrefixes) + target + "\" = { " + kind + " = " + params;
  if (r.one_in(4)) line += ", per_axis = " + std::string(r.one_in(2) ? "false" : "1");
  return line + " }";
}

namespace detail {
/// The line with its comment and surrounding blanks removed (approximate: a '#' inside a
/// string ends it too, which only makes a mutation less targeted).
inline std::string toml_code(std::string_view line) {
  const std::size_t hash = line.find('#');
  std::string_view t = line.substr(0, hash);
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (!t.empty() && blank(t.back())) t.remove_suffix(1);
  while (!t.empty() && (t.front() == ' ' || t.front() == '\t')) t.remove_prefix(1);
  return std::string(t);
}
}  // namespace detail

/// One TOML-level mutation of a campaign file.
inline void mutate_toml(std::string& s, Rng& r, std::size_t max_size, const TomlVocabulary& v) {
  const std::vector<std::size_t> starts = line_starts(s);
  std::vector<std::size_t> key_lines, table_lines;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const auto [b, e] = line_range(s, starts, k);
    const std::string code = detail::toml_code(std::string_view(s).substr(b, e - b));
    if (code.starts_with("[")) {
      table_lines.push_back(k);
    } else if (code.find('=') != std::string::npos) {
      key_lines.push_back(k);
    }
  }
  const auto insert_line = [&](std::size_t at, const std::string& text) {
    if (fits(s, text.size() + 1, max_size)) s.insert(at, text + "\n");
  };
  switch (r.below(9)) {
    case 0:
    case 1: {  // a value replaced by one of another type (or an extreme number)
      if (key_lines.empty()) break;
      const auto [b, e] = line_range(s, starts, r.pick(key_lines));
      const std::size_t eq = s.find('=', b);
      if (eq == std::string::npos || eq >= e) break;
      std::size_t end = s.find('#', eq);  // keep a trailing comment
      if (end == std::string::npos || end > e) end = e;
      while (end > eq + 1 && (s[end - 1] == '\n' || s[end - 1] == '\r')) --end;
      const std::string value = " " + toml_value(r, v) + (end < e && s[end] == '#' ? " " : "");
      if (fits(s, value.size(), max_size)) s.replace(eq + 1, end - eq - 1, value);
      break;
    }
    case 2: {  // a table duplicated (header and body, appended at the end)
      if (table_lines.empty()) break;
      const std::size_t i = r.below(table_lines.size());
      const std::size_t b = starts[table_lines[i]];
      const std::size_t e = i + 1 < table_lines.size() ? starts[table_lines[i + 1]] : s.size();
      const std::string table = s.substr(b, e - b);
      if (fits(s, table.size() + 1, max_size)) s += "\n" + table;
      break;
    }
    case 3: {  // a key line, or a table header, deleted
      const std::vector<std::size_t>& from = r.one_in(4) && !table_lines.empty() ? table_lines : key_lines;
      if (from.empty()) break;
      const auto [b, e] = line_range(s, starts, r.pick(from));
      s.erase(b, e - b);
      break;
    }
    case 4: {  // [x] <-> [[x]]
      if (table_lines.empty()) break;
      const auto [b, e] = line_range(s, starts, r.pick(table_lines));
      const std::string line = s.substr(b, e - b);
      const std::string code = detail::toml_code(line);
      std::string repl = code.starts_with("[[") ? code.substr(1, code.size() - 2) : "[" + code + "]";
      if (fits(s, 2, max_size)) s.replace(b, e - b, repl + "\n");
      break;
    }
    case 5:
    case 6: {  // a known key with a random value, in its table (created at the end if absent)
      if (v.keys.empty()) break;
      const std::string& key = r.pick(v.keys);
      const std::size_t dot = key.rfind('.');
      const std::string table = dot == std::string::npos ? "" : key.substr(0, dot);
      const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
      const std::string line = leaf + " = " + toml_value(r, v);
      for (std::size_t k : table_lines) {
        const auto [b, e] = line_range(s, starts, k);
        const std::string code = detail::toml_code(std::string_view(s).substr(b, e - b));
        if (code == "[" + table + "]" || code == "[[" + table + "]]") {
          insert_line(e, line);
          return;
        }
      }
      if (table.empty()) {
        insert_line(0, line);
      } else if (fits(s, table.size() + line.size() + 6, max_size)) {
        s += "\n[" + table + "]\n" + line + "\n";
      }
      break;
    }
    case 7: {  // a dispersion, in [dispersions] (created at the end if absent)
      const std::string line = toml_dispersion(r, v);
      for (std::size_t k : table_lines) {
        const auto [b, e] = line_range(s, starts, k);
        if (detail::toml_code(std::string_view(s).substr(b, e - b)) == "[dispersions]") {
          insert_line(e, line);
          return;
        }
      }
      if (fits(s, line.size() + 16, max_size)) s += "\n[dispersions]\n" + line + "\n";
      break;
    }
    default: {  // a key renamed: a character dropped, doubled or changed, or a known leaf name
      if (key_lines.empty()) break;
      const auto [b, e] = line_range(s, starts, r.pick(key_lines));
      std::size_t kb = b;
      while (kb < e && (s[kb] == ' ' || s[kb] == '\t')) ++kb;
      const std::size_t eq = s.find('=', kb);
      if (eq == std::string::npos || eq >= e || eq == kb) break;
      std::size_t ke = eq;
      while (ke > kb && s[ke - 1] == ' ') --ke;
      if (ke == kb) break;
      const std::size_t at = kb + r.below(ke - kb);
      switch (r.below(4)) {
        case 0: s.erase(at, 1); break;
        case 1: s.insert(at, 1, s[at]); break;
        case 2: s[at] = static_cast<char>('a' + r.below(26)); break;
        default:
          if (!v.keys.empty()) {
            const std::string& k = r.pick(v.keys);
            s.replace(kb, ke - kb, k.substr(k.rfind('.') == std::string::npos ? 0 : k.rfind('.') + 1));
          }
          break;
      }
      break;
    }
  }
}

}  // namespace navmc::fuzz
