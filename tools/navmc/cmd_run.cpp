// navmc run | rerun | summarize: campaigns into results files, one run again, the first tables.

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "engine/campaign.hpp"
#include "engine/io/durable.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/pipeline.hpp"
#include "engine/results.hpp"
#include "engine/runner.hpp"
#include "engine/summary.hpp"
#include "navmc/version.hpp"
#include "mpi_runner.hpp"
#include "outputs.hpp"
#include "results_input.hpp"
#include "summary_format.hpp"

namespace navmc::cli {
namespace {

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
  std::signal(sig, SIG_DFL);  // a second signal ends the program at once
}

engine::WriterInfo writer_info() { return {kVersion, kBuildId}; }

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  char buf[32];
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
  } else if (t >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", t);
  }
  return buf;
}

/// Progress on stderr: a bar redrawn in place on a terminal, a line every 10 s otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1) {}
  void operator()(const engine::Progress& p) {
    if (quiet_) return;
    const double since = p.elapsed_s - last_;
    const bool last = p.done == p.total;
    if (!last && since < (tty_ ? 0.1 : 10.0)) return;
    last_ = p.elapsed_s;
    const double rate = p.elapsed_s > 0 ? static_cast<double>(p.executed) / p.elapsed_s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(p.total - p.done) / rate : -1.0;
    char line[200];
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(kWidth * static_cast<double>(p.done) / static_cast<double>(p.total));
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(kWidth, '.');
      std::snprintf(line, sizeof line, "\r[%s] %llu/%llu  %.1f runs/s  ETA %s  (diverged %llu, failed %llu) ",
                    bar.c_str(), static_cast<unsigned long long>(p.done), static_cast<unsigned long long>(p.total),
                    rate, duration_text(eta).c_str(), static_cast<unsigned long long>(p.counts.diverged),
                    static_cast<unsigned long long>(p.counts.failed));
      std::fputs(line, stderr);
      if (last) std::fputc('\n', stderr);
    } else {
      std::snprintf(line, sizeof line, "navmc: %llu/%llu runs, %.1f runs/s, ETA %s, diverged %llu, failed %llu\n",
                    static_cast<unsigned long long>(p.done), static_cast<unsigned long long>(p.total), rate,
                    duration_text(eta).c_str(), static_cast<unsigned long long>(p.counts.diverged),
                    static_cast<unsigned long long>(p.counts.failed));
      std::fputs(line, stderr);
    }
    std::fflush(stderr);
  }

 private:
  bool quiet_;
  bool tty_;
  double last_ = -1e9;
};

// ---- run ----------------------------------------------------------------------------------------

struct RunArgs {
  std::string campaign, output;
  int threads = 0;
  std::int64_t runs = 0, seed = -1;
  std::uint64_t checkpoint_runs = 512;
  double checkpoint_s = 2.0;
  std::vector<std::string> sets;
  std::string shard, runs_only;
  bool resume = false, overwrite = false, quiet = false, no_summary = false, mpi = false;
};

/// `s` as one POSIX shell word: unchanged if it holds only characters no shell treats
/// specially, else in single quotes (a ' inside as '\'').
std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                       "0123456789_-+=.,/:@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The command that completes an interrupted run: the same campaign, output and overrides
/// (every --set, --runs and --seed, which --resume checks against the file), with --resume.
std::string resume_command(const RunArgs& a, const std::filesystem::path& out) {
  std::string cmd = "navmc run " + shell_word(a.campaign) + " -o " + shell_word(out.string());
  if (a.runs > 0) cmd += " --runs " + std::to_string(a.runs);
  if (a.seed >= 0) cmd += " --seed " + std::to_string(a.seed);
  for (const std::string& set : a.sets) cmd += " --set " + shell_word(set);
  if (!a.shard.empty()) cmd += " --shard " + shell_word(a.shard);
  if (!a.runs_only.empty()) cmd += " --runs-only " + shell_word(a.runs_only);
  if (a.mpi) cmd = "mpirun -n RANKS " + cmd + " --mpi";
  return cmd + " --resume";
}

