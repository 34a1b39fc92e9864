#pragma once
/// @file fuzz_contract.hpp
/// What counts as a finding, for every fuzz target (tools/fuzz/README.md). Per input, the
/// reader under test must either return, or throw one of the input-error types the program
/// turns into exit 2 (tools/navmc/main.cpp): engine::CampaignError, ConfigError,
/// DataFileError — and, for the results readers, an io::Hdf5Error that io::is_read_error()
/// calls a read error (exit 2; any other exits 1 and is a finding). A thrown error must name
/// the input as the harness named it and, for a text input, a line: `NAME:LINE:` with
/// LINE ≥ 1, except the whole-file messages each target lists (an empty file; an SP3 file
/// with too few epochs to interpolate), which are counted apart by message. Anything else is
/// a finding: another exception (std::bad_alloc, std::out_of_range, std::logic_error ...),
/// an error that names no input or no line, an accepted input that breaks the reader's
/// documented output contract (checked by the target), a crash, a sanitizer report, or
/// (libFuzzer -timeout, the driver's --timeout-s) a hang. A finding writes the input to
/// `$NAVMC_FUZZ_ARTIFACTS/finding-<family>-<hash>` (default: the working folder), says why
/// on stderr and aborts (the driver's keep-going mode counts it and goes on).
///
/// The statistics (inputs tried, accepted by judgement, refused by error type, refused
/// without a line by message, notes, findings) are printed to stderr when the process ends,
/// under libFuzzer and the standalone driver alike.

#include <cxxabi.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/toml_reader.hpp"

namespace navmc::fuzz {

/// A message allowed without a line (a whole-file error): `rule` must start the rule text,
/// i.e. what follows `NAME: ` (DataFileError) or `NAME:0:0: ` (CampaignError).
struct WholeFileRule {
  std::string rule;
  std::string why;  ///< why no line applies (README.md lists them)
};

/// What one target expects of the errors it provokes.
struct Expectation {
  std::string family;               ///< "campaign", "set", "rinex", "sp3", "results"
  std::vector<std::string> names;   ///< the input names an error may start with
  bool has_lines = true;            ///< text input: a refusal names a line
  std::vector<WholeFileRule> whole_file;  ///< refusals allowed without a line
  bool hdf5_errors = false;         ///< io::Hdf5Error is a refusal (results readers)
  /// The error may name another file than the input (the campaign recorded in a results
  /// file names its own): its name is not checked.
  bool any_name = false;
};

/// The counts printed at the end.
struct Statistics {
  std::string family;
  std::uint64_t tried = 0, accepted = 0, refused = 0;
  std::map<std::string, std::uint64_t> accepted_by_judgement;  ///< how each accepted input was judged benign
  std::map<std::string, std::uint64_t> refused_by_type;
  std::map<std::string, std::uint64_t> refused_without_line;  ///< by the whole-file rule allowed
  std::map<std::string, std::uint64_t> notes;                 ///< target-specific counts
  /// Findings by their message with numbers as N (keep-going mode), and the first input of each.
  std::map<std::string, std::uint64_t> findings;
  std::map<std::string, std::string> finding_inputs;
  bool printed = false;
};

/// Thrown by finding() in keep-going mode (the driver's --keep-going): the driver records the
/// finding and goes on with the next input. Not a std::exception, so that no reader's
/// handler takes it for an input error.
struct Finding {};

/// Keep-going mode: a finding is counted and its first input written, and the run goes on
/// (the driver exits 1 at the end). Off: a finding aborts (libFuzzer's way).
inline bool& keep_going() {
  static bool k = false;
  return k;
}

inline Statistics& statistics() {
  static Statistics s;
  return s;
}

/// The input being run, for finding(): set by InputScope.
struct CurrentInput {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  bool written = false;  ///< finding() wrote it
};
inline CurrentInput& current_input() {
  static CurrentInput c;
  return c;
}

/// Marks `data` as the input being run, for the lifetime of the scope.
class InputScope {
 public:
  InputScope(const std::uint8_t* data, std::size_t size) { current_input() = {data, size, false}; }
  ~InputScope() { current_input() = {}; }
  InputScope(const InputScope&) = delete;
  InputScope& operator=(const InputScope&) = delete;
};

/// FNV-1a of the input, for artifact names.
inline std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 0x100000001b3ULL;
  return h;
}

/// Writes the current input to the artifacts folder; returns the path ("" if it could not).
inline std::string write_current_input(const char* kind) {
  const CurrentInput& in = current_input();
  const char* dir = std::getenv("NAVMC_FUZZ_ARTIFACTS");
  char name[64];
  std::snprintf(name, sizeof name, "%s-%s-%016llx", kind, statistics().family.c_str(),
                static_cast<unsigned long long>(fnv1a(in.data, in.size)));
  const std::string path = (dir && *dir ? std::string(dir) + "/" : std::string()) + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return "";
  const bool ok = in.size == 0 || std::fwrite(in.data, 1, in.size, f) == in.size;
  return std::fclose(f) == 0 && ok ? path : "";
}

