#pragma once
/// @file groups.hpp
/// Groups of runs by a dispersed parameter (`[analysis] group_by`), so that a campaign that
/// disperses several things answers its question per value instead of pooling them.
///
/// A grouping is declared before the campaign runs and every group is known from the
/// dispersion's own definition, not from the runs that happened to be drawn:
///  - a choice target (IMU grade, estimator type): one group per option, in the option order;
///  - a grid target: one group per listed value, in list order;
///  - a continuous target (uniform, normal, truncated normal, lognormal, a uniform epoch): B
///    equal-probability bins between the distribution's quantiles at k/B, k = 1 … B−1
///    (`analysis.group_bins`); a vector target groups by one component, `target[i]`;
///  - `cell` (grid campaigns, and their default): one group per grid combination, the
///    combination index n = run / grid_repeats the sampler decodes (dispersion.hpp).
/// A run belongs to exactly one group of each grouping.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/campaign.hpp"
#include "engine/dispersion.hpp"

namespace navmc::engine {

struct Grouping {
  enum class Method { choice, grid_values, quantile_bins, cell };
  std::string name;       ///< as written in group_by: a target, `target[i]`, or "cell"
  std::string target;     ///< the dispersion's target ("" for cell)
  Method method = Method::choice;
  std::size_t dispersion = 0;  ///< index into Campaign::dispersions (not for cell)
  int component = 0;           ///< the vector component grouped by
  std::vector<std::string> labels;  ///< one per group, e.g. "tactical_mems", "0.5", "[6.19, 6.2)"
  /// quantile_bins: the B − 1 inner edges in the target's file unit (group k holds values in
  /// [edges[k−1], edges[k]), the outer edges being the distribution's support); grid_values:
  /// the values; empty otherwise.
  std::vector<double> edges;
  std::string unit;  ///< the target's file unit ("" for presets and cells)
  bool time = false;  ///< quantile bins of an epoch (edges in ns since 1970, labels in UTC)

  std::size_t size() const { return labels.size(); }
  const char* method_name() const;
  /// The group of a run with this sample (the sampler's values for run `run`).
  std::size_t group_of(const std::vector<SampledValue>& sample, std::uint64_t run, int grid_repeats) const;
};

/// The groupings of a campaign: its `analysis.group_by`, or {"cell"} for a grid campaign that
/// gives none. Throws ConfigError naming `analysis.group_by` for an entry that is not a
/// dispersed target of this campaign, a vector target without its component, `cell` without
/// grid sampling, or a fixed dispersion (one group only).
std::vector<Grouping> make_groupings(const Campaign& campaign);

/// Parses "target[i]" into ("target", i); ("target", -1) without a component.
std::pair<std::string, int> split_component(const std::string& entry);

}  // namespace navmc::engine
