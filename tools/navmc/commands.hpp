#pragma once
// Subcommand registration for tools/navmc. A command's options live in objects owned by
// its `run` closure; main() runs the one that was parsed.

#include <CLI/CLI.hpp>

#include <functional>
#include <vector>

namespace navmc::cli {

struct Command {
  CLI::App* app;             ///< the (sub)subcommand; run when app->parsed()
  std::function<int()> run;  ///< returns the exit code
};

void register_demo(CLI::App& app, std::vector<Command>& commands);
void register_imu(CLI::App& app, std::vector<Command>& commands);
void register_validate(CLI::App& app, std::vector<Command>& commands);
void register_run(CLI::App& app, std::vector<Command>& commands);
void register_gnss(CLI::App& app, std::vector<Command>& commands);
void register_aircraft(CLI::App& app, std::vector<Command>& commands);
void register_export(CLI::App& app, std::vector<Command>& commands);
void register_sensitivity(CLI::App& app, std::vector<Command>& commands);
void register_compare(CLI::App& app, std::vector<Command>& commands);

/// A double as JSON: shortest round-trip form, or null for NaN/inf.
std::string json_number(double v);
/// A string as a JSON string literal.
std::string json_string(const std::string& s);

}  // namespace navmc::cli