/// A finding: the input is written, the reason printed, the process aborted (libFuzzer and
/// the driver both report the abort).
[[noreturn]] inline void finding(const std::string& what) {
  std::string kind;  // the message with its numbers as N, cut to 200 characters
  for (std::size_t i = 0; i < what.size() && kind.size() < 200; ++i) {
    if (what[i] >= '0' && what[i] <= '9') {
      while (i + 1 < what.size() && ((what[i + 1] >= '0' && what[i + 1] <= '9') || what[i + 1] == '.')) ++i;
      kind += 'N';
    } else {
      kind += what[i];
    }
  }
  Statistics& s = statistics();
  const bool first = s.findings[kind]++ == 0;
  if (first || !keep_going()) {
    const std::string path = write_current_input("finding");
    current_input().written = true;
    s.finding_inputs[kind] = path;
    const std::string shown = what.size() > 600 ? what.substr(0, 600) + " [...]" : what;
    std::fprintf(stderr, "\nnavmc-fuzz: FINDING in %s: %s\nnavmc-fuzz: input (%zu bytes) written to %s\n",
                 s.family.c_str(), shown.c_str(), current_input().size,
                 path.empty() ? "(could not write)" : path.c_str());
    std::fflush(stderr);
  }
  if (keep_going()) throw Finding{};
  std::abort();
}

/// Throws nothing; reports a broken invariant of an accepted input as a finding.
inline void require_benign(bool ok, const std::string& what) {
  if (!ok) finding("accepted input breaks the contract: " + what);
}

inline std::string demangled(const std::type_info& t) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> n(abi::__cxa_demangle(t.name(), nullptr, nullptr, &status), std::free);
  return status == 0 && n ? std::string(n.get()) : std::string(t.name());
}

/// A message's line after `NAME:` (0 if none), and the rule text after the position.
struct Position {
  bool named = false;
  long line = 0;
  std::string rule;
};

/// Where `message` says it is, if it starts with one of `names` followed by ':'.
inline Position position_of(const std::string& message, const std::vector<std::string>& names) {
  Position p;
  for (const std::string& n : names) {
    if (!message.starts_with(n + ":")) continue;
    p.named = true;
    std::size_t i = n.size() + 1;
    std::size_t d = i;
    while (d < message.size() && message[d] >= '0' && message[d] <= '9') ++d;
    if (d > i && d < message.size() && message[d] == ':' && d - i < 10) {
      p.line = std::stol(message.substr(i, d - i));
      i = d + 1;
      // CampaignError: FILE:LINE:COL: ...
      std::size_t c = i;
      while (c < message.size() && message[c] >= '0' && message[c] <= '9') ++c;
      if (c > i && c < message.size() && message[c] == ':') i = c + 1;
    }
    while (i < message.size() && message[i] == ' ') ++i;
    p.rule = message.substr(i);
    if (p.line >= 1) return p;  // a longer name that also matches gets its chance otherwise
  }
  return p;
}

