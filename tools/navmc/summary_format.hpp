#pragma once
// navmc summarize's text and JSON (tools/navmc/summary_format.cpp).

#include <string>

#include "engine/summary.hpp"

namespace navmc::cli {

/// The summary as text: the pooled tables and each grouping as one compact table, or with
/// `full_groups` the full tables of every group of the summary's groupings instead.
std::string summary_text(const engine::ResultsSummary& s, bool full_groups = false);
/// A number for a table: printf `f`, or "-" when it is not finite.
std::string table_number(double v, const char* f = "%.4g");
/// The summary as one JSON object (SI units).
std::string summary_json(const engine::ResultsSummary& s);

}  // namespace navmc::cli
