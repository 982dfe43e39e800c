// ReplayTable::Snapshot / Restore: a restored table is indistinguishable from
// the original (samples, priorities, keys, evictions, limiter verdicts), and
// Restore refuses anything inconsistent or incompatible, changing nothing.
#include "replay/table_snapshot.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "replay/replay_table.h"
#include "tests/replay/snapshot_testing.h"

namespace airdrop::replay {
namespace {

using testing::ExpectSameSamples;
using testing::ExpectSameSnapshot;
using testing::Fill;
using testing::kStateDim;
using testing::MakeOptions;
using testing::MakeTable;
using testing::RestoredCopy;
using testing::Transitions;

::testing::AssertionResult FailsNaming(const Status& status, const std::string& text) {
  if (status.ok()) {
    return ::testing::AssertionFailure() << "succeeded; expected an error naming " << text;
  }
  if (status.message().find(text) == std::string::npos) {
    return ::testing::AssertionFailure() << "'" << status.message() << "' does not name " << text;
  }
  return ::testing::AssertionSuccess();
}

struct SelectorCase {
  double alpha;
  SelectorKind kind;
};

class RoundTripTest : public ::testing::TestWithParam<SelectorCase> {};

// Full and wrapped (the oldest item is mid-ring), and partly filled.
TEST_P(RoundTripTest, RestoredTableSamplesUpdatesAndEvictsLikeTheOriginal) {
  for (const std::size_t inserted : {std::size_t{38}, std::size_t{6}}) {
    SCOPED_TRACE(inserted);
    std::unique_ptr<ReplayTable> original =
        MakeTable(MakeOptions(10, GetParam().alpha), GetParam().kind);
    Fill(*original, inserted, 3);
    const ReplayTableSnapshot snapshot = original->Snapshot();
    std::unique_ptr<ReplayTable> copy = RestoredCopy(snapshot, GetParam().kind);
    ExpectSameSnapshot(copy->Snapshot(), snapshot);

    ExpectSameSamples(*original, *copy, 11);
    ExpectSameSnapshot(copy->Snapshot(), original->Snapshot());

    const Transitions more(original->inserts(), 13);
    ASSERT_TRUE(original->Insert(more.View(), more.abs_td_errors.data()).ok());
    ASSERT_TRUE(copy->Insert(more.View(), more.abs_td_errors.data()).ok());
    EXPECT_EQ(copy->inserts(), inserted + 13);
    EXPECT_EQ(copy->evictions(), original->evictions());
    ExpectSameSnapshot(copy->Snapshot(), original->Snapshot());
    ExpectSameSamples(*original, *copy, 12);
  }
}

INSTANTIATE_TEST_SUITE_P(Selectors, RoundTripTest,
                         ::testing::Values(SelectorCase{0.5, SelectorKind::kPrioritized},
                                           SelectorCase{0.7, SelectorKind::kPrioritized},
                                           SelectorCase{0.0, SelectorKind::kPrioritized},
                                           SelectorCase{0.0, SelectorKind::kUniform}));

TEST(TableSnapshotTest, HoldsItemsOldestFirstWithTheirStoredPriorities) {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(4, 0.5));
  const Transitions data(0, 6);
  ASSERT_TRUE(table->Insert(data.View(), data.abs_td_errors.data()).ok());
  const ReplayTableSnapshot snapshot = table->Snapshot();
  ASSERT_TRUE(ValidateSnapshot(snapshot).ok()) << ValidateSnapshot(snapshot).message();
  EXPECT_EQ(snapshot.keys, (std::vector<std::uint64_t>{2, 3, 4, 5}));
  EXPECT_EQ(snapshot.next_key, 6u);
  EXPECT_EQ(snapshot.evictions, 2u);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t key = i + 2;
    EXPECT_EQ(snapshot.states[i * kStateDim], data.states[key * kStateDim]);
    EXPECT_EQ(snapshot.rewards[i], data.rewards[key]);
    EXPECT_EQ(snapshot.terminals[i], data.terminals[key]);
    EXPECT_EQ(snapshot.priorities[i], static_cast<double>(data.abs_td_errors[key]) + 1e-4);
  }
  EXPECT_EQ(snapshot.rate_limiter.inserts, 6u);
  EXPECT_EQ(snapshot.rate_limiter.deletes, 2u);
}