/// --shard I/N: shard I (0 ≤ I < N) of N.
engine::RunSet shard_selection(const std::string& text, std::uint64_t runs) {
  const std::size_t slash = text.find('/');
  std::uint64_t i = 0, n = 0;
  const auto parse = [&](std::string_view v, std::uint64_t& out) {
    const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
    return !v.empty() && ec == std::errc() && p == v.data() + v.size();
  };
  if (slash == std::string::npos || !parse(std::string_view(text).substr(0, slash), i) ||
      !parse(std::string_view(text).substr(slash + 1), n) || n == 0 || i >= n) {
    throw ConfigError("--shard", text, "must be I/N with 0 <= I < N (e.g. --shard 0/4 ... --shard 3/4)");
  }
  if (n > runs) throw ConfigError("--shard", text, "more shards than the campaign's " + std::to_string(runs) + " runs");
  if (n > (std::uint64_t{1} << 32)) throw ConfigError("--shard", text, "at most 2^32 shards");
  return engine::RunSet::shard(i, n, runs);
}

int do_run(const RunArgs& a) {
  std::vector<std::string> overrides = a.sets;
  if (a.runs > 0) overrides.push_back("campaign.runs=" + std::to_string(a.runs));
  if (a.seed >= 0) overrides.push_back("campaign.seed=" + std::to_string(a.seed));
  const engine::Campaign c = engine::load_campaign(a.campaign, overrides);
  std::filesystem::path out = a.output.empty() ? std::filesystem::path("results") / (c.name + ".h5")
                                               : std::filesystem::path(a.output);
  refuse_output_over_input(out, "-o", {a.campaign});
  {
    const int threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (const std::string why = engine::memory_violation(c, threads); !why.empty()) {
      throw ConfigError("-j", std::to_string(threads), why);
    }
  }
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  engine::RunSet selection;
  std::string selection_text = "all";
  if (!a.shard.empty() && !a.runs_only.empty()) throw ConfigError("--shard", a.shard, "choose --shard or --runs-only");
  if (!a.shard.empty()) {
    selection = shard_selection(a.shard, c.runs);
    selection_text = "shard " + a.shard + " (runs " + selection.text() + ")";
  }
  if (!a.runs_only.empty()) {
    selection = engine::RunSet::parse(a.runs_only, "--runs-only", c.runs);
    selection_text = "runs " + selection.text();
  }
  engine::RunnerOptions opt;
  opt.output = out;
  opt.threads = a.threads;
  opt.resume = a.resume;
  opt.overwrite = a.overwrite;
  opt.selection = selection;
  opt.selection_text = selection_text;
  opt.info = writer_info();
  opt.stop = &g_stop;
  opt.checkpoint_runs = a.checkpoint_runs;
  opt.checkpoint_interval_s = a.checkpoint_s;
  ProgressPrinter progress(a.quiet);
  opt.on_progress = [&](const engine::Progress& p) { progress(p); };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  int ranks = 1;
  engine::CampaignOutcome r;
  if (a.mpi) {
    const MpiOutcome m = run_campaign_mpi(c, opt);
    if (!m.coordinator) return 0;  // rank 0 reports for the job
    r = m.outcome;
    ranks = m.ranks;
  } else {
    r = engine::run_campaign(c, opt);
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  for (const std::string& note : r.notes) std::fprintf(stderr, "navmc: %s\n", note.c_str());
  if (!a.quiet) {
    const int cores = r.threads * ranks;
    std::fprintf(stderr,
                 "navmc: %s: %llu runs executed on %s%d threads in %.2f s (%.3f ms per run per thread; truth %.3f s, "
                 "writer %.3f s = %.2f %% of wall time)\n",
                 out.string().c_str(), static_cast<unsigned long long>(r.executed),
                 ranks > 1 ? (std::to_string(ranks) + " ranks × ").c_str() : "", r.threads, r.wall_s,
                 r.executed ? 1e3 * r.wall_s * cores / static_cast<double>(r.executed) : 0.0, r.truth_s, r.writer_s,
                 r.wall_s > 0 ? 100.0 * r.writer_s / r.wall_s : 0.0);
  }
  if (r.interrupted) {
    std::fprintf(stderr, "navmc: interrupted after %llu of %llu runs; complete it with: %s\n",
                 static_cast<unsigned long long>(r.runs_in_file), static_cast<unsigned long long>(r.runs_total),
                 resume_command(a, out).c_str());
    return 128 + (g_signal ? static_cast<int>(g_signal) : SIGINT);
  }
  if (r.assembled.status == "partial" && !a.quiet) {
    std::fprintf(stderr, "navmc: %s holds its %llu runs (%s); combine the parts with: navmc merge OUT.h5 PART.h5...\n",
                 out.string().c_str(), static_cast<unsigned long long>(r.runs_total), selection_text.c_str());
  }
  if (!a.no_summary) std::cout << summary_text(engine::summarize_results(out));
  return 0;
}

// ---- rerun --------------------------------------------------------------------------------------

/// Compares row `ra` of every /runs dataset of `a` with row `rb` of `b`, bit for bit; returns
/// the paths that differ.
std::vector<std::string> differing_rows(const io::File& a, std::size_t ra, const io::File& b, std::size_t rb,
                                        std::size_t& compared) {
  const std::vector<std::string> paths = io::dataset_paths(a, "/runs");
  compared = paths.size();
  std::vector<std::string> diff;
  for (const std::string& p : paths) {
    if (!io::exists(b, p) || !io::rows_identical(io::Dataset::open(a, p), ra, io::Dataset::open(b, p), rb, 1)) {
      diff.push_back(p);
    }
  }
  return diff;
}

int do_rerun(const std::string& results, std::uint64_t run, std::string output, bool overwrite, bool quiet) {
  const engine::Campaign c = [&] {
    const io::File f = open_results_file(results);
    return engine::campaign_of_results(f);
  }();
  if (run >= c.runs) throw ConfigError("--run", std::to_string(run), "must be below the campaign's runs (" + std::to_string(c.runs) + ")");
  std::filesystem::path in(results);
  std::filesystem::path out = output.empty()
                                  ? in.parent_path() / (in.stem().string() + "_run" + std::to_string(run) + ".h5")
                                  : std::filesystem::path(output);
  refuse_output_over_input(out, "-o", {in});
  // The row of the original file that holds this run (rows are in run order, not always all
  // runs), read before any work so that a file the comparison cannot read fails first.
  const io::File a = open_results_file(results);
  const std::vector<std::uint64_t> index = io::read_dataset<std::uint64_t>(a, "runs/index").data;
  const auto at = std::lower_bound(index.begin(), index.begin() + static_cast<std::ptrdiff_t>(committed_runs(a)), run);
  const bool held = at != index.begin() + static_cast<std::ptrdiff_t>(committed_runs(a)) && *at == run;
  // Written under a temporary name and renamed once whole: a rerun that fails leaves no file.
  PendingOutput pending(out, "-o", overwrite);
  const engine::DispersionSampler sampler = engine::make_sampler(c);
  engine::RunOptions ro;
  ro.full_rate = true;
  const engine::RunResult r = engine::run_one(c, sampler, run, engine::make_shared_truth(c), ro);
  {
    // The series follow this run's own aiding periods (a dispersed EGI rate changes them).
    const engine::RunSetup setup = engine::apply_sample(c, sampler.sample(run));
    auto w = engine::ResultsWriter::create(pending.path(), c, writer_info(), true,
                                           engine::ResultsWriter::Series::full_rate, &setup);
    w->add(r);
    w->finish();
  }
  pending.commit();
  const io::File b = io::File::open_read_only(out);
  if (!quiet) {
    std::printf("run %llu: %s%s%s, full-rate series in %s\n", static_cast<unsigned long long>(run), engine::to_string(r.status),
                r.reason.empty() ? "" : ": ", r.reason.c_str(), out.string().c_str());
  }
  if (!held) {
    std::printf("run %llu is not in %s yet: nothing to compare\n", static_cast<unsigned long long>(run), results.c_str());
    return 0;
  }
  std::size_t compared = 0;
  const auto diff = differing_rows(a, static_cast<std::size_t>(at - index.begin()), b, 0, compared);
  if (diff.empty()) {
    std::printf("bit-identical: all %zu /runs fields of run %llu equal those in %s\n", compared,
                static_cast<unsigned long long>(run), results.c_str());
    return 0;
  }
  std::printf("NOT identical: %zu of %zu /runs fields of run %llu differ from %s:\n", diff.size(), compared,
              static_cast<unsigned long long>(run), results.c_str());
  for (const auto& p : diff) std::printf("  %s\n", p.c_str());
  return 1;
}

// ---- merge, status ------------------------------------------------------------------------------

int do_merge(const std::string& output, const std::vector<std::string>& inputs, bool overwrite, bool quiet) {
  const std::filesystem::path out(output);
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !overwrite) {
    throw ConfigError("OUT", output, "exists: pass --overwrite to replace it");
  }
  std::vector<std::filesystem::path> sources;
  for (const std::string& in : inputs) {
    for (const auto& p : engine::find_results_sources(in).files) {
      if (std::filesystem::exists(out, ec) && std::filesystem::equivalent(p, out, ec)) {
        throw ConfigError("OUT", output, "is one of the inputs: merge into a new file");
      }
      sources.push_back(p);
    }
  }
  if (sources.empty()) throw ConfigError("SOURCES", inputs.empty() ? "" : inputs.front(), "hold no committed runs");
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  const engine::AssembledResults r = engine::assemble_results(sources, out, writer_info(), true);
  if (!quiet) {
    std::fprintf(stderr, "navmc: merged %zu sources into %s: %llu runs, %s\n", sources.size(), output.c_str(),
                 static_cast<unsigned long long>(r.runs), r.status.c_str());
  }
  return 0;
}

