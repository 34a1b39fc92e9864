// The standalone mutation driver: the fuzzing engine when there is none (the suite's seeded
// mutation tests, and a build without clang). It links with every fuzz target (their
// libFuzzer entry points renamed per family: fuzz_families.hpp) and runs the one --family
// names: every corpus file once, then `--iterations` mutants: input i is a corpus file picked
// by a generator seeded with (--seed, i), sometimes spliced with another, then mutated 1 to
// 4 times by the target's custom mutator (which falls back on LLVMFuzzerMutate, defined here
// with fuzz_mutators.hpp's byte and line mutations) or by LLVMFuzzerMutate alone (never when the
// target's navmc_fuzz_custom_mutator_only() says so: structure-aware results files). No
// coverage feedback: the same seed gives the same inputs on any machine.
//
//   fuzz_mutation --family F [--seed N] [--iterations N] [--first-iteration K] [--max-seconds S]
//                 [--timeout-s S] [--hang-s S] [--max-len BYTES] [--rss-limit-mb MB]
//                 [--artifacts DIR] [--stop-at-first] [--no-seeds] CORPUS_FILE_OR_FOLDER...
//   fuzz_mutation --family F --replay FILE...     run the given inputs only (a finding's file)
// with F one of campaign, set, rinex, sp3, results.
//
// A finding (fuzz_contract.hpp) is counted by its message and the first input of each is
// written to --artifacts (finding-<family>-<hash>); the run goes on and exits 1 at the end
// (--stop-at-first: abort at the first, as libFuzzer does). A crash or a sanitizer report
// writes the input (crash-<family>-<hash>) before the process dies. The end prints the
// target's statistics and the driver's: inputs, time, slowest input. --timeout-s S: an input
// that took longer is a finding (written as timeout-<family>-<hash>, counted, the run goes
// on); one still running after --hang-s (default max(10 S, 10 s)) is written too, the
// statistics so far are printed with the iteration to resume from (--first-iteration, with
// --no-seeds), and the process exits 3. --rss-limit-mb (default
// 4096; 0 = none; not under a sanitizer, whose own limits apply) caps the address space, so
// that an input which makes a reader allocate without bound ends in std::bad_alloc, a finding
// with its input, rather than in the machine's OOM killer.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "fuzz_contract.hpp"
#include "fuzz_families.hpp"
#include "fuzz_mutators.hpp"

extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace {

using navmc::fuzz::Rng;

/// The generator LLVMFuzzerMutate draws from, reseeded for every input.
Rng& mutate_rng() {
  static Rng r(0);
  return r;
}

/// The artifacts folder (with a trailing '/', or empty for the working folder).
std::string& artifact_prefix() {
  static std::string p;
  return p;
}

/// The watchdog of --hang-s: the start of the input being run (0: none) and its iteration.
struct Watch {
  std::atomic<std::int64_t> started_ns{0};
  std::atomic<std::int64_t> iteration{-1};  ///< -1: a corpus file
};
Watch& watch() {
  static Watch w;
  return w;
}
std::int64_t now_ns() {
  const auto since = std::chrono::steady_clock::now().time_since_epoch();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(since).count();
}

/// Writes the current input with write(2) only: called from a signal handler.
void write_input_unsafe(const char* kind) {
  const navmc::fuzz::CurrentInput& in = navmc::fuzz::current_input();
  if (in.written) return;  // a finding wrote it already
  char path[4096];
  const int n = std::snprintf(path, sizeof path, "%s%s-%s-%016llx", artifact_prefix().c_str(), kind,
                              navmc::fuzz::statistics().family.c_str(),
                              static_cast<unsigned long long>(navmc::fuzz::fnv1a(in.data, in.size)));
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof path) return;
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < in.size) {
    const ssize_t w = ::write(fd, in.data + done, in.size - done);
    if (w <= 0) break;
    done += static_cast<std::size_t>(w);
  }
  ::close(fd);
  const char msg1[] = "\nnavmc-fuzz: the input being run is written to ";
  [[maybe_unused]] ssize_t ignored = ::write(2, msg1, sizeof msg1 - 1);
  ignored = ::write(2, path, static_cast<std::size_t>(n));
  char tail[96];
  const int m = std::snprintf(tail, sizeof tail, " (iteration %lld; resume with --first-iteration %lld --no-seeds)\n",
                              static_cast<long long>(watch().iteration.load()),
                              static_cast<long long>(watch().iteration.load() + 1));
  if (m > 0) ignored = ::write(2, tail, static_cast<std::size_t>(m));
}

