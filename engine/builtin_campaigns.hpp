#pragma once
/// @file builtin_campaigns.hpp
/// Campaign files compiled into the engine, so a command can fly them with no file at hand
/// (`navmc demo`). Each is the text of the committed file of that name in campaigns/, embedded
/// at build time, and is read by the same parser as any other campaign.

#include <string_view>
#include <vector>

namespace navmc::engine {

struct BuiltinCampaign {
  std::string_view name;  ///< e.g. "paper_case_kinematic" (campaigns/<name>.toml)
  std::string_view text;  ///< the file's text
};

/// Every built-in campaign.
const std::vector<BuiltinCampaign>& builtin_campaigns();
/// The built-in campaign of that name; throws std::out_of_range naming the known ones.
const BuiltinCampaign& builtin_campaign(std::string_view name);

}  // namespace navmc::engine
