// PrioritizedSelector: proportional prioritised sampling (paper Eq. 27;
// Schaul et al. 2016, Eq. 1): slot i is drawn with probability
// P(i) = priority_i / sum_k priority_k, where priority_i is the already
// exponentiated p_i^alpha handed in by the table.
//
// Sample(n) is stratified, as in Schaul et al. Appendix B.2.1: [0, total) is
// split into n equal segments and one uniform draw is taken in each, which
// lowers the variance of a batch without changing each draw's marginal
// probability P(i). Slots come back in tree order, not shuffled.
//
// Costs: Insert/Update/Delete O(log capacity); Sample O(n log capacity), no
// allocation. Backed by a SumTree (replay/sum_tree.h).
//
// Thread-safety: none; see ItemSelector.
#pragma once

#include <cstddef>
#include <span>

#include "replay/selectors/interface.h"
#include "replay/sum_tree.h"

namespace airdrop::replay {

class PrioritizedSelector final : public ItemSelector {
 public:
  // `capacity` >= 1 slots, all free.
  explicit PrioritizedSelector(std::size_t capacity);

  void Insert(std::size_t slot, double priority) override;
  void Update(std::size_t slot, double priority) override;
  void UpdateMany(std::span<const std::size_t> slots, std::span<const double> priorities) override;
  void Delete(std::size_t slot) override;
  // Requires Size() > 0 and a total priority > 0.
  void Sample(Rng& rng, std::span<std::size_t> slots, std::span<double> probabilities) override;
  double MinProbability() const override;
  std::size_t Size() const override { return size_; }
  std::size_t Capacity() const override { return tree_.capacity(); }

  // Read access for diagnostics and tests.
  const SumTree& tree() const { return tree_; }

 private:
  SumTree tree_;
  std::size_t size_ = 0;
};

}  // namespace airdrop::replay
