#pragma once
/// @file fuzz_campaign_common.hpp
/// What the campaign-file targets (fuzz_campaign.cpp: TOML text; fuzz_set.cpp: --set
/// overrides) share: the shipped campaigns, the vocabulary of their keys, dispersion targets
/// and preset names for the mutators, and the judgement of an accepted campaign.

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "engine/campaign.hpp"
#include "engine/navigator_factory.hpp"
#include "fuzz_contract.hpp"
#include "fuzz_mutators.hpp"

#ifndef NAVMC_FUZZ_CAMPAIGNS_DIR
#define NAVMC_FUZZ_CAMPAIGNS_DIR "campaigns"
#endif

namespace navmc::fuzz {

/// The shipped campaigns' folder: $NAVMC_FUZZ_CAMPAIGNS, or the source tree's campaigns/.
/// A campaign's relative data paths resolve from it, so inputs are named as files there.
inline std::string campaigns_dir() { return env_or("NAVMC_FUZZ_CAMPAIGNS", NAVMC_FUZZ_CAMPAIGNS_DIR); }

/// The shipped campaign files (*.toml of campaigns_dir()), sorted.
inline std::vector<std::string> shipped_campaigns() {
  std::vector<std::string> out;
  for (const std::string& f : files_in(campaigns_dir())) {
    if (f.ends_with(".toml")) out.push_back(f);
  }
  return out;
}

namespace detail {
inline void collect_keys(const toml::table& t, const std::string& prefix, std::set<std::string>& keys) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    constexpr const char* kBare = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-";
    const bool bare = !key.empty() && key.find_first_not_of(kBare) == std::string::npos;
    if (!bare) continue;  // quoted keys (dispersion targets) are in the targets
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (const toml::table* sub = v.as_table()) {
      keys.insert(path);  // a whole table can be replaced too
      collect_keys(*sub, path, keys);
    } else {
      keys.insert(path);
    }
  }
}
}  // namespace detail

/// Every key path of the shipped campaigns (tables and leaves), every dispersion target
/// (also as a key path) and every preset name a target takes.
inline const TomlVocabulary& campaign_vocabulary() {
  static const TomlVocabulary v = [] {
    std::set<std::string> keys, presets;
    for (const std::string& f : shipped_campaigns()) {
      try {
        detail::collect_keys(toml::parse(read_file(f)), "", keys);
      } catch (const std::exception&) {
        // a campaign that is not TOML adds no key
      }
    }
    TomlVocabulary out;
    for (const engine::TargetInfo& t : engine::dispersion_targets()) {
      out.targets.push_back(t.target);
      keys.insert(t.target);
      for (const std::string& o : t.options) presets.insert(o);
    }
    for (const char* extra : {"scenario.legs", "scenario.waypoints", "scenario.outages", "scenario.gnss_events",
                              "dispersions", "analysis.group_by", "sensors.gnss.constellation",
                              "sensors.gnss.truth_orbits", "campaign.sampling", "campaign.grid_repeats"}) {
      keys.insert(extra);
    }
    for (const char* extra : {"kinematic", "aircraft_6dof", "paper_weave_north", "closure_2g", "paper_route",
                              "monte_carlo", "latin_hypercube", "grid", "statistical", "loosely_coupled",
                              "tightly_coupled", "satellites", "builtin", "ekf", "ukf", "egi", "gnss", "mask",
                              "remove", "keep", "step", "cell"}) {
      presets.insert(extra);
    }
    out.keys.assign(keys.begin(), keys.end());
    out.presets.assign(presets.begin(), presets.end());
    return out;
  }();
  return v;
}

/// The campaign reader's refusals that name no line (`FILE:0:0:`), each a whole-file error:
/// what is missing at the end of the file has no line to point at.
inline std::vector<WholeFileRule> campaign_whole_file_rules() {
  return {};
}

/// FNV-1a of a text.
inline std::uint64_t text_digest(const std::string& s) {
  return fnv1a(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

/// The digests of the seeds' resolved campaigns (describe()), filled by the target.
inline std::set<std::uint64_t>& seed_campaigns() {
  static std::set<std::uint64_t> s;
  return s;
}

/// How an accepted campaign was judged benign; a finding if a step that must not fail after
/// the reader accepted the file fails. The campaign is described (navmc validate), its
/// sampler built and the first, second and last runs sampled and applied (a run whose applied
/// values break a model rule fails with its reason: allowed, campaigns/README.md "Sampling"),
/// and its nominal navigators built (navmc run's first step).
inline std::string judge_campaign(const engine::Campaign& c) {
  std::string text;
  must_not_throw("describe()", [&] { text = engine::describe(c); });
  const std::size_t nl = text.find('\n');  // the first line names the file
  const bool seen = seed_campaigns().contains(text_digest(nl == std::string::npos ? text : text.substr(nl)));
  // A Latin hypercube's permutations cost O(runs x dimensions) to build (about 0.1 us each):
  // a campaign of 10^8 runs legitimately spends a minute there, which is no hang of the
  // reader. Beyond 10^6 cells the sampler is not built (counted apart).
  double cells = 0.0;
  for (const engine::Dispersion& d : c.dispersions) cells += static_cast<double>(d.dimensions());
  cells *= static_cast<double>(c.runs);
  if (c.sampling == engine::SamplingMethod::latin_hypercube && cells > 1e6) {
    if (seen) return "the campaign a seed resolves to (a comment, blank, key order or default changed)";
    return "a new campaign within the key rules, described; a Latin hypercube of over 10^6 cells, its sampler "
           "not built (O(runs x dimensions), legitimately long)";
  }
  bool run_fails = false;
  must_not_throw("make_sampler() / sample()", [&] {
    const engine::DispersionSampler sampler = engine::make_sampler(c);
    for (const std::uint64_t run : {std::uint64_t{0}, std::uint64_t{1}, c.runs - 1}) {
      if (run >= c.runs) continue;
      const std::vector<engine::SampledValue> sample = sampler.sample(run);
      try {
        (void)engine::apply_sample(c, sample);
      } catch (const ConfigError&) {
        run_fails = true;
      }
    }
  });
  // navmc run's first step: the nominal navigators (the results file's layout). A campaign the
  // reader accepted must build them; a ConfigError here exits 2 with no file or line.
  try {
    (void)engine::navigator_plans(c);
  } catch (const ConfigError& x) {
    finding(std::string("accepted campaign whose navigators cannot be built (navmc run: exit 2 without "
                        "FILE:LINE): ") + x.what());
  }
  if (seen) return "the campaign a seed resolves to (a comment, blank, key order or default changed)";
  if (run_fails) return "a new campaign within the key rules; some sampled runs fail with a recorded reason";
  return "a new campaign within the key rules; described, sampled and applied";
}

/// The resolved campaign's digest, for seed_campaigns().
inline std::uint64_t campaign_digest(const engine::Campaign& c) {
  const std::string text = engine::describe(c);
  const std::size_t nl = text.find('\n');
  return text_digest(nl == std::string::npos ? text : text.substr(nl));
}

}  // namespace navmc::fuzz
