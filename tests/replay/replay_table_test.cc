#include "replay/replay_table.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/base/random.h"
#include "replay/beta_schedule.h"
#include "tests/replay/chi_square.h"

namespace airdrop::replay {
namespace {

using std::chrono::milliseconds;

constexpr std::size_t kStateDim = 3;

// Owns the arrays a TransitionBatchView points into. Transition `key` has
// fields derived from its key, so a sample can be checked against its key.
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
  std::vector<float> states, actions, rewards, next_states;
  std::vector<std::uint8_t> terminals;
};

ReplayTable::Options MakeOptions(std::size_t capacity, double alpha = 0.5) {
  return {.capacity = capacity,
          .state_dim = kStateDim,
          .action_dim = 1,
          .alpha = alpha,
          .priority_eps = 1e-4};
}

// A limiter that never gets in the way of raw Insert/Sample tests.
RateLimiter PermissiveLimiter() { return std::move(RateLimiter::Create(1.0, 1, 1e12)).value(); }

std::unique_ptr<ReplayTable> MakeTable(std::size_t capacity, double alpha = 0.5,
                                       SelectorKind kind = SelectorKind::kPrioritized) {
  StatusOr<std::unique_ptr<ReplayTable>> table =
      ReplayTable::Create(MakeOptions(capacity, alpha), kind, PermissiveLimiter());
  EXPECT_TRUE(table.ok()) << table.status().message();
  return std::move(table).value();
}

// Checks every sampled row against the fields its key implies.
void ExpectRowsMatchKeys(const SampledBatch& batch) {
  for (std::size_t j = 0; j < batch.size; ++j) {
    const float k = static_cast<float>(batch.keys[j]);
    for (std::size_t d = 0; d < kStateDim; ++d) {
      ASSERT_EQ(batch.states[j * kStateDim + d], k + 0.25f * static_cast<float>(d));
      ASSERT_EQ(batch.next_states[j * kStateDim + d], -k - 0.25f * static_cast<float>(d));
    }
    ASSERT_EQ(batch.actions[j], k / 1000.0f);
    ASSERT_EQ(batch.rewards[j], 2.0f * k);
    ASSERT_EQ(batch.terminals[j], batch.keys[j] % 2);
  }
}

TEST(ReplayTableTest, CreateRejectsInvalidOptionsNamingTheField) {
  struct Case {
    ReplayTable::Options options;
    std::string message;
  };
  const Case cases[] = {
      {{.capacity = 0, .state_dim = 3}, "replay.capacity must be > 0, got 0"},
      {{.capacity = 8, .state_dim = 0}, "replay.state_dim must be > 0, got 0"},
      {{.capacity = 8, .state_dim = 3, .action_dim = 0}, "replay.action_dim"},
      {{.capacity = 8, .state_dim = 3, .alpha = 1.5}, "replay.alpha"},
      {{.capacity = 8, .state_dim = 3, .alpha = -0.1}, "replay.alpha"},
      {{.capacity = 8, .state_dim = 3, .priority_eps = 0.0}, "replay.priority_eps"},
  };
  for (const Case& c : cases) {
    StatusOr<std::unique_ptr<ReplayTable>> table =
        ReplayTable::Create(c.options, SelectorKind::kPrioritized, PermissiveLimiter());
    ASSERT_FALSE(table.ok()) << c.message;
    EXPECT_NE(table.status().message().find(c.message), std::string::npos)
        << table.status().message();
  }
  StatusOr<std::unique_ptr<ReplayTable>> too_small = ReplayTable::Create(
      MakeOptions(4), SelectorKind::kPrioritized, RateLimiter::Create(1.0, 5, 1.0).value());
  ASSERT_FALSE(too_small.ok());
  EXPECT_NE(too_small.status().message().find("min_size_to_sample"), std::string::npos);
}

TEST(ReplayTableTest, SampleReturnsTheStoredTransitions) {
  std::unique_ptr<ReplayTable> table = MakeTable(100);
  const Transitions data(0, 40);
  ASSERT_TRUE(table->Insert(data.View(), nullptr).ok());
  EXPECT_EQ(table->size(), 40u);
  EXPECT_EQ(table->inserts(), 40u);
  Rng rng(1);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(32, 0.4, rng, &batch).ok());
  EXPECT_EQ(batch.size, 32u);
  EXPECT_EQ(table->samples(), 32u);
  for (std::uint64_t key : batch.keys) {
    EXPECT_LT(key, 40u);
  }
  ExpectRowsMatchKeys(batch);
}

