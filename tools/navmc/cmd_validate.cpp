// navmc validate FILE [--set key.path=value]... [--samples N]: reads a campaign file, prints
// it resolved (SI values with units, every default shown) and the first N sampled runs, then
// "campaign OK". A mistake in the file is a CampaignError, which main() prints as
// FILE:LINE:COL: KEY_PATH: RULE and turns into exit code 2.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "engine/campaign.hpp"

namespace navmc::cli {
namespace {

struct ValidateOptions {
  std::string file;
  std::vector<std::string> sets;
  std::uint64_t samples = 5;
};

/// Shortest round-trip text of a double.
std::string short_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// One sampled value as `target = value [unit]`, `target = "label"` or `target = ISO time`.
std::string sampled_text(const engine::SampledValue& v) {
  const engine::TargetInfo* info = engine::find_target(v.target);
  std::string out = v.target + " = ";
  if (info && info->kind == engine::TargetKind::time) return out + engine::format_epoch_utc(v.time_ns);
  if (info && info->kind == engine::TargetKind::preset) return out + json_string(v.label);
  if (v.values.size() == 1) {
    out += short_number(v.values[0]);
  } else {
    out += "[";
    for (std::size_t i = 0; i < v.values.size(); ++i) out += (i ? ", " : "") + short_number(v.values[i]);
    out += "]";
  }
  if (info && !info->units.empty() && info->units != "1") out += " " + info->units;
  return out;
}

int run_validate(const ValidateOptions& o) {
  const engine::Campaign campaign = engine::load_campaign(o.file, o.sets);
  std::printf("%s", engine::describe(campaign).c_str());

  const engine::DispersionSampler sampler = engine::make_sampler(campaign);
  const std::uint64_t n = std::min(o.samples, campaign.runs);
  std::printf("\n# the first %llu of %llu runs\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(campaign.runs));
  for (std::uint64_t run = 0; run < n; ++run) {
    std::printf("\n[run %llu]\n", static_cast<unsigned long long>(run));
    const std::vector<engine::SampledValue> sample = sampler.sample(run);
    if (sample.empty()) std::printf("# no dispersions: the nominal setup\n");
    for (const engine::SampledValue& v : sample) std::printf("%s\n", sampled_text(v).c_str());
    // A sample that makes a setting invalid is a failed run (recorded with its reason by
    // the runner), not a campaign error: say so, and go on.
    try {
      (void)engine::apply_sample(campaign, sample);
    } catch (const ConfigError& e) {
      std::printf("# this run would fail: %s\n", e.what());
    }
  }
  std::printf("\ncampaign OK\n");
  return 0;
}

}  // namespace

void register_validate(CLI::App& app, std::vector<Command>& commands) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* validate = app.add_subcommand(
      "validate", "Check a campaign file: print it resolved (SI, with units) and the first sampled runs");
  validate->add_option("file", o->file, "Campaign file (TOML), see campaigns/README.md")->required();
  validate->add_option("--set", o->sets, "Override a key: key.path=value (TOML value, else a string); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  validate->add_option("--samples", o->samples, "Number of sampled runs to print")->capture_default_str();
  commands.push_back({validate, [o] { return run_validate(*o); }});
}

}  // namespace navmc::cli