void on_death() { write_input_unsafe("crash"); }

void on_signal(int sig) {
  write_input_unsafe("crash");
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

/// A crash or a sanitizer's death writes the input first. Under a sanitizer its own report
/// comes first, and its handlers stay in place.
void install_crash_handlers() {
  if (__sanitizer_set_death_callback) {
    __sanitizer_set_death_callback(on_death);
  } else {
    // on a stack of its own: a stack overflow (endless recursion) is a crash to report too
    static std::vector<char> alt(1 << 16);
    stack_t ss{};
    ss.ss_sp = alt.data();
    ss.ss_size = alt.size();
    ::sigaltstack(&ss, nullptr);
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_ONSTACK;
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::sigaction(sig, &sa, nullptr);
  }
  ::signal(SIGABRT, on_signal);  // a finding has written its input already; a failed assert has not
}

/// A thread that ends the process when an input runs past `hang_s` (the input is written, the
/// statistics printed, best effort: the main thread is busy in the reader).
void start_watchdog(double hang_s) {
  std::thread([hang_s] {
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const std::int64_t t0 = watch().started_ns.load();
      if (t0 == 0 || static_cast<double>(now_ns() - t0) * 1e-9 < hang_s) continue;
      write_input_unsafe("hang");
      navmc::fuzz::print_statistics();
      std::fprintf(stderr, "navmc-fuzz: HANG: an input ran longer than %.0f s (iteration %lld); resume with "
                           "--first-iteration %lld --no-seeds\n",
                   hang_s, static_cast<long long>(watch().iteration.load()),
                   static_cast<long long>(watch().iteration.load() + 1));
      std::fflush(stderr);
      std::_Exit(3);
    }
  }).detach();
}

struct Options {
  std::uint64_t seed = 1;
  std::uint64_t iterations = 1000;
  double max_seconds = 0.0;  ///< 0: no limit
  double timeout_s = 0.0;    ///< 0: none (the suite relies on ctest's TIMEOUT)
  double hang_s = 0.0;       ///< 0: max(10 timeout_s, 10 s) with a timeout, else none
  std::uint64_t first_iteration = 0;
  bool no_seeds = false;
  std::size_t max_len = 0;   ///< 0: twice the largest corpus file + 64 KiB
  std::size_t rss_limit_mb = 4096;
  bool replay = false;
  bool stop_at_first = false;
  std::vector<std::string> corpus;
  std::string family;
};

[[noreturn]] void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s --family F [--seed N] [--iterations N] [--first-iteration K] [--max-seconds S] [--timeout-s S]\n"
               "          [--hang-s S] [--max-len BYTES] [--rss-limit-mb MB] [--artifacts DIR] [--stop-at-first]\n"
               "          [--no-seeds] CORPUS_FILE_OR_FOLDER...\n"
               "       %s --family F --replay FILE...\n"
               "F: %s\n",
               argv0, argv0, navmc::fuzz::family_names().c_str());
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(argv[0]);
      return argv[++i];
    };
    try {
      if (a == "--family") {
        o.family = value();
      } else if (a == "--seed") {
        o.seed = std::stoull(value());
      } else if (a == "--iterations") {
        o.iterations = std::stoull(value());
      } else if (a == "--max-seconds") {
        o.max_seconds = std::stod(value());
      } else if (a == "--timeout-s") {
        o.timeout_s = std::stod(value());
      } else if (a == "--hang-s") {
        o.hang_s = std::stod(value());
      } else if (a == "--first-iteration") {
        o.first_iteration = std::stoull(value());
      } else if (a == "--no-seeds") {
        o.no_seeds = true;
      } else if (a == "--rss-limit-mb") {
        o.rss_limit_mb = std::stoull(value());
      } else if (a == "--max-len") {
        o.max_len = std::stoull(value());
      } else if (a == "--artifacts") {
        artifact_prefix() = value() + "/";
      } else if (a == "--replay") {
        o.replay = true;
      } else if (a == "--stop-at-first") {
        o.stop_at_first = true;
      } else if (a.starts_with("--")) {
        usage(argv[0]);
      } else {
        o.corpus.push_back(a);
      }
    } catch (const std::exception&) {
      usage(argv[0]);
    }
  }
  if (o.corpus.empty() || !navmc::fuzz::find_target(o.family)) usage(argv[0]);
  return o;
}

