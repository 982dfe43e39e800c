// The codes of the replay core's errors where their kind matters: bad input
// is kInvalidArgument, sampling more than the table holds kOutOfRange,
// restoring into a used table kFailedPrecondition, and a damaged replay
// checkpoint kDataLoss (another format version: kFailedPrecondition).
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "common/base/random.h"
#include "replay/replay_table.h"
#include "replay/table_checkpoint.h"
#include "replay/table_snapshot.h"
#include "tests/replay/snapshot_testing.h"

namespace airdrop::replay {
namespace {

using testing::Fill;
using testing::MakeOptions;
using testing::MakeTable;
using testing::Transitions;

TEST(ReplayStatusCodes, ABatchWithANanIsInvalidArgument) {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(8, 0.5));
  Transitions data(0, 2);
  data.rewards[1] = std::numeric_limits<float>::quiet_NaN();
  const Status s = table->Insert(data.View(), nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
}

TEST(ReplayStatusCodes, SamplingMoreThanTheTableHoldsIsOutOfRange) {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(8, 0.5));
  const Transitions data(0, 2);
  ASSERT_TRUE(table->Insert(data.View(), nullptr).ok());
  Rng rng(1);
  SampledBatch out;
  const Status s = table->Sample(3, 0.4, rng, &out);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange) << s.message();
  EXPECT_TRUE(table->Sample(2, 0.4, rng, &out).ok());
}

TEST(ReplayStatusCodes, RestoringIntoAUsedTableIsAFailedPrecondition) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(8, 0.5));
  Fill(*original, 5, 1);
  std::unique_ptr<ReplayTable> used = MakeTable(MakeOptions(8, 0.5));
  Fill(*used, 1, 2);
  const Status s = used->Restore(original->Snapshot());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.message();
}

TEST(ReplayStatusCodes, AnInvalidSnapshotIsInvalidArgumentWithItsContext) {
  std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(8, 0.5));
  Fill(*original, 5, 1);
  ReplayTableSnapshot snapshot = original->Snapshot();
  snapshot.priorities[0] = -1.0;
  const Status s = MakeTable(MakeOptions(8, 0.5))->Restore(snapshot);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
  EXPECT_EQ(s.message().rfind("replay.Restore: snapshot.priorities[0]", 0), 0U) << s.message();
}

model::ReplayTableState State() {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(8, 0.5));
  Fill(*table, 11, 1);
  model::ReplayTableState state;
  ToProto(table->Snapshot(), &state);
  return state;
}

TEST(ReplayStatusCodes, ADamagedCheckpointIsDataLoss) {
  model::ReplayTableState missing = State();
  missing.clear_next_key();
  EXPECT_EQ(FromProto(missing).status().code(), StatusCode::kDataLoss);

  model::ReplayTableState short_rewards = State();
  short_rewards.mutable_rewards()->RemoveLast();
  EXPECT_EQ(FromProto(short_rewards).status().code(), StatusCode::kDataLoss);

  model::ReplayTableState broken = State();
  broken.set_max_priority(std::numeric_limits<double>::quiet_NaN());
  const auto s = FromProto(broken);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kDataLoss) << s.status().message();
  EXPECT_EQ(s.status().message().rfind("replay checkpoint: ", 0), 0U) << s.status().message();
}

TEST(ReplayStatusCodes, AnotherCheckpointFormatIsAFailedPrecondition) {
  model::ReplayTableState state = State();
  state.set_format_version(kReplayStateFormatVersion + 1);
  EXPECT_EQ(FromProto(state).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace airdrop::replay
