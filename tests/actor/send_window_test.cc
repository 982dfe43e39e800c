#include "actor/send_window.h"

#include <gtest/gtest.h>

#include <string>

namespace airdrop {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr uint64_t kMe = 0x1111, kMyPredecessor = 0x2222;
constexpr uint64_t kReplay = 0xAAAA, kRestartedReplay = 0xBBBB;
const Clock::time_point t0 = Clock::time_point{} + seconds(100);

// A window of batches named by their first transition, 10 transitions each.
class SendWindowTest : public ::testing::Test {
 protected:
  void Send(int batches, Clock::time_point now = t0) {
    for (int i = 0; i < batches; ++i) {
      window_.Push(sent_, 10, "batch@" + std::to_string(sent_), now);
      sent_ += 10;
    }
  }
  void Ack(uint64_t consumer, std::vector<uint64_t> producers, std::vector<uint64_t> next,
           Clock::time_point now = t0) {
    window_.TakeAck(AckPositions{consumer, producers, next}, now);
  }

  SendWindow<std::string> window_{4, kMe, t0};
  uint64_t sent_ = 0;
};

TEST(WindowCapacityTest, HoldsAbout32LearnerBatchesFromTwoTo32Messages) {
  EXPECT_EQ(WindowCapacity(256, 1024), 8u);
  EXPECT_EQ(WindowCapacity(256, 64), 32u);
  EXPECT_EQ(WindowCapacity(1, 1024), 2u);
}

TEST_F(SendWindowTest, PopsWhatAnAckCovers) {
  Send(3);
  Ack(kReplay, {kMe}, {20});
  EXPECT_EQ(window_.size(), 1u);
  EXPECT_EQ(window_.acked(), 20u);
  EXPECT_EQ(window_.Resend(t0), std::vector<std::string>{"batch@20"});
}

TEST_F(SendWindowTest, KeepsABatchAnAckCoversOnlyInPart) {
  Send(2);
  Ack(kReplay, {kMe}, {15});
  EXPECT_EQ(window_.size(), 1u);
  EXPECT_EQ(window_.Resend(t0), std::vector<std::string>{"batch@10"});
}

TEST_F(SendWindowTest, NeverPopsOnAnotherProducersAck) {
  Send(3);
  Ack(kReplay, {kMyPredecessor}, {30});
  EXPECT_EQ(window_.size(), 3u);
  EXPECT_EQ(window_.acked(), 0u);
  Ack(kReplay, {kMyPredecessor, kMe}, {1000, 10});
  EXPECT_EQ(window_.size(), 2u) << "only this producer's position counts";
}

TEST_F(SendWindowTest, AnOlderAckDoesNotMoveTheWindowBack) {
  Send(3);
  Ack(kReplay, {kMe}, {20});
  Ack(kReplay, {kMe}, {10});
  EXPECT_EQ(window_.acked(), 20u);
  EXPECT_EQ(window_.size(), 1u);
}

TEST_F(SendWindowTest, IgnoresProducersWithoutAPosition) {
  Send(2);
  Ack(kReplay, {kMyPredecessor, kMe}, {5});
  EXPECT_EQ(window_.size(), 2u);
}

TEST_F(SendWindowTest, FirstReplayHeardOfAsksForNoResend) {
  Send(2);
  Ack(kReplay, {}, {});
  EXPECT_FALSE(window_.resend_requested());
}

TEST_F(SendWindowTest, ReSendsEverythingUnacknowledgedWhenTheReplaysIncarnationChanges) {
  Send(4);
  Ack(kReplay, {kMe}, {10});
  ASSERT_FALSE(window_.resend_requested());
  // The restarted replay's checkpoint holds less than its predecessor acknowledged.
  Ack(kRestartedReplay, {kMe}, {0});
  EXPECT_TRUE(window_.resend_requested());
  EXPECT_EQ(window_.Resend(t0), (std::vector<std::string>{"batch@10", "batch@20", "batch@30"}));
  EXPECT_FALSE(window_.resend_requested()) << "the re-send meets the request";
  EXPECT_EQ(window_.size(), 3u) << "re-sent batches stay until acknowledged";
  Ack(kRestartedReplay, {kMe}, {40});
  EXPECT_TRUE(window_.empty());
  EXPECT_FALSE(window_.resend_requested()) << "same incarnation again: no news";
}

TEST_F(SendWindowTest, ReplayBackFromAPauseAsksForAResend) {
  Send(2);
  window_.set_resend_requested(true);
  EXPECT_TRUE(window_.resend_requested());
  EXPECT_EQ(window_.Resend(t0).size(), 2u);
  EXPECT_FALSE(window_.resend_requested());
}

TEST_F(SendWindowTest, ResendIsACopyThatAcksDoNotChange) {
  Send(3);
  const std::vector<std::string> again = window_.Resend(t0);
  Ack(kReplay, {kMe}, {30});
  EXPECT_TRUE(window_.empty());
  EXPECT_EQ(again.size(), 3u);
}

TEST_F(SendWindowTest, ReportsFullAtTheBound) {
  Send(3);
  EXPECT_FALSE(window_.full());
  Send(1);
  EXPECT_TRUE(window_.full());
  EXPECT_EQ(window_.capacity(), 4u);
  EXPECT_FALSE(window_.full_at_stop());
  Send(4);
  EXPECT_TRUE(window_.full_at_stop()) << "twice the window at the stop";
  Ack(kReplay, {kMe}, {10});
  EXPECT_TRUE(window_.full());
  Ack(kReplay, {kMe}, {50});
  EXPECT_FALSE(window_.full());
}

TEST_F(SendWindowTest, OverdueAfterThreeSecondsWithoutAckProgress) {
  Send(2);
  EXPECT_FALSE(window_.Overdue(t0 + seconds(3)));
  EXPECT_TRUE(window_.Overdue(t0 + seconds(3) + milliseconds(1)));
  Ack(kReplay, {kMe}, {10}, t0 + seconds(2));
  EXPECT_FALSE(window_.Overdue(t0 + seconds(4))) << "progress restarts the clock";
  Ack(kReplay, {kMe}, {10}, t0 + seconds(4));
  EXPECT_TRUE(window_.Overdue(t0 + seconds(5) + milliseconds(1)))
      << "an ack that moves nothing is no progress";
}

TEST_F(SendWindowTest, ResendRestartsTheOverdueClock) {
  Send(2);
  ASSERT_TRUE(window_.Overdue(t0 + seconds(4)));
  (void)window_.Resend(t0 + seconds(4));
  EXPECT_FALSE(window_.Overdue(t0 + seconds(6)));
  EXPECT_TRUE(window_.Overdue(t0 + seconds(8)));
}

TEST_F(SendWindowTest, FirstBatchIntoAnEmptyWindowRestartsTheClock) {
  Send(1, t0 + seconds(10));
  EXPECT_FALSE(window_.Overdue(t0 + seconds(12)));
  Send(1, t0 + seconds(12));
  EXPECT_TRUE(window_.Overdue(t0 + seconds(14))) << "only the first batch restarts it";
}

TEST_F(SendWindowTest, AtTheStopReSendsEvery500MsWithoutProgress) {
  Send(2);
  EXPECT_FALSE(window_.DueAtStop(t0 + seconds(10))) << "not before the stop";
  const Clock::time_point stop = t0 + seconds(1);
  window_.BeginStop(stop);
  EXPECT_FALSE(window_.DueAtStop(stop + milliseconds(500)));
  EXPECT_TRUE(window_.DueAtStop(stop + milliseconds(501)));
  EXPECT_EQ(window_.Resend(stop + milliseconds(501)).size(), 2u);
  EXPECT_FALSE(window_.DueAtStop(stop + milliseconds(900)));
  Ack(kReplay, {kMe}, {10}, stop + milliseconds(950));
  EXPECT_FALSE(window_.DueAtStop(stop + milliseconds(1300)));
  EXPECT_TRUE(window_.DueAtStop(stop + milliseconds(1451)));
}

}  // namespace
}  // namespace airdrop