struct Seed {
  std::string path, bytes;
};

std::vector<Seed> load_corpus(const std::vector<std::string>& items) {
  std::vector<Seed> out;
  for (const std::string& item : items) {
    std::error_code ec;
    const std::vector<std::string> files =
        std::filesystem::is_directory(item, ec) ? navmc::fuzz::files_in(item) : std::vector<std::string>{item};
    for (const std::string& f : files) {
      if (!std::filesystem::is_regular_file(f, ec)) {
        std::fprintf(stderr, "navmc-fuzz: no corpus file %s\n", f.c_str());
        std::exit(2);
      }
      out.push_back({f, navmc::fuzz::read_file(f)});
    }
  }
  return out;
}

}  // namespace

/// libFuzzer's byte mutator, for a target's custom mutator: one to three byte or line
/// mutations from fuzz_mutators.hpp.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size) {
  Rng& r = mutate_rng();
  std::string s(reinterpret_cast<const char*>(data), size);
  for (std::size_t k = r.between(1, 3); k > 0; --k) {
    switch (r.below(4)) {
      case 0: navmc::fuzz::mutate_lines(s, r, max_size); break;
      case 1: navmc::fuzz::replace_number(s, r, max_size, r.one_in(2)); break;
      default: navmc::fuzz::mutate_bytes(s, r, max_size, {}); break;
    }
  }
  if (s.size() > max_size) s.resize(max_size);
  std::memcpy(data, s.data(), s.size());
  return s.size();
}

