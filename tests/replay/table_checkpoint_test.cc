// ToProto / FromProto: a snapshot survives serialisation bit for bit, and a
// corrupt or incomplete ReplayTableState is refused with a Status naming the
// field.
#include "replay/table_checkpoint.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "replay/replay_table.h"
#include "tests/replay/snapshot_testing.h"

namespace airdrop::replay {
namespace {

using testing::ExpectSameSamples;
using testing::ExpectSameSnapshot;
using testing::Fill;
using testing::MakeOptions;
using testing::MakeTable;
using testing::RestoredCopy;

// The state of a full, wrapped table of capacity 10, serialised and parsed.
model::ReplayTableState SerialisedState(SelectorKind kind = SelectorKind::kPrioritized,
                                        double alpha = 0.5) {
  std::unique_ptr<ReplayTable> table = MakeTable(MakeOptions(10, alpha), kind);
  Fill(*table, 27, 1);
  model::ReplayTableState state;
  ToProto(table->Snapshot(), &state);
  std::string bytes;
  EXPECT_TRUE(state.SerializeToString(&bytes));
  model::ReplayTableState parsed;
  EXPECT_TRUE(parsed.ParseFromString(bytes));
  return parsed;
}

void ExpectRejected(const model::ReplayTableState& state, const std::string& text) {
  StatusOr<ReplayTableSnapshot> snapshot = FromProto(state);
  ASSERT_FALSE(snapshot.ok()) << "expected an error naming " << text;
  EXPECT_NE(snapshot.status().message().find(text), std::string::npos)
      << snapshot.status().message();
}

TEST(TableCheckpointTest, SerialisedTableRestoresIdentically) {
  for (const SelectorKind kind : {SelectorKind::kPrioritized, SelectorKind::kUniform}) {
    const double alpha = kind == SelectorKind::kUniform ? 0.0 : 0.5;
    std::unique_ptr<ReplayTable> original = MakeTable(MakeOptions(10, alpha), kind);
    Fill(*original, 27, 1);
    model::ReplayTableState state;
    ToProto(original->Snapshot(), &state);
    std::string bytes;
    ASSERT_TRUE(state.SerializeToString(&bytes));
    model::ReplayTableState parsed;
    ASSERT_TRUE(parsed.ParseFromString(bytes));
    StatusOr<ReplayTableSnapshot> snapshot = FromProto(parsed);
    ASSERT_TRUE(snapshot.ok()) << snapshot.status().message();
    ExpectSameSnapshot(*snapshot, original->Snapshot());

    std::unique_ptr<ReplayTable> copy = RestoredCopy(*snapshot, kind);
    ExpectSameSamples(*original, *copy, 2);
    ExpectSameSnapshot(copy->Snapshot(), original->Snapshot());
  }
}

TEST(TableCheckpointTest, EmptyTableRoundTrips) {
  std::unique_ptr<ReplayTable> empty = MakeTable(MakeOptions(10, 0.5));
  model::ReplayTableState state;
  ToProto(empty->Snapshot(), &state);
  StatusOr<ReplayTableSnapshot> snapshot = FromProto(state);
  ASSERT_TRUE(snapshot.ok()) << snapshot.status().message();
  EXPECT_EQ(snapshot->size(), 0u);
  EXPECT_TRUE(MakeTable(MakeOptions(10, 0.5))->Restore(*snapshot).ok());
}

TEST(TableCheckpointTest, RejectsWrongArrayLengths) {
  model::ReplayTableState state = SerialisedState();
  state.mutable_states()->RemoveLast();
  ExpectRejected(state, "states holds 29 values, expected 30");

  state = SerialisedState();
  state.mutable_terminals()->push_back('\0');
  ExpectRejected(state, "terminals");

  state = SerialisedState();
  state.add_priorities(1.0);
  ExpectRejected(state, "priorities holds 11");

  state = SerialisedState(SelectorKind::kUniform, 0.0);
  state.mutable_selector_order()->RemoveLast();
  ExpectRejected(state, "selector_order");
}

TEST(TableCheckpointTest, RejectsNanPriority) {
  model::ReplayTableState state = SerialisedState();
  state.set_priorities(4, std::numeric_limits<double>::quiet_NaN());
  ExpectRejected(state, "priorities[4] must be finite");
}

TEST(TableCheckpointTest, RejectsNonConsecutiveKeys) {
  model::ReplayTableState state = SerialisedState();
  state.set_keys(6, state.keys(6) + 3);
  ExpectRejected(state, "keys[6]");
}

TEST(TableCheckpointTest, RejectsNonBinaryTerminal) {
  model::ReplayTableState state = SerialisedState();
  (*state.mutable_terminals())[2] = 7;
  ExpectRejected(state, "terminals[2]");
}

TEST(TableCheckpointTest, RejectsMissingFieldsAndOtherFormatVersions) {
  model::ReplayTableState state = SerialisedState();
  state.clear_format_version();
  ExpectRejected(state, "format_version is missing");

  state = SerialisedState();
  state.set_format_version(2);
  ExpectRejected(state, "format_version is 2");

  state = SerialisedState();
  state.mutable_rate_limiter()->clear_deletes();
  ExpectRejected(state, "rate_limiter.deletes is missing");

  state = SerialisedState();
  state.mutable_options()->clear_state_dim();
  ExpectRejected(state, "options.state_dim is missing");
}

}  // namespace
}  // namespace airdrop::replay