int do_status(const std::vector<std::string>& inputs) {
  std::vector<std::filesystem::path> sources;
  std::vector<std::string> writing;
  for (const std::string& in : inputs) {
    const engine::ResultsSources s = engine::find_results_sources(in);
    sources.insert(sources.end(), s.files.begin(), s.files.end());
    std::printf("%s\n", s.description.c_str());
    std::error_code ec;
    const std::filesystem::path folder =
        std::filesystem::is_directory(in, ec) ? std::filesystem::path(in) : engine::segments_folder(in);
    if (std::string holder; io::folder_locked(folder, &holder)) {
      writing.push_back(folder.string() + ": being written by " + holder);
    }
  }
  const engine::ResultsInventory inv = engine::inventory(sources);
  const std::uint64_t R = inv.runs_requested;
  const engine::RunSet missing = engine::RunSet::range(0, R).minus(inv.present);
  std::printf("campaign runs  %llu\n", static_cast<unsigned long long>(R));
  std::printf("present        %llu\n", static_cast<unsigned long long>(inv.present.size()));
  std::printf("missing        %llu: %s\n", static_cast<unsigned long long>(missing.size()), missing.text().c_str());
  std::printf("failed         %llu: %s\n", static_cast<unsigned long long>(inv.failed.size()), inv.failed.text().c_str());
  std::printf("diverged       %llu: %s\n", static_cast<unsigned long long>(inv.diverged.size()),
              inv.diverged.text().c_str());
  if (!inv.duplicated.empty()) {
    std::printf("duplicated     %llu: %s\n", static_cast<unsigned long long>(inv.duplicated.size()),
                inv.duplicated.text().c_str());
  }
  for (const std::string& w : writing) std::printf("%s\n", w.c_str());
  for (const std::string& p : inv.problems) std::printf("problem: %s\n", p.c_str());
  // A source that cannot be read is bad input: exit 2, said on stderr too.
  for (const std::string& p : inv.problems) std::fprintf(stderr, "navmc: error: %s\n", p.c_str());
  if (!missing.empty() && R > 0 && writing.empty()) {
    std::printf("run the missing ones with: navmc run CAMPAIGN --runs-only %s -o PART.h5 (then navmc merge)\n",
                missing.text(std::numeric_limits<std::size_t>::max()).c_str());
  }
  return inv.problems.empty() ? 0 : 2;
}

}  // namespace