TEST(TableSnapshotTest, UniformSelectorNeedsItsSampleOrder) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, 0.0), SelectorKind::kUniform);
  Fill(*original, 25, 4);
  ReplayTableSnapshot snapshot = original->Snapshot();
  ASSERT_EQ(snapshot.selector_order.size(), 10u);
  // Without the order the distribution is the same but not the draws: the
  // round-trip test above would catch a lost order.
  snapshot.selector_order.clear();
  std::unique_ptr<ReplayTable> unordered = RestoredCopy(snapshot, SelectorKind::kUniform);
  Rng rng_a(5);
  Rng rng_b(5);
  SampledBatch a;
  SampledBatch b;
  ASSERT_TRUE(original->Sample(10, 0.4, rng_a, &a).ok());
  ASSERT_TRUE(unordered->Sample(10, 0.4, rng_b, &b).ok());
  EXPECT_NE(a.keys, b.keys);
}

TEST(TableSnapshotTest, RateLimiterVerdictsSurviveRestore) {
  const RateLimiter limiter = RateLimiter::Create(2.0, 4, 4.0).value();
  std::unique_ptr<ReplayTable> original =
      MakeTable(MakeOptions(20, 0.5), SelectorKind::kPrioritized, limiter);
  ASSERT_TRUE(original->Insert(Transitions(0, 9).View(), nullptr).ok());
  Rng rng(6);
  SampledBatch batch;
  ASSERT_TRUE(original->Sample(5, 0.4, rng, &batch).ok());
  std::unique_ptr<ReplayTable> copy =
      RestoredCopy(original->Snapshot(), SelectorKind::kPrioritized, limiter);
  EXPECT_EQ(copy->rate_limiter().diff(), original->rate_limiter().diff());
  for (std::size_t n = 1; n <= 12; ++n) {
    EXPECT_EQ(copy->WaitUntilCanInsert(n, {}), original->WaitUntilCanInsert(n, {})) << n;
    EXPECT_EQ(copy->WaitUntilCanSample(n, {}), original->WaitUntilCanSample(n, {})) << n;
  }
  for (int step = 0; step < 6; ++step) {
    const Transitions data(original->inserts(), 2);
    EXPECT_EQ(copy->TryInsert(data.View(), nullptr).value(),
              original->TryInsert(data.View(), nullptr).value());
    Rng rng_a(step);
    Rng rng_b(step);
    EXPECT_EQ(copy->TrySample(3, 0.4, rng_b, &batch).value(),
              original->TrySample(3, 0.4, rng_a, &batch).value());
  }
}

TEST(TableSnapshotTest, RestoreIntoNonEmptyTableFails) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, 0.5));
  Fill(*original, 12, 7);
  std::unique_ptr<ReplayTable> used = MakeTable(MakeOptions(10, 0.5));
  ASSERT_TRUE(used->Insert(Transitions(0, 1).View(), nullptr).ok());
  EXPECT_TRUE(FailsNaming(used->Restore(original->Snapshot()), "must be fresh"));
  EXPECT_EQ(used->inserts(), 1u);

  std::unique_ptr<ReplayTable> restored =
      RestoredCopy(original->Snapshot(), SelectorKind::kPrioritized);
  EXPECT_TRUE(FailsNaming(restored->Restore(original->Snapshot()), "must be fresh"));
}

