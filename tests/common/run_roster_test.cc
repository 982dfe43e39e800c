// RunRoster: members by discovery identity, strangers, impostors, restarts.
#include "common/runtime/run_roster.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace airdrop {
namespace {

ParticipantKey Key(uint8_t n) {
  ParticipantKey k{};
  k[11] = n;
  return k;
}
RunClaims Claims(const std::string& run, const std::string& role, const std::string& process) {
  return RunClaims{run, role, process, 7, "p-" + process};
}
using V = RunRoster::Verdict;

TEST(RunRoster, MembersOfTheRunAndStrangers) {
  RunRoster roster("r1");
  EXPECT_EQ(roster.Add(Key(1), Claims("r1", "learner", "learner")), "");
  roster.Add(Key(2), Claims("r2", "learner", "learner"));  // another run
  roster.Add(Key(3), RunClaims{});                         // a plain DDS tool
  EXPECT_EQ(roster.Lookup(Key(1)).verdict, V::kMember);
  EXPECT_EQ(roster.Lookup(Key(1)).claims.role, "learner");
  EXPECT_EQ(roster.Lookup(Key(2)).verdict, V::kForeign);
  EXPECT_EQ(roster.Lookup(Key(3)).verdict, V::kForeign);
  EXPECT_EQ(roster.Lookup(Key(4)).verdict, V::kUnknown);
}

TEST(RunRoster, SecondClaimantOfANameIsAnImpostorUntilTheFirstLeaves) {
  RunRoster roster("r1");
  roster.Add(Key(1), Claims("r1", "actor", "actor-0"));
  const std::string line = roster.Add(Key(2), Claims("r1", "actor", "actor-0"));
  EXPECT_NE(line.find("already is"), std::string::npos) << line;
  EXPECT_EQ(roster.Lookup(Key(2)).verdict, V::kImpostor);
  // The first leaves (a restart): the second takes the name over, and the
  // first's late samples still count as the run's.
  EXPECT_NE(roster.Remove(Key(1)).find("is now actor-0"), std::string::npos);
  EXPECT_EQ(roster.Lookup(Key(2)).verdict, V::kMember);
  EXPECT_EQ(roster.Lookup(Key(1)).verdict, V::kMember);
  // An impostor that left stays one.
  roster.Add(Key(3), Claims("r1", "actor", "actor-0"));
  roster.Remove(Key(3));
  EXPECT_EQ(roster.Lookup(Key(3)).verdict, V::kImpostor);
  ASSERT_EQ(roster.Members().size(), 1u);
  EXPECT_EQ(roster.Members()[0].name, "p-actor-0");
}

TEST(RunRoster, ASilentHolderLosesItsNameToARestartedProcess) {
  RunRoster roster("r1", std::chrono::milliseconds(50));
  roster.Add(Key(1), Claims("r1", "actor", "actor-1"));
  EXPECT_EQ(roster.Admit(Key(1)).verdict, V::kMember);
  roster.Add(Key(2), Claims("r1", "actor", "actor-1"));  // restarted, the old one not yet dropped
  EXPECT_EQ(roster.Admit(Key(2)).verdict, V::kImpostor) << "the holder was heard just now";
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  std::string note;
  EXPECT_EQ(roster.Admit(Key(2), &note).verdict, V::kMember);
  EXPECT_NE(note.find("restarted"), std::string::npos) << note;
  EXPECT_EQ(roster.Lookup(Key(1)).verdict, V::kImpostor);
}

TEST(RunRoster, LookupOrWaitSeesALateDiscovery) {
  RunRoster roster("r1");
  std::thread later([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    roster.Add(Key(9), Claims("r1", "replay", "replay"));
  });
  EXPECT_EQ(roster.LookupOrWait(Key(9), std::chrono::seconds(5)).verdict, V::kMember);
  later.join();
  EXPECT_EQ(roster.LookupOrWait(Key(8), std::chrono::milliseconds(10)).verdict, V::kUnknown);
}

}  // namespace
}  // namespace airdrop