TEST(ReplayTableTest, EvictsOldestItemsFirst) {
  std::unique_ptr<ReplayTable> table = MakeTable(5);
  for (std::uint64_t key = 0; key < 8; ++key) {
    ASSERT_TRUE(table->Insert(Transitions(key, 1).View(), nullptr).ok());
  }
  EXPECT_EQ(table->size(), 5u);
  EXPECT_EQ(table->evictions(), 3u);
  Rng rng(2);
  SampledBatch batch;
  std::map<std::uint64_t, int> seen;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(table->Sample(5, 0.4, rng, &batch).ok());
    ExpectRowsMatchKeys(batch);
    for (std::uint64_t key : batch.keys) {
      ++seen[key];
    }
  }
  ASSERT_EQ(seen.size(), 5u);  // exactly keys 3..7 survive
  EXPECT_EQ(seen.begin()->first, 3u);
  EXPECT_EQ(seen.rbegin()->first, 7u);
}

TEST(ReplayTableTest, WorksForCapacitiesThatAreNotPowersOfTwo) {
  for (std::size_t capacity : {1, 7, 1000}) {
    std::unique_ptr<ReplayTable> table = MakeTable(capacity);
    const std::size_t total = 3 * capacity + 2;  // wraps the ring several times
    ASSERT_TRUE(table->Insert(Transitions(0, total).View(), nullptr).ok());
    EXPECT_EQ(table->size(), capacity);
    EXPECT_EQ(table->evictions(), total - capacity);
    Rng rng(capacity);
    SampledBatch batch;
    ASSERT_TRUE(table->Sample(capacity, 1.0, rng, &batch).ok());
    ExpectRowsMatchKeys(batch);
    for (std::uint64_t key : batch.keys) {
      EXPECT_GE(key, total - capacity);
      EXPECT_LT(key, total);
    }
  }
}

TEST(ReplayTableTest, RejectsNonFiniteFieldsAndStoresNothing) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* field;
    std::size_t index;
    float value;
  };
  const Case cases[] = {{"states", 7, nan},       {"actions", 2, inf},    {"rewards", 0, -inf},
                        {"next_states", 11, nan}, {"priorities", 3, nan}, {"priorities", 1, -0.5f}};
  std::unique_ptr<ReplayTable> table = MakeTable(10);
  ASSERT_TRUE(table->Insert(Transitions(0, 2).View(), nullptr).ok());
  std::uint64_t rejected = 0;
  for (const Case& c : cases) {
    Transitions data(2, 4);
    std::vector<float> priorities(4, 1.0f);
    const std::string field = c.field;
    if (field == "states") {
      data.states[c.index] = c.value;
    }
    if (field == "actions") {
      data.actions[c.index] = c.value;
    }
    if (field == "rewards") {
      data.rewards[c.index] = c.value;
    }
    if (field == "next_states") {
      data.next_states[c.index] = c.value;
    }
    if (field == "priorities") {
      priorities[c.index] = c.value;
    }
    const Status status = table->Insert(data.View(), priorities.data());
    ASSERT_FALSE(status.ok()) << field;
    const std::string expected_name = field + "[" + std::to_string(c.index) + "]";
    EXPECT_NE(status.message().find(expected_name), std::string::npos) << status.message();
    EXPECT_EQ(table->size(), 2u);
    EXPECT_EQ(table->inserts(), 2u);
    EXPECT_EQ(table->rejected_batches(), ++rejected);
    EXPECT_EQ(table->max_priority(), 1.0);  // no priority of the batch was taken
  }
  Transitions bad_terminal(2, 4);
  bad_terminal.terminals[2] = 7;
  const Status status = table->Insert(bad_terminal.View(), nullptr);
  EXPECT_NE(status.message().find("terminals[2]"), std::string::npos) << status.message();
  EXPECT_EQ(table->rejected_batches(), rejected + 1);
  EXPECT_EQ(table->size(), 2u);
}

TEST(ReplayTableTest, RejectsBatchesOfTheWrongShape) {
  std::unique_ptr<ReplayTable> table = MakeTable(10);
  const Transitions data(0, 2);
  TransitionBatchView view = data.View();
  view.state_dim = 4;
  EXPECT_NE(table->Insert(view, nullptr).message().find("state_dim"), std::string::npos);
  view = data.View();
  view.rewards = nullptr;
  EXPECT_NE(table->Insert(view, nullptr).message().find("batch.rewards is null"),
            std::string::npos);
  EXPECT_EQ(table->size(), 0u);
  EXPECT_EQ(table->rejected_batches(), 2u);
}

