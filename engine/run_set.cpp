#include "engine/run_set.hpp"

#include <algorithm>
#include <charconv>

#include "core/error.hpp"

namespace navmc::engine {

RunSet RunSet::range(std::uint64_t first, std::uint64_t end) {
  RunSet s;
  s.insert(first, end);
  return s;
}

RunSet RunSet::shard(std::uint64_t i, std::uint64_t n, std::uint64_t runs) {
  // ⌊k·runs/n⌋ without overflow: k·runs = k·(q·n + r), and k·r < n² (n ≤ 2^32 is checked by
  // the caller's range; q·k ≤ runs).
  const std::uint64_t q = runs / n, r = runs % n;
  const auto bound = [&](std::uint64_t k) { return k * q + (k * r) / n; };
  return range(bound(i), bound(i + 1));
}

RunSet RunSet::parse(std::string_view text, const std::string& key, std::uint64_t runs) {
  RunSet s;
  const auto number = [&](std::string_view item, std::string_view digits) {
    std::uint64_t v = 0;
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || ec != std::errc() || p != digits.data() + digits.size()) {
      throw ConfigError(key, std::string(item), "not a run index or a range FIRST-LAST of them");
    }
    if (v >= runs) {
      throw ConfigError(key, std::string(item), "run " + std::to_string(v) + " is not below the campaign's runs (" +
                                                    std::to_string(runs) + ")");
    }
    return v;
  };
  const auto trim = [](std::string_view v) {
    while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
    while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
    return v;
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string_view item = trim(text.substr(start, end - start));
    if (item.empty()) throw ConfigError(key, std::string(text), "an empty item in the list");
    const std::size_t dash = item.find('-');
    if (dash == std::string_view::npos) {
      s.insert(number(item, item));
    } else {
      const std::uint64_t a = number(item, trim(item.substr(0, dash)));
      const std::uint64_t b = number(item, trim(item.substr(dash + 1)));
      if (b < a) throw ConfigError(key, std::string(item), "the range ends before it starts");
      s.insert(a, b + 1);
    }
    if (end == text.size()) break;
    start = end + 1;
  }
  return s;
}

void RunSet::insert(std::uint64_t first, std::uint64_t end) {
  if (end <= first) return;
  // The first range that ends at or after `first` (touching ranges join).
  auto it = std::lower_bound(ranges_.begin(), ranges_.end(), first,
                             [](const Range& r, std::uint64_t v) { return r.second < v; });
  auto last = it;
  while (last != ranges_.end() && last->first <= end) {
    first = std::min(first, last->first);
    end = std::max(end, last->second);
    ++last;
  }
  it = ranges_.erase(it, last);
  ranges_.insert(it, {first, end});
}

bool RunSet::contains(std::uint64_t run) const { return intersects(run, run + 1); }

bool RunSet::intersects(std::uint64_t first, std::uint64_t end) const {
  const auto it = std::upper_bound(ranges_.begin(), ranges_.end(), first,
                                   [](std::uint64_t v, const Range& r) { return v < r.second; });
  return it != ranges_.end() && it->first < end && first < end;
}

std::uint64_t RunSet::size() const {
  std::uint64_t n = 0;
  for (const Range& r : ranges_) n += r.second - r.first;
  return n;
}

RunSet RunSet::minus(const RunSet& other) const {
  RunSet out;
  std::size_t j = 0;
  for (const Range& r : ranges_) {
    std::uint64_t a = r.first;
    while (j < other.ranges_.size() && other.ranges_[j].second <= a) ++j;
    std::size_t k = j;
    while (a < r.second) {
      if (k >= other.ranges_.size() || other.ranges_[k].first >= r.second) {
        out.ranges_.emplace_back(a, r.second);
        break;
      }
      if (other.ranges_[k].first > a) out.ranges_.emplace_back(a, other.ranges_[k].first);
      a = std::max(a, other.ranges_[k].second);
      ++k;
    }
  }
  return out;
}

RunSet RunSet::intersect(const RunSet& other) const { return minus(minus(other)); }

std::string RunSet::text(std::size_t max_ranges) const {
  if (ranges_.empty()) return "none";
  std::string s;
  for (std::size_t i = 0; i < ranges_.size() && i < max_ranges; ++i) {
    const auto [a, b] = ranges_[i];
    s += (i ? ", " : "") + std::to_string(a) + (b - a > 1 ? "-" + std::to_string(b - 1) : "");
  }
  if (ranges_.size() > max_ranges) s += ", … (" + std::to_string(ranges_.size() - max_ranges) + " more ranges)";
  return s;
}

}  // namespace navmc::engine
