// ReplayTableSnapshot: the full state of a ReplayTable at one instant, as a
// plain value. ReplayTable::Snapshot()
// fills one, ReplayTable::Restore() rebuilds a fresh table from one, and
// replay/table_checkpoint.h converts it to and from protobuf for a file.
//
// Contents: the options the table was made with (a restore checks them), the
// items held in FIFO order, oldest first, as parallel arrays, the table's
// counters, and the rate limiter's parameters and counts. Item i has key
// keys[i] and the rows states[i * state_dim ...], actions[i * action_dim ...],
// rewards[i], next_states[i * state_dim ...], terminals[i] and priorities[i].
//
// Invariants of a snapshot taken from a table (ValidateSnapshot checks them):
//   - keys are consecutive and end at next_key - 1; size() <= capacity;
//   - evictions == next_key - size(), and evictions > 0 only when full;
//   - priorities are p = |delta| + eps (before ^alpha), finite, in
//     [priority_eps, max_priority]; max_priority >= 1;
//   - values are finite and terminals 0 or 1;
//   - rate_limiter.inserts == next_key, .deletes == evictions, .samples ==
//     samples (the table records every operation in its limiter);
//   - selector_order is empty or a permutation of 0 .. size() - 1.
//
// Thread-safety: a value type, like any struct.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/base/status.h"
#include "replay/table_options.h"

namespace airdrop::replay {

// What RateLimiter needs to resume with the same verdicts.
struct RateLimiterSnapshot {
  double samples_per_insert = 0.0;
  std::uint64_t min_size_to_sample = 0;
  double error_buffer = 0.0;
  std::uint64_t inserts = 0;
  std::uint64_t samples = 0;
  std::uint64_t deletes = 0;
};

struct ReplayTableSnapshot {
  ReplayTableOptions options;

  // The items, oldest first (see the header comment for the layout).
  std::vector<std::uint64_t> keys;
  std::vector<float> states;            // size() * state_dim
  std::vector<float> actions;           // size() * action_dim
  std::vector<float> rewards;           // size()
  std::vector<float> next_states;       // size() * state_dim
  std::vector<std::uint8_t> terminals;  // size(), 0 or 1
  std::vector<double> priorities;       // size(), p = |delta| + eps
  // Positions (0 = oldest item) in the order the selector must receive the
  // items to sample exactly as before (ItemSelector::RestoreOrder); empty
  // when any order will do, and then Restore inserts oldest first.
  std::vector<std::uint64_t> selector_order;

  // The table's counters.
  std::uint64_t next_key = 0;
  std::uint64_t samples = 0;
  std::uint64_t evictions = 0;
  std::uint64_t rejected_batches = 0;
  std::uint64_t stale_updates = 0;
  double max_priority = 1.0;

  RateLimiterSnapshot rate_limiter;

  std::size_t size() const { return keys.size(); }
};

// Checks every invariant listed above, array lengths first. Returns the
// first problem, naming the field (and index), e.g.
//   "snapshot.priorities[7] must be finite and >= priority_eps (0.0001), got nan".
// Pure; says nothing about compatibility with a particular table (Restore
// checks that).
Status ValidateSnapshot(const ReplayTableSnapshot& snapshot);

}  // namespace airdrop::replay
