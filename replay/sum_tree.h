// SumTree: the data structure behind proportional prioritised replay
// (Schaul et al. 2016, Appendix B.2.1). It holds one non-negative priority per
// leaf for a fixed number of leaves (any capacity >= 1, not only powers of two)
// and answers, in O(log capacity):
//   - Total(): the sum of all priorities,
//   - Find(prefix): the leaf whose cumulative range [sum of earlier leaves,
//     that plus its own priority) contains `prefix`, i.e. inverse-CDF sampling,
//   - Min(): the smallest priority among the leaves in use (for the importance
//     weight normalisation of Eq. 31).
//
// A leaf is "in use" from Set() until Clear(). Unused leaves count as 0 in the
// sums and +inf in the minimum. A leaf in use may have priority 0: it is never
// returned by Find, but it does count in Min().
//
// Layout: an 8-ary tree stored bottom-up, level by level, so that the eight
// children of a node fill one 64-byte cache line and a tree over 10^6 leaves is
// only 7 levels deep. Each level is padded to a multiple of 8 with zeros (sum)
// and +inf (min); the padding is never returned by Find. With AVX-512 a
// node's eight cumulative sums are computed in one register. The batch forms
// FindMany / SetMany overlap the cache misses of many leaves; use them on the
// hot paths.
//
// Precision: every Set recomputes each ancestor from its children instead of
// adding a delta, so rounding errors never accumulate over updates: Total() is
// always within a few ulps (relative ~1e-15) of the exact sum of the leaves.
//
// Preconditions (index < capacity, priority finite and >= 0, Total() > 0 for
// Find) are programming errors and abort with AIRDROP_CHECK; callers validate
// user data before it gets here.
//
// Thread-safety: none. Const methods may run concurrently with each other, but
// not with Set/Clear. Callers (the selectors, the replay table) synchronise.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "common/base/status.h"
#include "replay/aligned_allocator.h"

namespace airdrop::replay {

class SumTree {
 public:
  // Number of children per node: eight doubles are one cache line.
  static constexpr std::size_t kFanout = 8;

  // `capacity` >= 1 leaves, all unused (Total() == 0, Min() == +inf).
  explicit SumTree(std::size_t capacity);

  std::size_t capacity() const { return capacity_; }

  // Sets the priority of leaf `index` and marks it in use.
  // Requires index < capacity() and 0 <= priority < +inf.
  void Set(std::size_t index, double priority);

  // Set(indices[i], priorities[i]) for each i in order (a repeated index
  // keeps its last priority). The same result as the loop, but prefetches the
  // leaves and their lower ancestors first so that the cache misses of the
  // whole batch overlap: several times faster on a tree that does not fit in
  // cache. No allocation. Requires indices.size() == priorities.size().
  void SetMany(std::span<const std::size_t> indices, std::span<const double> priorities);

  // Marks leaf `index` unused (priority 0, ignored by Min()).
  void Clear(std::size_t index);

  // Priority of leaf `index`; 0 when unused. Requires index < capacity().
  double Get(std::size_t index) const {
    AIRDROP_CHECK(index < capacity_);
    return sums_[index];
  }

  bool InUse(std::size_t index) const;

  // Sum of all priorities; 0 when no leaf is in use.
  double Total() const { return total_; }

  // Smallest priority among leaves in use; +inf when none is in use.
  double Min() const { return min_; }

  // Returns the leaf i with  sum_{k<i} p_k <= prefix < sum_{k<=i} p_k.
  // Requires Total() > 0. Robust at the edges: a prefix below 0 (or NaN) is
  // treated as 0 and one at or beyond Total() as just below it, and the result
  // always has a priority > 0, whatever the rounding.
  std::size_t Find(double prefix) const;

  // Find() for each prefix, writing leaves[i] = Find(prefixes[i]); the same
  // results, but descends all prefixes level by level so that their memory
  // accesses overlap. No allocation. Requires leaves.size() == prefixes.size().
  void FindMany(std::span<const double> prefixes, std::span<std::size_t> leaves) const;

 private:
  using AlignedDoubles = std::vector<double, AlignedAllocator<double, 64>>;
  // 8^22 > 2^64, so no capacity needs more levels.
  static constexpr std::size_t kMaxLevels = 22;

  // Recomputes the ancestors of leaf `index` and the root values.
  void UpdateAncestors(std::size_t index);

  std::size_t capacity_;
  std::size_t num_levels_ = 0;                          // level 0 = leaves
  std::array<std::size_t, kMaxLevels> level_offset_{};  // start of each level
  AlignedDoubles sums_;  // all levels; node j of level l at level_offset_[l] + j
  AlignedDoubles mins_;  // same layout
  double total_ = 0.0;   // sum of the top block
  double min_;           // min of the top block
};

}  // namespace airdrop::replay
