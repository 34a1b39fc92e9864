#pragma once
/// @file run_set.hpp
/// A set of run indices kept as sorted, disjoint, non-adjacent half-open ranges: the runs a
/// shard owns, the runs a results folder holds, the runs still to do. Memory grows with the
/// number of ranges, not of runs (a campaign of 10⁶ runs in 2,000 segments is a few ranges).

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace navmc::engine {

class RunSet {
 public:
  using Range = std::pair<std::uint64_t, std::uint64_t>;  ///< [first, end)

  RunSet() = default;
  /// Runs [first, end).
  static RunSet range(std::uint64_t first, std::uint64_t end);
  /// The runs of shard `i` of `n` (0 ≤ i < n) of a campaign of `runs` runs: the contiguous
  /// block [⌊i·runs/n⌋, ⌊(i+1)·runs/n⌋), so that the shards cover every run exactly once.
  static RunSet shard(std::uint64_t i, std::uint64_t n, std::uint64_t runs);
  /// A list of runs and inclusive ranges, "0-99,250,300-310" (spaces allowed); every index
  /// below `runs`. Throws ConfigError naming `key` and the offending item.
  static RunSet parse(std::string_view text, const std::string& key, std::uint64_t runs);

  /// Adds [first, end) (any order; overlapping and adjacent ranges are joined).
  void insert(std::uint64_t first, std::uint64_t end);
  void insert(std::uint64_t run) { insert(run, run + 1); }
  bool contains(std::uint64_t run) const;
  /// True if any run of [first, end) is in the set.
  bool intersects(std::uint64_t first, std::uint64_t end) const;
  std::uint64_t size() const;
  bool empty() const { return ranges_.empty(); }
  RunSet minus(const RunSet& other) const;
  RunSet intersect(const RunSet& other) const;
  const std::vector<Range>& ranges() const { return ranges_; }
  bool operator==(const RunSet& other) const = default;

  /// "0-99, 250, 300-310" (inclusive), at most `max_ranges` ranges then "… (N more ranges)";
  /// "none" when empty.
  std::string text(std::size_t max_ranges = 12) const;

 private:
  std::vector<Range> ranges_;
};

}  // namespace navmc::engine