// Hand computation for |delta| = {0, 0.5, 1, 3}, eps = 1e-4, alpha = 0.5,
// beta = 0.4: p = |delta| + eps, P(i) = sqrt(p_i) / sum sqrt(p),
// w_j = (P(0) / P(j))^0.4.
TEST(ReplayTableTest, ImportanceWeightsMatchHandComputation) {
  std::unique_ptr<ReplayTable> table = MakeTable(4);
  const float abs_td_errors[] = {0.0f, 0.5f, 1.0f, 3.0f};
  ASSERT_TRUE(table->Insert(Transitions(0, 4).View(), abs_td_errors).ok());
  const double root_p[] = {std::sqrt(0.0001), std::sqrt(0.5001), std::sqrt(1.0001),
                           std::sqrt(3.0001)};
  const double total = root_p[0] + root_p[1] + root_p[2] + root_p[3];
  Rng rng(3);
  SampledBatch batch;
  for (int round = 0; round < 16; ++round) {
    ASSERT_TRUE(table->Sample(4, 0.4, rng, &batch).ok());
    for (std::size_t j = 0; j < batch.size; ++j) {
      const std::uint64_t key = batch.keys[j];
      EXPECT_NEAR(batch.probabilities[j], root_p[key] / total, 1e-12);
      const double weight = std::pow((root_p[0] / total) / (root_p[key] / total), 0.4);
      EXPECT_NEAR(batch.importance_weights[j], weight, 1e-6);
      EXPECT_LE(batch.importance_weights[j], 1.0f);
    }
  }
  EXPECT_NEAR(table->max_priority(), 3.0001, 1e-6);
}

TEST(ReplayTableTest, AlphaZeroGivesUniformSamplingAndUnitWeights) {
  std::unique_ptr<ReplayTable> table = MakeTable(10, /*alpha=*/0.0);
  std::vector<float> abs_td_errors(10);
  for (std::size_t i = 0; i < 10; ++i) {
    abs_td_errors[i] = static_cast<float>(i * i);
  }
  ASSERT_TRUE(table->Insert(Transitions(0, 10).View(), abs_td_errors.data()).ok());
  Rng rng(4);
  SampledBatch batch;
  std::vector<std::uint64_t> counts(10, 0);
  for (int i = 0; i < 10000; ++i) {
    ASSERT_TRUE(table->Sample(7, 0.7, rng, &batch).ok());  // 7: strata straddle items
    for (std::size_t j = 0; j < batch.size; ++j) {
      ++counts[batch.keys[j]];
      ASSERT_DOUBLE_EQ(batch.probabilities[j], 0.1);
      ASSERT_EQ(batch.importance_weights[j], 1.0f);
    }
  }
  const std::vector<double> expected(10, 0.1);
  EXPECT_LT(testing::ChiSquareStatistic(counts, expected), testing::kChiSquare999Df9);
}

// With alpha = 0.5 the table as a whole samples keys with probability
// (|delta| + eps)^0.5 / sum (chi-square, 19 df, p = 1e-3).
TEST(ReplayTableTest, SampledFrequenciesFollowPrioritiesToTheAlpha) {
  constexpr std::size_t kItems = 20;
  std::unique_ptr<ReplayTable> table = MakeTable(kItems, 0.5);
  std::vector<float> abs_td_errors(kItems);
  std::vector<double> expected(kItems);
  double total = 0.0;
  for (std::size_t i = 0; i < kItems; ++i) {
    abs_td_errors[i] = 0.1f * static_cast<float>(i);
    expected[i] = std::sqrt(static_cast<double>(abs_td_errors[i]) + 1e-4);
    total += expected[i];
  }
  for (double& p : expected) {
    p /= total;
  }
  ASSERT_TRUE(table->Insert(Transitions(0, kItems).View(), abs_td_errors.data()).ok());
  Rng rng(6);
  SampledBatch batch;
  std::vector<std::uint64_t> counts(kItems, 0);
  for (int i = 0; i < 8000; ++i) {
    ASSERT_TRUE(table->Sample(16, 0.4, rng, &batch).ok());
    for (std::uint64_t key : batch.keys) {
      ++counts[key];
    }
  }
  EXPECT_LT(testing::ChiSquareStatistic(counts, expected), testing::kChiSquare999Df19);
}

