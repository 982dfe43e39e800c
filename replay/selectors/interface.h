// ItemSelector: decides which stored items a sample returns, and with what
// probability. The replay table owns the data and the slots (0 <= slot <
// Capacity(); one item per slot); a selector sees only slots and priorities.
//
// Priorities given to a selector are the final sampling weights: the table
// has already applied p = (|delta| + eps)^alpha (paper Eqs. 27-28). How a selector
// uses them is its own business (prioritized: proportionally; uniform:
// ignored).
//
// Contract violations (a slot out of range, inserting an occupied slot,
// updating or deleting a free one, sampling an empty selector, a priority that
// is negative or not finite) are bugs in the caller and abort with
// AIRDROP_CHECK.
//
// Thread-safety: implementations are not thread-safe; the table serialises
// every call under its mutex.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "common/base/random.h"
#include "common/base/status.h"

namespace airdrop::replay {

class ItemSelector {
 public:
  virtual ~ItemSelector() = default;

  // Starts tracking the free `slot` with the given priority (>= 0, finite).
  virtual void Insert(std::size_t slot, double priority) = 0;
  // Changes the priority of the occupied `slot`.
  virtual void Update(std::size_t slot, double priority) = 0;
  // Update(slots[i], priorities[i]) for each i in order (a repeated slot
  // keeps its last priority); an implementation may batch the work. Requires
  // slots.size() == priorities.size().
  virtual void UpdateMany(std::span<const std::size_t> slots, std::span<const double> priorities) {
    AIRDROP_CHECK(slots.size() == priorities.size());
    for (std::size_t i = 0; i < slots.size(); ++i) {
      Update(slots[i], priorities[i]);
    }
  }
  // Stops tracking the occupied `slot`.
  virtual void Delete(std::size_t slot) = 0;

  // Draws slots.size() occupied slots with replacement, writing each one's
  // probability of being drawn by a single draw into `probabilities` (the
  // same length). Requires Size() > 0 and, for a prioritised selector, a total
  // priority > 0. Must not allocate.
  virtual void Sample(Rng& rng, std::span<std::size_t> slots, std::span<double> probabilities) = 0;

  // The smallest single-draw probability over the occupied slots (min_i P(i)
  // in paper Eq. 31); 0 when empty.
  virtual double MinProbability() const = 0;

  // Checkpoint support. The occupied slots in an order such that inserting
  // them, in that order and with the same priorities, into an empty selector
  // of the same kind and capacity gives one that draws the same slots from
  // the same Rng; or empty if the order makes no difference (the default:
  // the state is a function of the occupied slots and their priorities).
  virtual std::vector<std::size_t> RestoreOrder() const { return {}; }

  // Number of occupied slots.
  virtual std::size_t Size() const = 0;
  // Slots are 0 .. Capacity() - 1.
  virtual std::size_t Capacity() const = 0;
};

}  // namespace airdrop::replay
