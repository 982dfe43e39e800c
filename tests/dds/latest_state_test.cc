// The "latest_state" profile: a reader that joins after the writer published
// several versions gets the newest one, and only that one.
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "tests/dds/test_util.h"

namespace airdrop::dds {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

msg::ActorWeights MakeWeights(unsigned long long version) {
  msg::ActorWeights weights;
  weights.version(version);
  weights.task(2);
  weights.layer_sizes({3, 64, 64, 1});
  weights.activations({1, 1, 2});
  // 3*64+64 + 64*64+64 + 64*1+1 parameters, enough to need fragments over UDP.
  weights.params().assign(4481, static_cast<float>(version));
  return weights;
}

TEST(LatestState, LateReaderGetsOnlyTheNewestWeights) {
  const testing::TestDomain domain(2);
  Participant learner(domain.id(), "learner");
  WeightsWriter writer(learner, kWeights);
  for (unsigned long long version = 1; version <= 5; ++version) {
    ASSERT_TRUE(writer.Write(MakeWeights(version)));
  }

  Participant late_actor(domain.id(), "late-actor");
  WeightsReader reader(late_actor, kWeights);
  std::vector<msg::ActorWeights> received;
  const auto deadline = std::chrono::steady_clock::now() + seconds(10);
  while (received.empty() && std::chrono::steady_clock::now() < deadline) {
    if (reader.Wait(seconds(1))) {
      reader.Take(received, 16);
    }
  }
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].version(), 5u);
  EXPECT_EQ(received[0].params().size(), 4481u);
  EXPECT_EQ(received[0].params().back(), 5.0f);
  // Nothing older trails behind it.
  EXPECT_FALSE(reader.Wait(milliseconds(300)));
}

TEST(LatestState, ReaderWakeInterruptsWait) {
  const testing::TestDomain domain(3);
  Participant participant(domain.id(), "waker");
  ControlReader reader(participant, kControl);
  const auto start = std::chrono::steady_clock::now();
  reader.Wake();
  EXPECT_FALSE(reader.Wait(seconds(5)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, seconds(1));
}

}  // namespace
}  // namespace airdrop::dds