TEST(ReplayTableTest, UniformSelectorGivesUnitWeights) {
  std::unique_ptr<ReplayTable> table = MakeTable(8, 0.5, SelectorKind::kUniform);
  const float abs_td_errors[] = {0, 1, 2, 3, 4, 5, 6, 100};
  ASSERT_TRUE(table->Insert(Transitions(0, 8).View(), abs_td_errors).ok());
  Rng rng(7);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(8, 1.0, rng, &batch).ok());
  for (std::size_t j = 0; j < batch.size; ++j) {
    EXPECT_DOUBLE_EQ(batch.probabilities[j], 1.0 / 8.0);
    EXPECT_EQ(batch.importance_weights[j], 1.0f);
  }
}

TEST(ReplayTableTest, NewItemsGetTheMaxPrioritySeen) {
  std::unique_ptr<ReplayTable> table = MakeTable(10, /*alpha=*/1.0);
  EXPECT_EQ(table->max_priority(), 1.0);
  ASSERT_TRUE(table->Insert(Transitions(0, 1).View(), nullptr).ok());  // p = 1
  const float abs_td_errors[] = {3.0f, 0.5f};
  ASSERT_TRUE(table->Insert(Transitions(1, 2).View(), abs_td_errors).ok());
  EXPECT_NEAR(table->max_priority(), 3.0001, 1e-9);
  ASSERT_TRUE(table->Insert(Transitions(3, 1).View(), nullptr).ok());  // p = 3.0001
  // alpha = 1: P(key) = p_key / (1 + 3.0001 + 0.5001 + 3.0001).
  const double total = 1.0 + 3.0001 + 0.5001 + 3.0001;
  Rng rng(8);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(4, 0.4, rng, &batch).ok());
  const double priority_of_key[] = {1.0, 3.0001, 0.5001, 3.0001};
  for (std::size_t j = 0; j < batch.size; ++j) {
    EXPECT_NEAR(batch.probabilities[j], priority_of_key[batch.keys[j]] / total, 1e-9);
  }
}

TEST(ReplayTableTest, UpdatePrioritiesChangesSampling) {
  std::unique_ptr<ReplayTable> table = MakeTable(4, /*alpha=*/1.0);
  ASSERT_TRUE(table->Insert(Transitions(0, 4).View(), nullptr).ok());
  const std::uint64_t keys[] = {0, 1, 2, 3};
  const float abs_td_errors[] = {0.0f, 0.0f, 0.0f, 9.0f};
  ASSERT_TRUE(table->UpdatePriorities(keys, abs_td_errors).ok());
  Rng rng(9);
  SampledBatch batch;
  int key3 = 0;
  for (int round = 0; round < 250; ++round) {
    ASSERT_TRUE(table->Sample(4, 0.4, rng, &batch).ok());
    for (std::uint64_t key : batch.keys) {
      key3 += key == 3 ? 1 : 0;
    }
  }
  EXPECT_GT(key3, 990);  // of 1000 draws; 9.0001 / 9.0004 of the mass
  EXPECT_NEAR(table->max_priority(), 9.0001, 1e-6);
}

TEST(ReplayTableTest, StalePriorityUpdatesAreIgnoredAndCounted) {
  std::unique_ptr<ReplayTable> table = MakeTable(3, /*alpha=*/1.0);
  ASSERT_TRUE(table->Insert(Transitions(0, 5).View(), nullptr).ok());  // keys 0, 1 evicted
  const std::uint64_t keys[] = {0, 4, 1};
  const float abs_td_errors[] = {50.0f, 2.0f, 70.0f};
  ASSERT_TRUE(table->UpdatePriorities(keys, abs_td_errors).ok());
  EXPECT_EQ(table->stale_updates(), 2u);
  EXPECT_NEAR(table->max_priority(), 2.0001, 1e-6);  // stale values are not taken
  Rng rng(10);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(3, 0.4, rng, &batch).ok());
  for (std::size_t j = 0; j < batch.size; ++j) {
    const double expected = (batch.keys[j] == 4 ? 2.0001 : 1.0) / 4.0001;
    EXPECT_NEAR(batch.probabilities[j], expected, 1e-9) << batch.keys[j];
  }
}