void register_run(CLI::App& app, std::vector<Command>& commands) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run", "Run a campaign file into an HDF5 results file");
  run->add_option("campaign", args->campaign, "Campaign file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("-o,--output", args->output, "Results file (default results/<campaign name>.h5)");
  run->add_option("-j,--threads", args->threads, "Threads (default: every core)")->check(CLI::Range(1, 4096));
  run->add_option("--runs", args->runs, "Number of runs (overrides campaign.runs)")->check(CLI::Range(1LL, 1LL << 40));
  run->add_option("--seed", args->seed, "Campaign seed (overrides campaign.seed)")->check(CLI::NonNegativeNumber);
  run->add_option("--set", args->sets, "Override a campaign key: --set key.path=value (repeatable)");
  run->add_option("--checkpoint-runs", args->checkpoint_runs,
                  "Checkpoint (append, save statistics, flush) at least every N runs (default 512)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 40));
  run->add_option("--checkpoint-seconds", args->checkpoint_s, "...and at least every S seconds (default 2)")
      ->check(CLI::Range(0.0, 86400.0));
  run->add_option("--shard", args->shard,
                  "Run shard I of N (0 <= I < N): the block of runs [I*R/N, (I+1)*R/N) into its own results; "
                  "combine the N files with navmc merge");
  run->add_option("--runs-only", args->runs_only, "Run only these runs, e.g. 0-99,250 (navmc status lists the missing ones)");
  run->add_flag("--mpi", args->mpi,
                "Run across the ranks of an MPI job (mpirun -n R navmc run ... --mpi): rank 0 hands out blocks of "
                "runs and assembles the file");
  run->add_flag("--resume", args->resume, "Complete an interrupted or killed campaign from its committed segments");
  run->add_flag("--overwrite", args->overwrite, "Replace an existing results file");
  run->add_flag("-q,--quiet", args->quiet, "No progress and no summary");
  run->add_flag("--no-summary", args->no_summary, "Do not print the summary tables");
  commands.push_back({run, [args] {
                        RunArgs a = *args;
                        if (a.quiet) a.no_summary = true;
                        if (a.resume && a.overwrite) throw ConfigError("--resume", "--overwrite", "choose one");
                        return do_run(a);
                      }});

  struct RerunArgs {
    std::string results, output;
    std::uint64_t run = 0;
    bool overwrite = false, quiet = false;
  };
  auto rr = std::make_shared<RerunArgs>();
  CLI::App* rerun = app.add_subcommand("rerun", "Reproduce one run of a results file with full-rate time series");
  rerun->add_option("results", rr->results, "Results file")->required()->check(CLI::ExistingFile);
  rerun->add_option("--run", rr->run, "Run index")->required();
  rerun->add_option("-o,--output", rr->output, "Output file (default <results>_run<K>.h5)");
  rerun->add_flag("--overwrite", rr->overwrite, "Replace an existing output file");
  rerun->add_flag("-q,--quiet", rr->quiet, "Print only the comparison");
  commands.push_back({rerun, [rr] { return do_rerun(rr->results, rr->run, rr->output, rr->overwrite, rr->quiet); }});

  struct SumArgs {
    std::string results, by;
    bool json = false;
  };
  auto sa = std::make_shared<SumArgs>();
  CLI::App* sum = app.add_subcommand("summarize", "Print the first tables of a results file");
  sum->add_option("results", sa->results, "Results file, or the segments folder of a running or killed campaign")
      ->required();
  sum->add_flag("--json", sa->json, "Machine-readable output");
  sum->add_option("--by", sa->by,
                  "Full tables per group: a grouping of the file (analysis.group_by, \"cell\"), or any dispersed "
                  "target grouped after the fact (target[i] for a vector's component)");
  commands.push_back({sum, [sa] {
                        // not HDF5, not ours: an input error (exit 2); a folder of segments is read as one
                        std::error_code ec;
                        if (std::filesystem::is_regular_file(sa->results, ec)) check_results_file(sa->results);
                        const engine::ResultsSummary s = engine::summarize_results(sa->results, sa->by);
                        std::cout << (sa->json ? summary_json(s) : summary_text(s, !sa->by.empty()));
                        return 0;
                      }});

  struct MergeArgs {
    std::string output;
    std::vector<std::string> inputs;
    bool overwrite = false, quiet = false;
  };
  auto ma = std::make_shared<MergeArgs>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Combine the results of shards (files or segments folders) into the file one machine would write");
  merge->add_option("output", ma->output, "Merged results file")->required();
  merge->add_option("sources", ma->inputs, "Shard results files or segments folders")->required();
  merge->add_flag("--overwrite", ma->overwrite, "Replace an existing output file");
  merge->add_flag("-q,--quiet", ma->quiet, "Print nothing");
  commands.push_back({merge, [ma] { return do_merge(ma->output, ma->inputs, ma->overwrite, ma->quiet); }});

  auto st = std::make_shared<std::vector<std::string>>();
  CLI::App* status = app.add_subcommand("status", "List the runs results hold, and the missing, failed and diverged ones");
  status->add_option("results", *st, "Results files or segments folders (of one campaign)")->required();
  commands.push_back({status, [st] { return do_status(*st); }});
}

}  // namespace navmc::cli
