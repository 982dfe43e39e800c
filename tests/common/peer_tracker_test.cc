#include "common/runtime/peer_tracker.h"

#include <gtest/gtest.h>

namespace airdrop {
namespace {

using Kind = PeerTracker::Event::Kind;

bool Has(const std::vector<PeerTracker::Event>& events, Kind kind, const std::string& role) {
  for (const auto& e : events) {
    if (e.kind == kind && e.role == role) return true;
  }
  return false;
}

TEST(PeerTrackerTest, ReportsWaitingOnceUntilFirstHeartbeat) {
  PeerTracker t({"replay", "learner"}, {1.5, 300}, 0.0);
  auto events = t.Update(0.0);
  EXPECT_TRUE(Has(events, Kind::kLost, "replay"));
  EXPECT_TRUE(Has(events, Kind::kLost, "learner"));
  EXPECT_TRUE(t.Update(0.5).empty()) << "the wait is logged once";
  EXPECT_EQ(t.Missing(), "learner, replay");
  t.Observe("replay", "replay", 7, 0.6);
  events = t.Update(0.6);
  EXPECT_TRUE(Has(events, Kind::kBack, "replay"));
  EXPECT_TRUE(t.Alive("replay"));
  EXPECT_FALSE(t.AllAlive());
  EXPECT_EQ(t.Missing(), "learner");
}

TEST(PeerTrackerTest, PeerSilentLongerThanThresholdIsLostThenBack) {
  PeerTracker t({"replay"}, {1.5, 300}, 0.0);
  t.Observe("replay", "replay", 7, 0.0);
  (void)t.Update(0.0);
  t.Observe("replay", "replay", 7, 1.0);
  EXPECT_FALSE(Has(t.Update(2.4), Kind::kLost, "replay")) << "1.4 s of silence is not a loss";
  EXPECT_TRUE(t.Alive("replay"));
  auto events = t.Update(2.6);
  ASSERT_TRUE(Has(events, Kind::kLost, "replay"));
  EXPECT_FALSE(t.Alive("replay"));
  EXPECT_FALSE(Has(t.Update(3.5), Kind::kLost, "replay")) << "a loss is reported once";
  t.Observe("replay", "replay", 7, 10.0);
  events = t.Update(10.0);
  EXPECT_TRUE(Has(events, Kind::kBack, "replay"));
  EXPECT_TRUE(t.Alive("replay"));
}

TEST(PeerTrackerTest, NewIncarnationIsARestart) {
  PeerTracker t({"learner"}, {1.5, 300}, 0.0);
  t.Observe("learner", "learner", 1, 0.0);
  (void)t.Update(0.0);
  EXPECT_EQ(t.Incarnation("learner"), 1u);
  t.Observe("learner", "learner", 2, 0.5);
  auto events = t.Update(0.5);
  EXPECT_TRUE(Has(events, Kind::kRestarted, "learner"));
  EXPECT_EQ(t.Incarnation("learner"), 2u);
  EXPECT_EQ(t.Restarts("learner"), 1u);
  EXPECT_FALSE(Has(t.Update(0.6), Kind::kRestarted, "learner")) << "reported once";
}

TEST(PeerTrackerTest, AnyProcessOfARoleKeepsItAlive) {
  PeerTracker t({"actor"}, {1.5, 300}, 0.0);
  t.Observe("actor", "actor-0", 1, 0.0);
  t.Observe("actor", "actor-1", 2, 2.0);
  (void)t.Update(2.0);
  EXPECT_TRUE(t.Alive("actor")) << "actor-0 went silent but actor-1 is heard";
  EXPECT_FALSE(Has(t.Update(3.0), Kind::kLost, "actor"));
  EXPECT_TRUE(Has(t.Update(3.6), Kind::kLost, "actor"));
}

TEST(PeerTrackerTest, GivesUpAfterTimeoutNamingTheRole) {
  PeerTracker t({"replay", "learner"}, {1.5, 10}, 0.0);
  t.Observe("learner", "learner", 1, 9.0);
  (void)t.Update(9.0);
  EXPECT_FALSE(t.gave_up());
  auto events = t.Update(10.0);
  EXPECT_TRUE(Has(events, Kind::kGaveUp, "replay"));
  EXPECT_FALSE(Has(events, Kind::kGaveUp, "learner"));
  EXPECT_TRUE(t.gave_up());
}

TEST(PeerTrackerTest, MissingClockRestartsWhenPeerReturns) {
  PeerTracker t({"replay"}, {1.5, 10}, 0.0);
  t.Observe("replay", "replay", 1, 8.0);
  (void)t.Update(8.0);
  (void)t.Update(12.0);  // lost at 12
  EXPECT_FALSE(t.gave_up()) << "missing only since 12 s";
  EXPECT_TRUE(Has(t.Update(22.0), Kind::kGaveUp, "replay"));
}

TEST(PeerTrackerTest, AGapBetweenUpdatesIsReportedAsOwnPause) {
  PeerTracker t({"replay"}, {1.5, 300}, 0.0);
  t.Observe("replay", "replay", 1, 0.0);
  EXPECT_FALSE(Has(t.Update(0.0), Kind::kSelfPaused, ""));
  EXPECT_FALSE(Has(t.Update(1.0), Kind::kSelfPaused, ""));
  // Stopped for 25 s; the first heartbeat after waking is fresh, so the
  // replay never looks lost, but this process was.
  t.Observe("replay", "replay", 1, 26.0);
  auto events = t.Update(26.0);
  EXPECT_TRUE(Has(events, Kind::kSelfPaused, ""));
  EXPECT_FALSE(Has(events, Kind::kLost, "replay"));
  EXPECT_FALSE(Has(t.Update(26.2), Kind::kSelfPaused, "")) << "reported once";
}

TEST(PeerTrackerTest, RolesNotRequiredAreNeverMissing) {
  PeerTracker t({}, {1.5, 1}, 0.0);
  t.Observe("spy", "spy", 3, 0.0);
  EXPECT_FALSE(Has(t.Update(100.0), Kind::kLost, "spy"));
  EXPECT_TRUE(t.AllAlive());
  EXPECT_EQ(t.Incarnation("spy"), 3u);
}

TEST(PeerTrackerTest, LastHeardIsPerProcessAndIncarnation) {
  PeerTracker t({"actor"}, {1.5, 300}, 0.0);
  EXPECT_LT(t.LastHeard("actor-0", 7), 0.0) << "never heard";
  t.Observe("actor", "actor-0", 7, 2.0);
  t.Observe("actor", "actor-0", 7, 3.5);
  EXPECT_DOUBLE_EQ(t.LastHeard("actor-0", 7), 3.5);
  EXPECT_LT(t.LastHeard("actor-0", 8), 0.0) << "another incarnation";
  EXPECT_LT(t.LastHeard("actor-1", 7), 0.0) << "another process";
  t.Observe("actor", "actor-0", 8, 4.0);  // restarted
  EXPECT_LT(t.LastHeard("actor-0", 7), 0.0) << "the old incarnation is gone";
  EXPECT_DOUBLE_EQ(t.LastHeard("actor-0", 8), 4.0);
}

}  // namespace
}  // namespace airdrop