int main(int argc, char** argv) {
  const Options o = parse_options(argc, argv);
  const navmc::fuzz::Target& target = *navmc::fuzz::find_target(o.family);
  if (artifact_prefix().empty()) {
    const char* env = std::getenv("NAVMC_FUZZ_ARTIFACTS");
    if (env && *env) artifact_prefix() = std::string(env) + "/";
  } else {
    ::setenv("NAVMC_FUZZ_ARTIFACTS", artifact_prefix().substr(0, artifact_prefix().size() - 1).c_str(), 1);
    std::error_code ec;
    std::filesystem::create_directories(artifact_prefix(), ec);
  }
  // The targets judge accepted inputs against the seeds (fuzz_text_target.hpp).
  if (!o.replay && !std::getenv("NAVMC_FUZZ_SEEDS")) {
    std::string seeds;
    for (const std::string& c : o.corpus) seeds += (seeds.empty() ? "" : ":") + c;
    ::setenv("NAVMC_FUZZ_SEEDS", seeds.c_str(), 1);
  }
  const std::vector<Seed> corpus = load_corpus(o.corpus);
  if (corpus.empty()) {
    std::fprintf(stderr, "navmc-fuzz: the corpus is empty\n");
    return 2;
  }
  std::size_t largest = 0;
  for (const Seed& s : corpus) largest = std::max(largest, s.bytes.size());
  const std::size_t max_len = o.max_len ? o.max_len : 2 * largest + 65536;

  navmc::fuzz::keep_going() = !o.stop_at_first;
  if (o.rss_limit_mb > 0 && !__sanitizer_set_death_callback) {
    const rlim_t bytes = static_cast<rlim_t>(o.rss_limit_mb) << 20;
    const rlimit limit{bytes, bytes};
    if (::setrlimit(RLIMIT_AS, &limit) != 0) std::fprintf(stderr, "navmc-fuzz: cannot limit the address space\n");
  }
  if (target.initialize) target.initialize(&argc, &argv);
  install_crash_handlers();
  const double hang_s = o.hang_s > 0.0 ? o.hang_s : (o.timeout_s > 0.0 ? std::max(10.0 * o.timeout_s, 10.0) : 0.0);
  if (hang_s > 0.0) start_watchdog(hang_s);

  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  double slowest_s = 0.0;
  std::string slowest;
  std::uint64_t run = 0;
  std::vector<std::uint8_t> buf(max_len);
  std::uint64_t timeouts = 0;
  const auto run_one = [&](const std::uint8_t* data, std::size_t size, const std::string& what,
                           std::int64_t iteration) {
    watch().iteration = iteration;
    watch().started_ns = now_ns();
    const Clock::time_point t0 = Clock::now();
    // The input is copied to a buffer of its own size, so that ASan sees a read past its end.
    std::vector<std::uint8_t> exact(data, data + size);
    if (const char* keep = std::getenv("NAVMC_FUZZ_KEEP_INPUTS")) {  // every input, to look at
      std::ofstream(std::string(keep) + "/input-" + std::to_string(run), std::ios::binary)
          .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
      target.test_one_input(exact.data(), exact.size());
    } catch (const navmc::fuzz::Finding&) {
      // counted; the next input
    }
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    watch().started_ns = 0;
    if (o.timeout_s > 0.0 && dt > o.timeout_s) {
      // a finding: the input is written again (it is no longer current) and counted
      const navmc::fuzz::InputScope scope(data, size);
      ++timeouts;
      try {
        navmc::fuzz::finding("an input ran longer than --timeout-s (" + std::to_string(dt) + " s)");
      } catch (const navmc::fuzz::Finding&) {
        // counted; the next input
      }
    }
    if (dt > slowest_s) {
      slowest_s = dt;
      slowest = what;
    }
    ++run;
  };

  if (!o.no_seeds) {
    for (const Seed& s : corpus) {
      run_one(reinterpret_cast<const std::uint8_t*>(s.bytes.data()), s.bytes.size(), s.path, -1);
    }
  }
  std::uint64_t mutants = 0;
  bool out_of_time = false;
  if (!o.replay) {
    for (std::uint64_t i = o.first_iteration; i < o.iterations; ++i) {
      if (o.max_seconds > 0.0 && std::chrono::duration<double>(Clock::now() - start).count() > o.max_seconds) {
        out_of_time = true;
        break;
      }
      watch().iteration = static_cast<std::int64_t>(i);  // a crash in a mutator names it too
      Rng r(navmc::fuzz::input_seed(o.seed, i));
      mutate_rng() = Rng(r.next());
      const Seed& base = corpus[r.below(corpus.size())];
      std::string s = base.bytes;
      const bool custom_only = target.custom_mutator_only && target.custom_mutator_only() != 0;
      if (!custom_only && corpus.size() > 1 && r.one_in(8)) {
        s = navmc::fuzz::splice_lines(s, r.pick(corpus).bytes, r, max_len);
      }
      if (s.size() > max_len) s.resize(max_len);
      std::size_t size = s.size();
      std::memcpy(buf.data(), s.data(), size);
      for (std::size_t k = r.between(1, 4); k > 0; --k) {
        const auto seed32 = static_cast<unsigned int>(r.next());
        const bool custom = target.custom_mutator && (custom_only || !r.one_in(5));
        size = custom ? target.custom_mutator(buf.data(), size, max_len, seed32)
                      : LLVMFuzzerMutate(buf.data(), size, max_len);
      }
      run_one(buf.data(), size, "mutant " + std::to_string(i) + " of " + base.path, static_cast<std::int64_t>(i));
      ++mutants;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  navmc::fuzz::print_statistics();
  std::fprintf(stderr,
               "navmc-fuzz driver: %zu corpus files + %llu mutants (seed %llu) in %.1f s, %.0f inputs/s%s; slowest "
               "%.3f s (%s); %llu over --timeout-s; %s\n",
               o.no_seeds ? std::size_t{0} : corpus.size(), static_cast<unsigned long long>(mutants),
               static_cast<unsigned long long>(o.seed), wall,
               static_cast<double>(run) / std::max(wall, 1e-9), out_of_time ? " (stopped at --max-seconds)" : "",
               slowest_s, slowest.c_str(), static_cast<unsigned long long>(timeouts),
               navmc::fuzz::statistics().findings.empty() ? "no finding" : "FINDINGS (above)");
  return navmc::fuzz::statistics().findings.empty() ? 0 : 1;
}
