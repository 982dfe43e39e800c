// The two shapes transitions take on their way through replay:
//   - TransitionBatchView: a non-owning view of `count` transitions an actor
//     hands to ReplayTable::Insert (e.g. straight out of a DDS sample);
//   - SampledBatch: the owning, reusable output of ReplayTable::Sample.
// Both are row-major struct-of-arrays: field[i * dim + d] is component d of
// transition i.
//
// A transition is (s, a, r, s', terminal). `terminal` is 1 only when s' is a
// true end of the episode (win, loss, leaving the airspace), where the target
// is y = r; a time-out is NOT terminal (spec §4).
//
// Thread-safety: plain values; no internal synchronisation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace airdrop::replay {

struct TransitionBatchView {
  std::size_t count = 0;                    // transitions in the batch
  std::size_t state_dim = 0;                // must equal the table's state_dim
  std::size_t action_dim = 0;               // must equal the table's action_dim
  const float* states = nullptr;            // count * state_dim
  const float* actions = nullptr;           // count * action_dim
  const float* rewards = nullptr;           // count
  const float* next_states = nullptr;       // count * state_dim
  const std::uint8_t* terminals = nullptr;  // count, each 0 or 1
};

struct SampledBatch {
  // Sizes every field for `batch_size` transitions. Allocates only when the
  // batch is larger than any before, so a SampledBatch reused across calls
  // does not allocate in steady state.
  void Resize(std::size_t batch_size, std::size_t state_dimension, std::size_t action_dimension) {
    size = batch_size;
    state_dim = state_dimension;
    action_dim = action_dimension;
    keys.resize(batch_size);
    states.resize(batch_size * state_dimension);
    actions.resize(batch_size * action_dimension);
    rewards.resize(batch_size);
    next_states.resize(batch_size * state_dimension);
    terminals.resize(batch_size);
    probabilities.resize(batch_size);
    importance_weights.resize(batch_size);
  }

  std::size_t size = 0;
  std::size_t state_dim = 0;
  std::size_t action_dim = 0;
  // Key of each sampled item, to hand back to ReplayTable::UpdatePriorities.
  // Sampling is with replacement, so a key may appear more than once.
  std::vector<std::uint64_t> keys;
  std::vector<float> states;            // size * state_dim
  std::vector<float> actions;           // size * action_dim
  std::vector<float> rewards;           // size
  std::vector<float> next_states;       // size * state_dim
  std::vector<std::uint8_t> terminals;  // size
  // P(j): probability that one draw returns item j (paper Eq. 27).
  std::vector<double> probabilities;
  // w_j = (min_i P(i) / P(j))^beta (paper Eq. 31), so every weight is <= 1.
  std::vector<float> importance_weights;
};

}  // namespace airdrop::replay
