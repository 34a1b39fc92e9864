// navmc — the command-line program. Each subcommand lives in a cmd_*.cpp file that
// registers itself here; the library layers never print or exit, this program decides:
// exit codes 0 success, 2 bad input (usage or configuration), 1 any other failure.

#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "engine/io/hdf5.hpp"
#include "engine/io/probe.hpp"
#include "engine/toml_reader.hpp"
#include "navmc/version.hpp"

namespace {

/// Every HDF5 file a command opens is read in a child process first (engine/io/probe.hpp):
/// a damaged file that would crash the library or hang it is refused instead. The stall limit
/// is NAVMC_HDF5_PROBE_STALL_S (seconds, default 10); "off" reads files without the probe.
void configure_read_probe() {
  navmc::io::ReadProbe p{true, 10.0};
  if (const char* env = std::getenv("NAVMC_HDF5_PROBE_STALL_S"); env && *env) {
    const std::string v = env;
    if (v == "off") {
      p.enabled = false;
    } else {
      char* end = nullptr;
      const double s = std::strtod(env, &end);
      if (end == env || *end != '\0' || !std::isfinite(s) || s <= 0.0 || s > 86400.0) {
        throw navmc::ConfigError("NAVMC_HDF5_PROBE_STALL_S", "'" + v + "'",
                                 "expected seconds in (0, 86400], or off (no probe of HDF5 files)");
      }
      p.stall_s = s;
    }
  }
  navmc::io::set_read_probe(p);
}

/// The (sub)command that left `extra` unparsed: the deepest parsed one holding extras.
const CLI::App* app_with_extras(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands()) {
    if (const CLI::App* found = app_with_extras(*sub)) return found;
  }
  return app.remaining_size() > 0 ? &app : nullptr;
}

/// For an unexpected argument, the message with a suggestion: a mistyped subcommand
/// (`navmc summarise` → summarize) or option (`--overwrit` → --overwrite) of the command that
/// received it. "" when nothing known is close (CLI11's own message is printed then).
std::string extras_hint(const CLI::App& app) {
  const CLI::App* at = app_with_extras(app);
  if (!at) return "";
  std::string who;  // "gnss sky: "
  for (const CLI::App* a = at; a->get_parent(); a = a->get_parent()) who = a->get_name() + (who.empty() ? ": " : " ") + who;
  for (const std::string& extra : at->remaining()) {
    const std::string word = extra.substr(0, extra.find('='));  // --opt=value
    std::vector<std::string> known;
    if (word.starts_with("-")) {
      for (const CLI::Option* o : at->get_options()) {
        for (const std::string& n : o->get_lnames()) known.push_back("--" + n);
        for (const std::string& n : o->get_snames()) known.push_back("-" + n);
      }
    } else {
      for (const CLI::App* sub : at->get_subcommands([](const CLI::App*) { return true; })) {
        known.push_back(sub->get_name());
      }
    }
    const std::string hint = navmc::engine::did_you_mean(word, known);
    if (hint.empty()) continue;
    const char* what = word.starts_with("-") ? "unknown option " : "unknown command ";
    return who + what + word + " (" + hint + ")";
  }
  return "";
}

/// Every numeric option of every command gets the checks CLI11's conversions skip: a FLOAT
/// must be finite (CLI11 takes "nan" and "inf", and a range check lets NaN through), an
/// unsigned one must not be negative ("-1" would wrap to 2^64 - 1).
void guard_numeric_options(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type.starts_with("FLOAT")) {
      o->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            return end != v.c_str() && std::isfinite(x) ? std::string() : "must be a finite number (got " + v + ")";
          },
          "", "finite"));
    } else if (type.starts_with("UINT")) {
      o->check(CLI::Validator(
          [](std::string& v) {
            const std::size_t first = v.find_first_not_of(" \t");
            return first != std::string::npos && v[first] == '-' ? "must not be negative (got " + v + ")" : std::string();
          },
          "", "unsigned"));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) guard_numeric_options(*sub);
}

}  // namespace

namespace {

int run_navmc(int argc, char** argv) {
  CLI::App app{"navmc — Monte Carlo campaign engine for integrated GPS/INS navigation"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", std::string("navmc ") + navmc::kVersion + " (build " + navmc::kBuildId + ")");

  std::vector<navmc::cli::Command> commands;
  navmc::cli::register_demo(app, commands);
  navmc::cli::register_imu(app, commands);
  navmc::cli::register_validate(app, commands);
  navmc::cli::register_run(app, commands);
  navmc::cli::register_gnss(app, commands);
  navmc::cli::register_aircraft(app, commands);
  navmc::cli::register_export(app, commands);
  navmc::cli::register_sensitivity(app, commands);
  navmc::cli::register_compare(app, commands);
  guard_numeric_options(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unexpected word, or a missing subcommand after one (`navmc gnss skyy`): suggest.
    const bool unexpected = dynamic_cast<const CLI::ExtrasError*>(&e) || dynamic_cast<const CLI::RequiredError*>(&e);
    if (const std::string hint = unexpected ? extras_hint(app) : ""; !hint.empty()) {
      std::cerr << "navmc: error: " << hint << "\nRun with --help for more information.\n";
      return 2;
    }
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    configure_read_probe();
    for (const navmc::cli::Command& c : commands) {
      if (c.app->parsed()) return c.run();
    }
    std::cout << app.help();
    return 0;
  } catch (const navmc::engine::CampaignError& e) {
    std::cerr << "navmc: error: " << e.what() << '\n';
    return 2;
  } catch (const navmc::ConfigError& e) {
    std::cerr << "navmc: error: " << e.what() << '\n';
    return 2;
  } catch (const navmc::DataFileError& e) {
    std::cerr << "navmc: error: " << e.what() << '\n';
    return 2;
  } catch (const navmc::io::Hdf5Error& e) {
    // A file the command was given that HDF5 cannot read is bad input; a failed write is not.
    std::cerr << "navmc: error: " << e.what() << '\n';
    return navmc::io::is_read_error(e) ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "navmc: error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  navmc::io::take_over_library_shutdown();
  // A file-size limit (ulimit -f) fails the write with EFBIG, reported with the file's name,
  // instead of ending the process on the signal with nothing said.
  std::signal(SIGXFSZ, SIG_IGN);
  const int rc = run_navmc(argc, argv);
  navmc::io::shut_down_library();
  return rc;
}
