// UniformSelector: every occupied slot is drawn with probability 1 / Size(),
// whatever its priority (uniform experience replay, UER). Priorities are
// validated and otherwise ignored.
//
// Costs: Insert/Update/Delete/Sample-per-item O(1), no allocation after
// construction (a dense array of occupied slots with swap-removal).
//
// Thread-safety: none; see ItemSelector.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "replay/selectors/interface.h"

namespace airdrop::replay {

class UniformSelector final : public ItemSelector {
 public:
  // `capacity` >= 1 slots, all free.
  explicit UniformSelector(std::size_t capacity);

  void Insert(std::size_t slot, double priority) override;
  void Update(std::size_t slot, double priority) override;
  void Delete(std::size_t slot) override;
  // Requires Size() > 0.
  void Sample(Rng& rng, std::span<std::size_t> slots, std::span<double> probabilities) override;
  double MinProbability() const override;
  // Sample() indexes the dense array of occupied slots, whose order depends
  // on the history of deletions; this returns that order.
  std::vector<std::size_t> RestoreOrder() const override { return occupied_; }
  std::size_t Size() const override { return occupied_.size(); }
  std::size_t Capacity() const override { return position_.size(); }

 private:
  static constexpr std::size_t kFree = static_cast<std::size_t>(-1);

  std::vector<std::size_t> occupied_;  // dense, unordered; reserved to capacity
  std::vector<std::size_t> position_;  // slot -> index in occupied_, or kFree
};

}  // namespace airdrop::replay
