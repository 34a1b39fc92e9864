#pragma once
/// @file state_layout.hpp
/// The run-time description of a filter's error state: named blocks with their sizes,
/// offsets and units, in state order, and the aiding measurement types a filter updates
/// with. Everything downstream of a filter (the per-run analysis, the results file's
/// columns, the campaign statistics, `navmc summarize`) follows a filter's layout instead of
/// fixed counts, so a filter that adds states (a receiver clock, the Gauss–Markov error
/// states of an aiding source) reaches the results file with no change outside the filter.
///
/// The 21-state inertial error state of the navigation filters is one such layout,
/// `ins_error_layout()` (models/nav/error_state.hpp defines its order and dynamics).

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navmc {

/// One block of consecutive states.
struct StateBlock {
  std::string name;  ///< as it appears in result files ("pos", "b_g", "clock", ...)
  int offset = 0;    ///< index of its first state
  int size = 0;      ///< number of states
  std::string unit;  ///< UDUNITS spelling of every state in it ("m", "rad/s", "1")
};

class StateLayout {
 public:
  StateLayout() = default;
  /// Appends a block after the last one. Throws ConfigError naming `name` (empty or already
  /// used) or `size` (< 1).
  StateLayout& add(std::string name, int size, std::string unit);

  int dim() const { return dim_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  std::span<const StateBlock> blocks() const { return blocks_; }
  const StateBlock& block(int i) const { return blocks_.at(static_cast<std::size_t>(i)); }
  /// The block of that name, or nullptr.
  const StateBlock* find(std::string_view name) const;
  /// The block of that name; throws ConfigError naming `name` if the layout has none.
  const StateBlock& at(std::string_view name) const;
  /// The index of the block of that name (its place in blocks()); throws like at().
  int index_of(std::string_view name) const { return static_cast<int>(&at(name) - blocks_.data()); }

  bool operator==(const StateLayout& o) const;

 private:
  std::vector<StateBlock> blocks_;
  int dim_ = 0;
};

/// One aiding measurement type of a filter, named by its source ("gnss_position",
/// "egi_attitude", "pseudorange"), as the results file names its NIS columns.
struct MeasurementTypeInfo {
  std::string name;
  int dim = 0;       ///< components of one measurement (its NIS is χ²(dim))
  std::string unit;  ///< UDUNITS spelling of the innovation
};

/// The 21-state inertial error state [δp δv δψ δb_a δb_g δs_a δs_g] (3 states each).
const StateLayout& ins_error_layout();
/// Its dimension as a compile-time constant: the filters of that layout and the analysis of
/// their errors use fixed-size storage and arithmetic for it (nav::kNumStates).
inline constexpr int kInsErrorStates = 21;

}  // namespace navmc
