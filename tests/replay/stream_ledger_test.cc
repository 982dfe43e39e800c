#include "replay/stream_ledger.h"

#include <gtest/gtest.h>

namespace airdrop::replay {
namespace {

using Code = StreamVerdict::Code;

constexpr uint64_t kActor1 = 0xA1, kActor1Restarted = 0xA2, kActor2 = 0xB1;

BatchHeader Batch(uint64_t incarnation, uint64_t sequence, uint64_t first, uint64_t count,
                  const std::string& actor = "actor-1") {
  return BatchHeader{actor, incarnation, sequence, first, count};
}

// Admits and stores a batch, as the service does with a good one.
StreamVerdict Store(StreamLedger& ledger, const BatchHeader& batch) {
  const StreamVerdict v = ledger.Admit(batch);
  if (v.admitted()) ledger.Record(batch, BatchOutcome::kStored);
  return v;
}

StreamPosition PositionOf(const StreamLedger& ledger, const std::string& actor,
                          uint64_t incarnation) {
  const auto it = ledger.state().find(StreamLedger::StreamKey(actor, incarnation));
  return it == ledger.state().end() ? StreamPosition{} : it->second;
}

// A ledger restored from a checkpoint that holds actor-1's stream up to
// transition `next` (batches 0 .. next/32 - 1 of 32).
StreamLedger RestoredAt(uint64_t next, double max_stream_gap = 1e7) {
  StreamLedger ledger(StreamLedgerOptions{max_stream_gap});
  ledger.Restore({{StreamLedger::StreamKey("actor-1", kActor1), {next / 32, next, next}}});
  return ledger;
}

TEST(StreamLedgerTest, KeysAStreamByActorAndIncarnation) {
  EXPECT_EQ(StreamLedger::StreamKey("actor-1", 0xab), "actor-1/00000000000000ab");
  EXPECT_EQ(StreamLedger::StreamKey("actor-12", 0xfedcba9876543210), "actor-12/fedcba9876543210");
}

TEST(StreamLedgerTest, VerdictTextsAreTheReportKeys) {
  EXPECT_STREQ(VerdictText(Code::kOverlap), "overlaps what the stream holds");
  EXPECT_STREQ(VerdictText(Code::kGap), "far from the stream's expected next transition");
  EXPECT_STREQ(VerdictText(Code::kBeyondMaxStreamGap),
               "farther than replay.max_stream_gap from the stream's checkpoint");
  EXPECT_STREQ(kLostWithRestart, "lost with a replay restart");
}

TEST(StreamLedgerTest, StoresANewStreamsFirstBatchAtTransitionZero) {
  StreamLedger ledger({});
  const StreamVerdict v = Store(ledger, Batch(kActor1, 0, 0, 32));
  EXPECT_EQ(v.code, Code::kStore);
  EXPECT_TRUE(v.admitted());
  EXPECT_EQ(v.expected, 0u);
  EXPECT_EQ(v.lost, 0u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{1, 32, 32}));
}

TEST(StreamLedgerTest, StoresTheNextBatchInSequence) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  const StreamVerdict v = Store(ledger, Batch(kActor1, 1, 32, 16));
  EXPECT_EQ(v.code, Code::kStore);
  EXPECT_EQ(v.expected, 32u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{2, 48, 48}));
}

TEST(StreamLedgerTest, RestartedActorIsANewStreamNotADuplicateOfItsPredecessor) {
  StreamLedger ledger({});
  for (uint64_t i = 0; i < 4; ++i) Store(ledger, Batch(kActor1, i, 32 * i, 32));
  // Same name, new incarnation: its stream starts at 0 again.
  const StreamVerdict v = Store(ledger, Batch(kActor1Restarted, 0, 0, 32));
  EXPECT_EQ(v.code, Code::kStore);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{4, 128, 128}));
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1Restarted), (StreamPosition{1, 32, 32}));
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor1, 128}, {kActor1Restarted, 32}}));
}

TEST(StreamLedgerTest, IgnoresABatchItHoldsAndAcknowledgesItAgain) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  Store(ledger, Batch(kActor1, 1, 32, 32));
  const StreamVerdict v = ledger.Admit(Batch(kActor1, 0, 0, 32));
  EXPECT_EQ(v.code, Code::kDuplicate);
  EXPECT_FALSE(v.admitted());
  EXPECT_FALSE(v.rejected());
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{2, 64, 64}));
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor1, 64}}));
}

