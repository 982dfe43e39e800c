// Helpers shared by the checkpoint tests (table_snapshot_test,
// table_checkpoint_test): tables filled with transitions whose fields are
// derived from their keys and with varied priorities, and comparisons of two
// tables' samples and snapshots.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/base/random.h"
#include "replay/replay_table.h"
#include "replay/table_snapshot.h"

namespace airdrop::replay::testing {

inline constexpr std::size_t kStateDim = 3;

// Owns the arrays a TransitionBatchView points into; transition `key` has
// fields derived from its key.
struct Transitions {
  Transitions(std::uint64_t first_key, std::size_t count) {
    for (std::uint64_t key = first_key; key < first_key + count; ++key) {
      const float k = static_cast<float>(key);
      for (std::size_t d = 0; d < kStateDim; ++d) {
        states.push_back(k + 0.25f * static_cast<float>(d));
        next_states.push_back(-k - 0.25f * static_cast<float>(d));
      }
      actions.push_back(k / 1000.0f);
      rewards.push_back(2.0f * k);
      terminals.push_back(static_cast<std::uint8_t>(key % 2));
      abs_td_errors.push_back(0.1f * static_cast<float>((key * 37) % 11));
    }
  }
  TransitionBatchView View() const {
    return {.count = rewards.size(),
            .state_dim = kStateDim,
            .action_dim = 1,
            .states = states.data(),
            .actions = actions.data(),
            .rewards = rewards.data(),
            .next_states = next_states.data(),
            .terminals = terminals.data()};
  }
  std::vector<float> states, actions, rewards, next_states, abs_td_errors;
  std::vector<std::uint8_t> terminals;
};

inline ReplayTableOptions MakeOptions(std::size_t capacity, double alpha) {
  return {.capacity = capacity,
          .state_dim = kStateDim,
          .action_dim = 1,
          .alpha = alpha,
          .priority_eps = 1e-4};
}

// A limiter that never gets in the way of raw Insert/Sample.
inline RateLimiter PermissiveLimiter() { return RateLimiter::Create(1.0, 1, 1e12).value(); }

inline std::unique_ptr<ReplayTable> MakeTable(const ReplayTableOptions& options,
                                              SelectorKind kind = SelectorKind::kPrioritized,
                                              RateLimiter limiter = PermissiveLimiter()) {
  StatusOr<std::unique_ptr<ReplayTable>> table = ReplayTable::Create(options, kind, limiter);
  EXPECT_TRUE(table.ok()) << table.status().message();
  return std::move(table).value();
}

// Inserts keys table.inserts() .. + count - 1 in batches of 1 to 7, every
// other batch with priorities, then samples a few batches and updates their
// priorities, so the table's state is far from its insertion defaults.
inline void Fill(ReplayTable& table, std::size_t count, std::uint64_t seed) {
  std::size_t done = 0;
  for (std::size_t batch = 1; done < count; ++batch) {
    const std::size_t n = std::min<std::size_t>(1 + batch % 7, count - done);
    const Transitions data(table.inserts(), n);
    const float* priorities = batch % 2 == 0 ? data.abs_td_errors.data() : nullptr;
    ASSERT_TRUE(table.Insert(data.View(), priorities).ok());
    done += n;
  }
  Rng rng(seed);
  SampledBatch sampled;
  for (int round = 0; round < 3; ++round) {
    ASSERT_TRUE(table.Sample(std::min<std::size_t>(8, table.size()), 0.4, rng, &sampled).ok());
    std::vector<float> abs_td(sampled.size);
    for (std::size_t j = 0; j < sampled.size; ++j) {
      abs_td[j] = 3.0f * static_cast<float>(rng.Uniform());
    }
    ASSERT_TRUE(table.UpdatePriorities(sampled.keys, abs_td).ok());
  }
}

// Restores a fresh table with the same options and selector kind.
inline std::unique_ptr<ReplayTable> RestoredCopy(const ReplayTableSnapshot& snapshot,
                                                 SelectorKind kind,
                                                 RateLimiter limiter = PermissiveLimiter()) {
  std::unique_ptr<ReplayTable> copy = MakeTable(snapshot.options, kind, limiter);
  const Status status = copy->Restore(snapshot);
  EXPECT_TRUE(status.ok()) << status.message();
  return copy;
}

inline void ExpectSameSnapshot(const ReplayTableSnapshot& a, const ReplayTableSnapshot& b) {
  EXPECT_EQ(a.keys, b.keys);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.next_states, b.next_states);
  EXPECT_EQ(a.terminals, b.terminals);
  EXPECT_EQ(a.priorities, b.priorities);
  EXPECT_EQ(a.selector_order, b.selector_order);
  EXPECT_EQ(a.next_key, b.next_key);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.evictions, b.evictions);
  EXPECT_EQ(a.rejected_batches, b.rejected_batches);
  EXPECT_EQ(a.stale_updates, b.stale_updates);
  EXPECT_EQ(a.max_priority, b.max_priority);
  EXPECT_EQ(a.rate_limiter.inserts, b.rate_limiter.inserts);
  EXPECT_EQ(a.rate_limiter.samples, b.rate_limiter.samples);
  EXPECT_EQ(a.rate_limiter.deletes, b.rate_limiter.deletes);
}

// Samples both tables `rounds` times from equal Rng states and expects
// bit-identical batches; then applies the same priority update to both.
inline void ExpectSameSamples(ReplayTable& a, ReplayTable& b, std::uint64_t seed, int rounds = 5) {
  Rng rng_a(seed);
  Rng rng_b(seed);
  SampledBatch batch_a;
  SampledBatch batch_b;
  for (int round = 0; round < rounds; ++round) {
    const std::size_t n = std::min<std::size_t>(16, a.size());
    ASSERT_TRUE(a.Sample(n, 0.4, rng_a, &batch_a).ok());
    ASSERT_TRUE(b.Sample(n, 0.4, rng_b, &batch_b).ok());
    ASSERT_EQ(batch_a.keys, batch_b.keys) << "round " << round;
    EXPECT_EQ(batch_a.probabilities, batch_b.probabilities);
    EXPECT_EQ(batch_a.importance_weights, batch_b.importance_weights);
    EXPECT_EQ(batch_a.states, batch_b.states);
    EXPECT_EQ(batch_a.actions, batch_b.actions);
    EXPECT_EQ(batch_a.rewards, batch_b.rewards);
    EXPECT_EQ(batch_a.next_states, batch_b.next_states);
    EXPECT_EQ(batch_a.terminals, batch_b.terminals);
    std::vector<float> abs_td(n);
    for (std::size_t j = 0; j < n; ++j) {
      abs_td[j] = static_cast<float>(j % 5) * 0.7f;
    }
    ASSERT_TRUE(a.UpdatePriorities(batch_a.keys, abs_td).ok());
    ASSERT_TRUE(b.UpdatePriorities(batch_b.keys, abs_td).ok());
  }
}

}  // namespace airdrop::replay::testing