TEST(ReplayTableTest, InvalidPriorityUpdateChangesNothing) {
  std::unique_ptr<ReplayTable> table = MakeTable(4, /*alpha=*/1.0);
  ASSERT_TRUE(table->Insert(Transitions(0, 4).View(), nullptr).ok());
  const std::uint64_t keys[] = {0, 1, 2};
  const float with_nan[] = {5.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f};
  Status status = table->UpdatePriorities(keys, with_nan);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("abs_td_errors[1]"), std::string::npos) << status.message();
  const std::uint64_t unknown_keys[] = {0, 9};
  const float values[] = {5.0f, 1.0f};
  status = table->UpdatePriorities(unknown_keys, values);
  EXPECT_NE(status.message().find("keys[1] = 9"), std::string::npos) << status.message();
  EXPECT_FALSE(table->UpdatePriorities(keys, std::span<const float>(values)).ok());  // 3 vs 2
  // Key 0 kept p = 1: all four items still equally likely.
  Rng rng(11);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(4, 0.4, rng, &batch).ok());
  for (double probability : batch.probabilities) {
    EXPECT_DOUBLE_EQ(probability, 0.25);
  }
  EXPECT_EQ(table->max_priority(), 1.0);
}

TEST(ReplayTableTest, SampleFailsWithTooFewItemsOrBadArguments) {
  std::unique_ptr<ReplayTable> table = MakeTable(100);
  ASSERT_TRUE(table->Insert(Transitions(0, 10).View(), nullptr).ok());
  Rng rng(12);
  SampledBatch batch;
  const Status status = table->Sample(64, 0.4, rng, &batch);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("cannot sample 64 items from a table holding 10"),
            std::string::npos)
      << status.message();
  EXPECT_FALSE(table->Sample(0, 0.4, rng, &batch).ok());
  EXPECT_FALSE(table->Sample(5, 1.5, rng, &batch).ok());
  EXPECT_EQ(table->samples(), 0u);
}

TEST(ReplayTableTest, ReusedSampledBatchDoesNotReallocate) {
  std::unique_ptr<ReplayTable> table = MakeTable(100);
  ASSERT_TRUE(table->Insert(Transitions(0, 100).View(), nullptr).ok());
  Rng rng(13);
  SampledBatch batch;
  ASSERT_TRUE(table->Sample(64, 0.4, rng, &batch).ok());
  const float* states = batch.states.data();
  const double* probabilities = batch.probabilities.data();
  ASSERT_TRUE(table->Sample(32, 0.4, rng, &batch).ok());
  ASSERT_TRUE(table->Sample(64, 0.4, rng, &batch).ok());
  EXPECT_EQ(batch.states.data(), states);
  EXPECT_EQ(batch.probabilities.data(), probabilities);
}

TEST(ReplayTableTest, BetaScheduleGrowsLinearlyToOne) {
  EXPECT_DOUBLE_EQ(BetaAt(0.4, 1e-4, 0), 0.4);
  EXPECT_DOUBLE_EQ(BetaAt(0.4, 1e-4, 3000), 0.7);
  EXPECT_DOUBLE_EQ(BetaAt(0.4, 1e-4, 6000), 1.0);
  EXPECT_DOUBLE_EQ(BetaAt(0.4, 1e-4, 1'000'000), 1.0);
}

// One sample per insert, min size 4, error buffer 2.
std::unique_ptr<ReplayTable> MakeRateLimitedTable() {
  StatusOr<std::unique_ptr<ReplayTable>> table = ReplayTable::Create(
      MakeOptions(100), SelectorKind::kPrioritized, RateLimiter::Create(1.0, 4, 2.0).value());
  EXPECT_TRUE(table.ok());
  return std::move(table).value();
}

TEST(ReplayTableTest, TryInsertAndTrySampleFollowTheRateLimiter) {
  std::unique_ptr<ReplayTable> table = MakeRateLimitedTable();
  Rng rng(14);
  SampledBatch batch;
  EXPECT_FALSE(table->TrySample(1, 0.4, rng, &batch).value());               // warming up
  EXPECT_TRUE(table->TryInsert(Transitions(0, 4).View(), nullptr).value());  // diff 4
  EXPECT_TRUE(table->TryInsert(Transitions(4, 2).View(), nullptr).value());  // diff 6 = max
  EXPECT_FALSE(table->TryInsert(Transitions(6, 1).View(), nullptr).value());
  EXPECT_EQ(table->size(), 6u);
  EXPECT_TRUE(table->TrySample(4, 0.4, rng, &batch).value());  // diff 2 = min
  EXPECT_FALSE(table->TrySample(1, 0.4, rng, &batch).value());
  EXPECT_EQ(table->samples(), 4u);
  EXPECT_EQ(table->rate_limiter().diff(), 2.0);
  // Raw calls bypass the limiter but are still counted by it.
  ASSERT_TRUE(table->Sample(1, 0.4, rng, &batch).ok());
  EXPECT_EQ(table->rate_limiter().diff(), 1.0);
}