TEST(StreamLedgerTest, RejectsABatchThatOverlapsTheStreamWithoutMovingIt) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  const StreamVerdict v = ledger.Admit(Batch(kActor1, 1, 16, 32));
  EXPECT_EQ(v.code, Code::kOverlap);
  EXPECT_TRUE(v.rejected());
  EXPECT_EQ(v.expected, 32u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{1, 32, 32}));
  EXPECT_EQ(Store(ledger, Batch(kActor1, 1, 32, 32)).code, Code::kStore)
      << "the stream still expects transition 32";
}

TEST(StreamLedgerTest, RejectsAGapWithinOneReplayIncarnation) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  const StreamVerdict v = ledger.Admit(Batch(kActor1, 2, 64, 32));
  EXPECT_EQ(v.code, Code::kGap);
  EXPECT_TRUE(v.rejected());
  EXPECT_EQ(v.lost, 0u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{1, 32, 32}));
}

TEST(StreamLedgerTest, RejectsANewStreamThatStartsAheadWithoutARestart) {
  StreamLedger ledger({});
  const StreamVerdict v = ledger.Admit(Batch(kActor2, 5, 1000000, 32, "actor-2"));
  EXPECT_EQ(v.code, Code::kGap);
  EXPECT_TRUE(ledger.state().empty()) << "a rejected stream is not created";
  EXPECT_TRUE(ledger.Acks(16).empty());
}

TEST(StreamLedgerTest, FirstBatchAfterAReplayRestartSkipsAheadAndCountsTheGapAsLost) {
  StreamLedger ledger = RestoredAt(64);
  const StreamVerdict v = Store(ledger, Batch(kActor1, 5, 160, 32));
  EXPECT_EQ(v.code, Code::kStoreAfterRestart);
  EXPECT_TRUE(v.admitted());
  EXPECT_EQ(v.expected, 64u);
  EXPECT_EQ(v.lost, 96u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{6, 192, 64 + 32}));
}

TEST(StreamLedgerTest, OnlyTheFirstBatchAfterARestartMaySkipAhead) {
  StreamLedger ledger = RestoredAt(64);
  Store(ledger, Batch(kActor1, 2, 64, 32));
  EXPECT_EQ(ledger.Admit(Batch(kActor1, 4, 160, 32)).code, Code::kGap);
}

TEST(StreamLedgerTest, RejectsASkipBeyondMaxStreamGapAfterARestart) {
  StreamLedger ledger = RestoredAt(64, /*max_stream_gap=*/1000);
  const StreamVerdict v = ledger.Admit(Batch(kActor1, 99, 64 + 1001, 32));
  EXPECT_EQ(v.code, Code::kBeyondMaxStreamGap);
  EXPECT_TRUE(v.rejected());
  EXPECT_EQ(v.lost, 0u);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{2, 64, 64}));
  EXPECT_EQ(ledger.Admit(Batch(kActor1, 99, 64 + 1000, 32)).code, Code::kStoreAfterRestart)
      << "exactly max_stream_gap ahead is allowed";
}

TEST(StreamLedgerTest, NewStreamAfterARestartMaySkipAheadToo) {
  // An actor incarnation whose every batch the earlier replay took after its
  // last checkpoint.
  StreamLedger ledger = RestoredAt(64);
  const StreamVerdict v = Store(ledger, Batch(kActor2, 3, 96, 32, "actor-2"));
  EXPECT_EQ(v.code, Code::kStoreAfterRestart);
  EXPECT_EQ(v.lost, 96u);
}

TEST(StreamLedgerTest, ReSentBatchesAfterARestartAreDuplicatesNotStoredTwice) {
  // The checkpoint holds 96 transitions; the actor re-sends its window
  // [64, 160) in batches of 32.
  StreamLedger ledger = RestoredAt(96);
  EXPECT_TRUE(ledger.Acks(16).empty()) << "a restored stream is acknowledged once heard of";
  EXPECT_EQ(ledger.Admit(Batch(kActor1, 2, 64, 32)).code, Code::kDuplicate);
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor1, 96}}));
  EXPECT_EQ(Store(ledger, Batch(kActor1, 3, 96, 32)).code, Code::kStore);
  EXPECT_EQ(Store(ledger, Batch(kActor1, 4, 128, 32)).code, Code::kStore);
  EXPECT_EQ(ledger.Admit(Batch(kActor1, 3, 96, 32)).code, Code::kDuplicate)
      << "sent a second time while the acks were in flight";
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{5, 160, 160}));
  EXPECT_EQ(ledger.count(Code::kDuplicate), 2u);
}