/// Checks one refusal by `type` with `message`; a finding unless it keeps the contract. A
/// refusal without a line is counted by the whole-file rule that allows it.
inline void check_refusal(const Expectation& e, const std::string& type, const std::string& message) {
  static const bool verbose = std::getenv("NAVMC_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "navmc-fuzz: refused (%s): %s\n", type.c_str(), message.c_str());
  if (e.any_name) return;
  const Position p = position_of(message, e.names);
  if (!p.named) finding(type + " names no input of the harness: \"" + message + "\"");
  if (e.has_lines && p.line < 1) {
    const WholeFileRule* allowed = nullptr;
    for (const WholeFileRule& w : e.whole_file) {
      // a CampaignError's rule follows its key path: "campaign: required key is missing"
      if (p.rule.starts_with(w.rule) || p.rule.find(": " + w.rule) != std::string::npos) allowed = &w;
      if (allowed) break;
    }
    if (!allowed) finding(type + " without a line that is not a listed whole-file error: \"" + message + "\"");
    ++statistics().refused_without_line[type + ": " + allowed->rule];
  }
}

/// Runs `body` (one reader on the input) and checks how it ended: nullopt if the reader
/// returned (the caller then judges the accepted result), else the type of the input error
/// it threw (checked, not counted).
template <class Body>
std::optional<std::string> refusal_type(const Expectation& e, Body&& body) {
  try {
    body();
    return std::nullopt;
  } catch (const Finding&) {
    throw;
  } catch (const engine::CampaignError& x) {
    check_refusal(e, "CampaignError", x.what());
    return "CampaignError";
  } catch (const DataFileError& x) {
    check_refusal(e, "DataFileError", x.what());
    return "DataFileError";
  } catch (const ConfigError& x) {
    check_refusal(e, "ConfigError", x.what());
    return "ConfigError";
  } catch (const io::Hdf5Error& x) {
    if (std::getenv("NAVMC_FUZZ_VERBOSE")) std::fprintf(stderr, "navmc-fuzz: refused (io::Hdf5Error): %s\n", x.what());
    if (!e.hdf5_errors) finding(std::string("io::Hdf5Error from a text reader: ") + x.what());
    // navmc exits 2 on a read error (the file is bad input), 1 on any other (main.cpp)
    if (!io::is_read_error(x)) finding(std::string("io::Hdf5Error that is no read error (exit 1): ") + x.what());
    if (!e.any_name && std::find(e.names.begin(), e.names.end(), x.file()) == e.names.end()) {
      finding(std::string("io::Hdf5Error names no input of the harness: ") + x.what());
    }
    return "io::Hdf5Error";
  } catch (const std::bad_alloc& x) {
    finding(std::string("std::bad_alloc: ") + x.what());
  } catch (const std::exception& x) {
    finding("uncaught " + demangled(typeid(x)) + ": " + x.what());
  } catch (...) {
    finding("an exception of no std::exception type");
  }
}

inline void count_refused(const std::string& type) {
  ++statistics().refused;
  ++statistics().refused_by_type[type];
}

/// refusal_type(), counted: true if the reader accepted the input.
template <class Body>
bool keeps_contract(const Expectation& e, Body&& body) {
  const std::optional<std::string> type = refusal_type(e, std::forward<Body>(body));
  if (type) count_refused(*type);
  return !type;
}

/// Runs `body` on an accepted input: any exception is a finding (`what` says where).
template <class Body>
void must_not_throw(const char* what, Body&& body) {
  try {
    body();
  } catch (const Finding&) {
    throw;
  } catch (const std::exception& x) {
    finding(std::string(what) + " threw " + demangled(typeid(x)) + ": " + x.what());
  } catch (...) {
    finding(std::string(what) + " threw an exception of no std::exception type");
  }
}

inline void count_accepted(const std::string& judgement) {
  ++statistics().accepted;
  ++statistics().accepted_by_judgement[judgement];
}

/// The digests of the seeds the reader accepts, that accepted inputs are judged against:
/// `digest_of(path)` reads and digests one seed; a seed it refuses has no digest.
template <class DigestOf>
void digest_seeds(const std::vector<std::string>& seeds, std::set<std::uint64_t>& digests, DigestOf&& digest_of) {
  for (const std::string& f : seeds) {
    try {
      digests.insert(digest_of(f));
    } catch (const std::exception&) {
      // a refused seed is a seed like any other
    }
  }
}

/// The table printed at the end (once).
inline void print_statistics() {
  Statistics& s = statistics();
  if (s.printed) return;
  s.printed = true;
  std::fprintf(stderr, "\nnavmc-fuzz %s: %llu inputs tried, %llu accepted, %llu refused\n", s.family.c_str(),
               static_cast<unsigned long long>(s.tried), static_cast<unsigned long long>(s.accepted),
               static_cast<unsigned long long>(s.refused));
  for (const auto& [k, n] : s.accepted_by_judgement) {
    std::fprintf(stderr, "  accepted %10llu  %s\n", static_cast<unsigned long long>(n), k.c_str());
  }
  for (const auto& [k, n] : s.refused_by_type) {
    std::fprintf(stderr, "  refused  %10llu  %s\n", static_cast<unsigned long long>(n), k.c_str());
  }
  for (const auto& [k, n] : s.refused_without_line) {
    std::fprintf(stderr, "  no line  %10llu  %s\n", static_cast<unsigned long long>(n), k.c_str());
  }
  for (const auto& [k, n] : s.notes) {
    std::fprintf(stderr, "  note     %10llu  %s\n", static_cast<unsigned long long>(n), k.c_str());
  }
  for (const auto& [k, n] : s.findings) {
    std::fprintf(stderr, "  FINDING  %10llu  %s\n                       first input: %s\n",
                 static_cast<unsigned long long>(n), k.c_str(), s.finding_inputs[k].c_str());
  }
  std::fflush(stderr);
}

/// LLVMFuzzerInitialize's first step: names the family and prints its statistics at exit.
inline void begin_family(const char* family) {
  statistics().family = family;
  std::atexit(print_statistics);
}

/// One input of the target, counted as tried (LLVMFuzzerTestOneInput's first line).
class TriedInput : public InputScope {
 public:
  TriedInput(const std::uint8_t* data, std::size_t size) : InputScope(data, size) { ++statistics().tried; }
};

/// Counts `note`; the first input that earns it is written (kind-<family>-<hash>), to look at.
inline void note_first(const std::string& note, const char* kind) {
  if (statistics().notes[note]++ == 0) write_current_input(kind);
}

/// A folder from the environment, or the build's default.
inline std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : std::string(fallback);
}

/// The regular files of a folder, sorted by name (an absent folder: none).
inline std::vector<std::string> files_in(const std::string& folder) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec)) out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The whole content of a file ("" if it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace navmc::fuzz