TEST(ReplayTableTest, WaitsTimeOutAndCloseWakesWaiters) {
  std::unique_ptr<ReplayTable> table = MakeRateLimitedTable();
  EXPECT_FALSE(table->WaitUntilCanSample(1, milliseconds(5)));
  EXPECT_TRUE(table->WaitUntilCanInsert(1, milliseconds(0)));
  std::atomic<bool> woke = false;
  std::thread waiter([&] {
    EXPECT_FALSE(table->WaitUntilCanSample(1, std::chrono::seconds(30)));
    woke = true;
  });
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_FALSE(woke);
  table->Close();
  waiter.join();  // returns long before the 30 s timeout
  EXPECT_TRUE(woke);
  EXPECT_TRUE(table->closed());
  EXPECT_FALSE(table->TryInsert(Transitions(0, 1).View(), nullptr).value());
  EXPECT_EQ(table->size(), 0u);
}

TEST(ReplayTableTest, WaitForSampleReturnsOnceEnoughItemsArrive) {
  std::unique_ptr<ReplayTable> table = MakeRateLimitedTable();
  std::thread inserter([&] {
    std::this_thread::sleep_for(milliseconds(10));
    ASSERT_TRUE(table->Insert(Transitions(0, 4).View(), nullptr).ok());
  });
  EXPECT_TRUE(table->WaitUntilCanSample(2, std::chrono::seconds(30)));
  inserter.join();
}

// An inserter and a sampler thread, each blocking on the limiter: both make
// progress, and the counts keep one sample per insert within the buffer.
TEST(ReplayTableTest, ConcurrentInsertAndSampleRespectTheLimiter) {
  constexpr std::size_t kBatch = 8;
  constexpr int kInsertBatches = 500;
  StatusOr<std::unique_ptr<ReplayTable>> created = ReplayTable::Create(
      MakeOptions(256), SelectorKind::kPrioritized, RateLimiter::Create(1.0, 64, 16.0).value());
  ASSERT_TRUE(created.ok());
  ReplayTable& table = **created;
  ASSERT_TRUE(table.rate_limiter().IsDeadlockFree(kBatch, kBatch));

  std::atomic<int> sampler_errors = 0;
  std::thread sampler([&] {
    Rng rng(15);
    SampledBatch batch;
    std::vector<float> abs_td_errors(kBatch, 0.5f);
    while (!table.closed()) {
      StatusOr<bool> sampled = table.TrySample(kBatch, 0.4, rng, &batch, milliseconds(100));
      if (!sampled.ok()) {
        ++sampler_errors;
      }
      if (!sampled.ok() || !*sampled) {
        continue;
      }
      const double diff = table.rate_limiter().diff();
      if (diff < 64.0 - 16.0) {
        ++sampler_errors;
      }
      if (!table.UpdatePriorities(batch.keys, abs_td_errors).ok()) {
        ++sampler_errors;
      }
    }
  });
  int inserted_batches = 0;
  for (std::uint64_t key = 0; inserted_batches < kInsertBatches; key += kBatch) {
    StatusOr<bool> inserted =
        table.TryInsert(Transitions(key, kBatch).View(), nullptr, std::chrono::seconds(10));
    ASSERT_TRUE(inserted.ok());
    ASSERT_TRUE(*inserted) << "inserter stalled at batch " << inserted_batches;
    ++inserted_batches;
  }
  table.Close();
  sampler.join();
  EXPECT_EQ(sampler_errors, 0);
  EXPECT_EQ(table.inserts(), kBatch * kInsertBatches);
  const RateLimiter limiter = table.rate_limiter();
  EXPECT_GE(limiter.diff(), limiter.min_diff());
  EXPECT_LE(limiter.diff(), limiter.max_diff());
  // inserts - samples = diff <= max_diff = 64 + 16.
  EXPECT_GE(table.samples(), kBatch * kInsertBatches - 64 - 16);
}

}  // namespace
}  // namespace airdrop::replay