TEST(StreamLedgerTest, BatchRejectedForItsContentAdvancesTheStreamAndIsAcknowledged) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  const BatchHeader bad = Batch(kActor1, 1, 32, 32);
  ASSERT_EQ(ledger.Admit(bad).code, Code::kStore);
  ledger.Record(bad, BatchOutcome::kRejectedForContent);
  EXPECT_EQ(PositionOf(ledger, "actor-1", kActor1), (StreamPosition{2, 64, 32}))
      << "moved past the batch, nothing stored from it";
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor1, 64}}));
  EXPECT_EQ(Store(ledger, Batch(kActor1, 2, 64, 32)).code, Code::kStore)
      << "the next batch is not a gap";
}

TEST(StreamLedgerTest, StreamOfARejectedFirstBatchIsAcknowledged) {
  StreamLedger ledger({});
  const BatchHeader bad = Batch(kActor1, 0, 0, 8);
  ASSERT_EQ(ledger.Admit(bad).code, Code::kStore);
  ledger.Record(bad, BatchOutcome::kRejectedForContent);
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor1, 8}}));
}

TEST(StreamLedgerTest, CheckpointRestoresEveryStream) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  Store(ledger, Batch(kActor1, 1, 32, 32));
  Store(ledger, Batch(kActor2, 0, 0, 8, "actor-2"));
  const BatchHeader bad = Batch(kActor2, 1, 8, 8, "actor-2");
  ledger.Admit(bad);
  ledger.Record(bad, BatchOutcome::kRejectedForContent);
  const StreamLedger::State checkpoint = ledger.state();

  StreamLedger restored({});
  restored.Restore(checkpoint);
  EXPECT_EQ(restored.state(), ledger.state());
  EXPECT_EQ(restored.Admit(Batch(kActor1, 0, 0, 32)).code, Code::kDuplicate);
  EXPECT_EQ(Store(restored, Batch(kActor1, 2, 64, 32)).code, Code::kStore);
  EXPECT_EQ(PositionOf(restored, "actor-2", kActor2), (StreamPosition{2, 16, 8}));
}

TEST(StreamLedgerTest, AcknowledgesOnlyStreamsThisIncarnationTookABatchOf) {
  StreamLedger ledger = RestoredAt(64);
  Store(ledger, Batch(kActor2, 0, 0, 8, "actor-2"));
  EXPECT_EQ(ledger.Acks(16), (std::vector<StreamAck>{{kActor2, 8}}))
      << "actor-1's restored stream is not heard of yet";
}

TEST(StreamLedgerTest, AcknowledgesAtMostMaxStreams) {
  StreamLedger ledger({});
  for (uint64_t i = 0; i < 5; ++i) Store(ledger, Batch(0x10 + i, 0, 0, 4));
  const std::vector<StreamAck> acks = ledger.Acks(3);
  EXPECT_EQ(acks, (std::vector<StreamAck>{{0x10, 4}, {0x11, 4}, {0x12, 4}}));
}

TEST(StreamLedgerTest, CountsVerdictsByCode) {
  StreamLedger ledger({});
  Store(ledger, Batch(kActor1, 0, 0, 32));
  ledger.Admit(Batch(kActor1, 1, 16, 32));
  ledger.Admit(Batch(kActor1, 1, 16, 32));
  ledger.Admit(Batch(kActor1, 3, 96, 32));
  EXPECT_EQ(ledger.count(Code::kStore), 1u);
  EXPECT_EQ(ledger.count(Code::kOverlap), 2u);
  EXPECT_EQ(ledger.count(Code::kGap), 1u);
  EXPECT_EQ(ledger.count(Code::kDuplicate), 0u);
}

}  // namespace
}  // namespace airdrop::replay
