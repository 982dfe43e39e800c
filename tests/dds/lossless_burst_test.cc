// The "transitions" profile under a burst, used as the actors use it: the
// writer is KEEP_LAST 64 and never blocks (so no reader outside the run can
// stall it), and the actor keeps at most 32 batches unacknowledged (its
// window on airdrop/acks; here the writer's own acknowledgements stand in,
// which come no later). Batches written as fast as that allows reach a
// reader in another process exactly once and in order per writer.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "tests/dds/test_util.h"

namespace airdrop::dds {
namespace {

using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kTransitionsPerBatch = 64;
constexpr std::size_t kStateDim = 3;
constexpr std::size_t kActionDim = 1;

msg::TransitionBatch MakeBatch(const std::string& actor_id, std::uint32_t actor_index) {
  msg::TransitionBatch batch;
  batch.actor_id(actor_id);
  batch.actor_index(actor_index);
  batch.task(2);
  batch.state_dim(static_cast<std::uint32_t>(kStateDim));
  batch.count(static_cast<std::uint32_t>(kTransitionsPerBatch));
  batch.states().assign(kTransitionsPerBatch * kStateDim, 0.5f);
  batch.actions().assign(kTransitionsPerBatch * kActionDim, 0.25f);
  batch.rewards().assign(kTransitionsPerBatch, -1.0f);
  batch.next_states().assign(kTransitionsPerBatch * kStateDim, 0.5f);
  batch.terminals().assign(kTransitionsPerBatch, 0);
  return batch;
}

// Publishes `batches` batches numbered 0.. (contents as burst_reader_main.cc
// checks them), retrying every write that meets back-pressure. Returns the
// number of retries, or -1 if it could not finish in time.
constexpr std::uint64_t kWindow = 32;  // actor/actor_app.cc

long long PublishBurst(TransitionWriter& writer, msg::TransitionBatch& batch, std::uint64_t batches,
                       Clock::time_point give_up) {
  long long retries = 0;
  for (std::uint64_t sequence = 0; sequence < batches; ++sequence) {
    if (sequence % kWindow == 0 && sequence > 0 && !writer.WaitForAcknowledgments(seconds(10))) {
      return -1;
    }
    batch.sequence_number(sequence);
    const float base = static_cast<float>(sequence % 1000);
    batch.states().front() = base;
    batch.next_states().back() = base + 1.0f;
    while (!writer.Write(batch)) {
      ++retries;
      if (Clock::now() > give_up) {
        return -1;
      }
    }
  }
  return retries;
}

TEST(LosslessBurst, EveryBatchArrivesOnceAndInOrderInAnotherProcess) {
  constexpr std::uint64_t kBatches = 20000;
  const testing::TestDomain domain(0);
  testing::Subprocess reader_process(
      {AIRDROP_BURST_READER_PATH, domain.str(), "1", std::to_string(kBatches)});

  Participant participant(domain.id(), "burst-writer");
  TransitionWriter writer(participant, kTransitions);
  ASSERT_TRUE(writer.WaitForMatch(1, seconds(10))) << "the reader process never matched";

  msg::TransitionBatch batch = MakeBatch("actor-0", 0);
  const Clock::time_point start = Clock::now();
  const long long retries = PublishBurst(writer, batch, kBatches, start + seconds(20));
  const double write_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_GE(retries, 0) << "writer still back-pressured or unacknowledged after 20 s";

  const auto exit_code = reader_process.Finish(std::chrono::seconds(20));
  ASSERT_TRUE(exit_code.has_value()) << "reader did not finish: " << reader_process.stdout_text();
  EXPECT_EQ(*exit_code, 0) << reader_process.stdout_text() << reader_process.stderr_text();
  EXPECT_NE(reader_process.stdout_text().find("received=20000 "), std::string::npos)
      << reader_process.stdout_text();

  const double rate = static_cast<double>(kBatches * kTransitionsPerBatch) / write_seconds;
  std::printf(
      "[ burst    ] wrote %llu batches x %zu transitions in %.3f s = %.0f transitions/s, "
      "%lld back-pressure retries\n[ burst    ] reader: %s",
      static_cast<unsigned long long>(kBatches), kTransitionsPerBatch, write_seconds, rate, retries,
      reader_process.stdout_text().c_str());
  ::testing::Test::RecordProperty("transitions_per_s",
                                  std::to_string(static_cast<long long>(rate)));
  ::testing::Test::RecordProperty("back_pressure_retries", std::to_string(retries));
}

TEST(LosslessBurst, TwoWritersAreEachInOrder) {
  constexpr std::uint64_t kBatchesPerWriter = 5000;
  const testing::TestDomain domain(1);
  testing::Subprocess reader_process(
      {AIRDROP_BURST_READER_PATH, domain.str(), "2", std::to_string(kBatchesPerWriter)});

  Participant participant(domain.id(), "burst-writers");
  TransitionWriter writer_a(participant, kTransitions);
  TransitionWriter writer_b(participant, kTransitions);
  ASSERT_TRUE(writer_a.WaitForMatch(1, seconds(10)));
  ASSERT_TRUE(writer_b.WaitForMatch(1, seconds(10)));

  const Clock::time_point give_up = Clock::now() + seconds(20);
  long long retries_a = 0;
  long long retries_b = 0;
  std::thread thread_a([&] {
    msg::TransitionBatch batch = MakeBatch("actor-0", 0);
    retries_a = PublishBurst(writer_a, batch, kBatchesPerWriter, give_up);
  });
  std::thread thread_b([&] {
    msg::TransitionBatch batch = MakeBatch("actor-1", 1);
    retries_b = PublishBurst(writer_b, batch, kBatchesPerWriter, give_up);
  });
  thread_a.join();
  thread_b.join();
  ASSERT_GE(retries_a, 0);
  ASSERT_GE(retries_b, 0);

  const auto exit_code = reader_process.Finish(std::chrono::seconds(20));
  ASSERT_TRUE(exit_code.has_value()) << "reader did not finish: " << reader_process.stdout_text();
  EXPECT_EQ(*exit_code, 0) << reader_process.stdout_text() << reader_process.stderr_text();
}

}  // namespace
}  // namespace airdrop::dds
