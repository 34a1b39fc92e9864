#include "core/state_layout.hpp"

#include "core/error.hpp"

namespace navmc {

StateLayout& StateLayout::add(std::string name, int size, std::string unit) {
  require(!name.empty(), "name", name, "must not be empty");
  require(find(name) == nullptr, "name", name, "must be unique in the layout");
  require(size >= 1, "size", size, "must be >= 1");
  blocks_.push_back({std::move(name), dim_, size, std::move(unit)});
  dim_ += size;
  return *this;
}

const StateBlock* StateLayout::find(std::string_view name) const {
  for (const StateBlock& b : blocks_) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

const StateBlock& StateLayout::at(std::string_view name) const {
  const StateBlock* b = find(name);
  require(b != nullptr, "name", std::string(name), "is not a block of this layout");
  return *b;
}

bool StateLayout::operator==(const StateLayout& o) const {
  if (dim_ != o.dim_ || blocks_.size() != o.blocks_.size()) return false;
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    const StateBlock &a = blocks_[i], &b = o.blocks_[i];
    if (a.name != b.name || a.offset != b.offset || a.size != b.size || a.unit != b.unit) return false;
  }
  return true;
}

const StateLayout& ins_error_layout() {
  static const StateLayout layout = [] {
    StateLayout l;
    l.add("pos", 3, "m").add("vel", 3, "m/s").add("att", 3, "rad").add("b_a", 3, "m/s2").add("b_g", 3, "rad/s");
    l.add("s_a", 3, "1").add("s_g", 3, "1");
    require(l.dim() == kInsErrorStates, "ins_error_layout().dim()", l.dim(), "must equal kInsErrorStates");
    return l;
  }();
  return layout;
}

}  // namespace navmc