TEST(TableSnapshotTest, RestoreWithMismatchedOptionsNamesTheField) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, 0.5));
  Fill(*original, 12, 8);
  const ReplayTableSnapshot snapshot = original->Snapshot();
  struct Case {
    ReplayTableOptions options;
    const char* field = nullptr;
  };
  ReplayTableOptions wider = MakeOptions(10, 0.5);
  wider.state_dim = 4;
  ReplayTableOptions two_actions = MakeOptions(10, 0.5);
  two_actions.action_dim = 2;
  ReplayTableOptions other_eps = MakeOptions(10, 0.5);
  other_eps.priority_eps = 1e-3;
  const Case cases[] = {{MakeOptions(11, 0.5), "options.capacity"},
                        {MakeOptions(10, 0.6), "options.alpha"},
                        {wider, "options.state_dim"},
                        {two_actions, "options.action_dim"},
                        {other_eps, "options.priority_eps"}};
  for (const Case& c : cases) {
    std::unique_ptr<ReplayTable> table = MakeTable(c.options);
    EXPECT_TRUE(FailsNaming(table->Restore(snapshot), c.field));
    EXPECT_EQ(table->size(), 0u);
  }
}

TEST(TableSnapshotTest, RestoreWithMismatchedRateLimiterNamesTheField) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, 0.5));
  Fill(*original, 12, 9);
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(10, 0.5), SelectorKind::kPrioritized,
                                                 RateLimiter::Create(2.0, 1, 1e12).value());
  EXPECT_TRUE(FailsNaming(table->Restore(original->Snapshot()), "samples_per_insert"));
}

TEST(TableSnapshotTest, RestoreRejectsInconsistentSnapshotsAndChangesNothing) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, 0.5));
  Fill(*original, 23, 10);
  const ReplayTableSnapshot good = original->Snapshot();
  struct Case {
    void (*corrupt)(ReplayTableSnapshot*);
    const char* message;
  };
  const Case cases[] = {
      {[](ReplayTableSnapshot* s) { s->priorities[3] = std::nan(""); }, "priorities[3]"},
      {[](ReplayTableSnapshot* s) { s->priorities[0] = 0.0; }, "priorities[0]"},
      {[](ReplayTableSnapshot* s) { s->priorities[1] = s->max_priority * 2; }, "max_priority"},
      {[](ReplayTableSnapshot* s) { s->terminals[4] = 2; }, "terminals[4]"},
      {[](ReplayTableSnapshot* s) { s->next_states[5] = std::numeric_limits<float>::infinity(); },
       "next_states[5]"},
      {[](ReplayTableSnapshot* s) { s->keys[2] += 1; }, "keys[2]"},
      {[](ReplayTableSnapshot* s) { s->rewards.pop_back(); }, "snapshot.rewards"},
      {[](ReplayTableSnapshot* s) { s->options.capacity = 8; }, "more than its capacity"},
      {[](ReplayTableSnapshot* s) { s->evictions += 1; }, "evictions"},
      {[](ReplayTableSnapshot* s) { s->rate_limiter.samples += 1; }, "rate_limiter.samples"},
      {[](ReplayTableSnapshot* s) { s->selector_order = {0, 1, 2, 3, 4, 5, 6, 7, 8, 8}; },
       "selector_order[9]"},
  };
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(10, 0.5));
  for (const Case& c : cases) {
    ReplayTableSnapshot bad = good;
    c.corrupt(&bad);
    EXPECT_TRUE(FailsNaming(table->Restore(bad), c.message));
    EXPECT_EQ(table->size(), 0u);
  }
  EXPECT_TRUE(table->Restore(good).ok());
}

TEST(TableSnapshotTest, SnapshotIsConsistentDuringConcurrentInserts) {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(64, 0.5));
  std::atomic<bool> stop{false};
  std::thread inserter([&] {
    while (!stop.load()) {
      const Transitions data(table->inserts(), 3);
      ASSERT_TRUE(table->Insert(data.View(), data.abs_td_errors.data()).ok());
    }
  });
  for (int i = 0; i < 200; ++i) {
    const ReplayTableSnapshot snapshot = table->Snapshot();
    ASSERT_TRUE(ValidateSnapshot(snapshot).ok()) << ValidateSnapshot(snapshot).message();
    for (std::size_t j = 0; j < snapshot.size(); ++j) {
      ASSERT_EQ(snapshot.rewards[j], 2.0f * static_cast<float>(snapshot.keys[j]));
    }
  }
  stop.store(true);
  inserter.join();
}

}  // namespace
}  // namespace airdrop::replay
