// Ddpg checkpoints hold the full learner state: training continued from one
// is bit-identical to training that never stopped, and a checkpoint that
// does not fit is refused without touching the learner.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "learner/ddpg.h"

namespace airdrop {
namespace {

DdpgOptions Td3Options() {
  DdpgOptions o;
  o.state_dim = 2;
  o.actor_hidden = {16, 16};
  o.critic_hidden = {16, 16};
  o.max_batch = 16;
  o.twin_critics = true;
  o.policy_delay = 2;
  o.target_noise = 0.2f;  // draws from the Ddpg's Rng
  return o;
}

// A reproducible stream of batches.
class Batches {
 public:
  explicit Batches(uint64_t seed) : rng_(seed) {}
  TrainingBatch Next() {
    for (auto* v : {&s_, &s2_}) {
      for (float& x : *v) {
        x = static_cast<float>(rng_.Uniform(-1, 1));
      }
    }
    for (int j = 0; j < kCount; ++j) {
      a_[j] = static_cast<float>(rng_.Uniform(-1, 1));
      r_[j] = static_cast<float>(rng_.Uniform(-1, 0));
      t_[j] = rng_.Uniform() < 0.1 ? 1 : 0;
    }
    return {kCount, 2, s_.data(), a_.data(), r_.data(), s2_.data(), t_.data(), nullptr};
  }

 private:
  static constexpr int kCount = 16;
  Rng rng_;
  std::vector<float> s_ = std::vector<float>(2 * kCount), s2_ = std::vector<float>(2 * kCount);
  std::vector<float> a_ = std::vector<float>(kCount), r_ = std::vector<float>(kCount);
  std::vector<uint8_t> t_ = std::vector<uint8_t>(kCount);
};

void Train(Ddpg* ddpg, Batches* batches, int updates) {
  std::vector<float> td;
  for (int i = 0; i < updates; ++i) {
    ASSERT_TRUE(ddpg->Update(batches->Next(), &td, nullptr).ok());
  }
}

bool BitIdentical(const Mlp& a, const Mlp& b) {
  const auto x = a.FlatParams(), y = b.FlatParams();
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}

// Through bytes, as through a file.
model::CheckpointProto Reparsed(const model::CheckpointProto& c) {
  model::CheckpointProto out;
  EXPECT_TRUE(out.ParseFromString(c.SerializeAsString()));
  return out;
}

void ExpectContinuesBitIdentically(const DdpgOptions& o) {
  Ddpg uninterrupted(o);
  Batches batches(5);
  Train(&uninterrupted, &batches, 21);
  const model::CheckpointProto checkpoint = Reparsed(uninterrupted.ToCheckpoint());
  Batches resumed_batches = batches;
  Ddpg resumed(o);
  ASSERT_TRUE(resumed.LoadCheckpoint(checkpoint).ok());
  EXPECT_EQ(resumed.updates(), 21);

  // The control: the networks alone are not enough.
  model::CheckpointProto no_moments = checkpoint;
  *no_moments.mutable_actor_optimizer() = Ddpg(o).actor_optimizer().ToProto();
  *no_moments.mutable_critic_optimizer() = Ddpg(o).critic_optimizer().ToProto();
  Batches control_batches = batches;
  Ddpg control(o);
  ASSERT_TRUE(control.LoadCheckpoint(no_moments).ok());

  Train(&uninterrupted, &batches, 20);
  Train(&resumed, &resumed_batches, 20);
  Train(&control, &control_batches, 20);
  EXPECT_TRUE(BitIdentical(resumed.actor(), uninterrupted.actor()));
  EXPECT_TRUE(BitIdentical(resumed.critic(), uninterrupted.critic()));
  EXPECT_TRUE(BitIdentical(resumed.target_actor(), uninterrupted.target_actor()));
  EXPECT_TRUE(BitIdentical(resumed.target_critic(), uninterrupted.target_critic()));
  EXPECT_EQ(resumed.ToCheckpoint().SerializeAsString(),
            uninterrupted.ToCheckpoint().SerializeAsString());
  EXPECT_FALSE(BitIdentical(control.actor(), uninterrupted.actor()));
}

TEST(DdpgCheckpoint, ContinuesBitIdenticallyWithTd3Options) {
  ExpectContinuesBitIdentically(Td3Options());
}

TEST(DdpgCheckpoint, ContinuesBitIdenticallyWithThePapersDdpg) {
  DdpgOptions o = Td3Options();
  o.twin_critics = false;
  o.policy_delay = 1;
  o.target_noise = 0.0f;
  ExpectContinuesBitIdentically(o);
}

TEST(DdpgCheckpoint, HoldsTheNoiseRngState) {
  // With target noise the rng matters: a checkpoint with another rng state
  // continues differently.
  Ddpg ddpg(Td3Options());
  Batches batches(2);
  Train(&ddpg, &batches, 3);
  model::CheckpointProto c = ddpg.ToCheckpoint();
  ASSERT_EQ(c.rng().words_size(), 4);
  c.mutable_rng()->set_words(0, c.rng().words(0) ^ 1);
  Ddpg other(Td3Options());
  ASSERT_TRUE(other.LoadCheckpoint(c).ok());
  Batches other_batches = batches;
  Train(&ddpg, &batches, 4);
  Train(&other, &other_batches, 4);
  EXPECT_FALSE(BitIdentical(other.critic(), ddpg.critic()));
}

TEST(DdpgCheckpoint, AnotherNetworkShapeFailsAndChangesNothing) {
  Ddpg trained(Td3Options());
  Batches batches(3);
  Train(&trained, &batches, 2);
  DdpgOptions other = Td3Options();
  other.critic_hidden = {8};
  Ddpg mismatched(other);
  const std::string before = mismatched.ToCheckpoint().SerializeAsString();
  const Status s = mismatched.LoadCheckpoint(trained.ToCheckpoint());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("checkpoint critic has layers 3-16-16-1 (relu), the configuration "
                             "3-8-1 (relu)"),
            std::string::npos)
      << s.message();
  EXPECT_EQ(mismatched.ToCheckpoint().SerializeAsString(), before);
}

TEST(DdpgCheckpoint, AnotherTaskStateSizeFails) {
  DdpgOptions guidance_like = Td3Options();
  guidance_like.state_dim = 5;
  Ddpg other(guidance_like);
  const Status s = other.LoadCheckpoint(Ddpg(Td3Options()).ToCheckpoint());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("checkpoint actor has layers 2-16-16-1"), std::string::npos)
      << s.message();
}

TEST(DdpgCheckpoint, MissingPartsAreNamed) {
  Ddpg ddpg(Td3Options());
  model::CheckpointProto c = ddpg.ToCheckpoint();
  c.clear_critic2_optimizer();
  Status s = Ddpg(Td3Options()).LoadCheckpoint(c);
  EXPECT_NE(s.message().find("no critic2 optimiser state"), std::string::npos) << s.message();
  c = ddpg.ToCheckpoint();
  c.clear_rng();
  s = Ddpg(Td3Options()).LoadCheckpoint(c);
  EXPECT_NE(s.message().find("no rng state"), std::string::npos) << s.message();
  c = ddpg.ToCheckpoint();
  c.clear_critic2();
  s = Ddpg(Td3Options()).LoadCheckpoint(c);
  EXPECT_EQ(s.message(), "checkpoint has no twin critic, the configuration has one");
  DdpgOptions single = Td3Options();
  single.twin_critics = false;
  s = Ddpg(single).LoadCheckpoint(ddpg.ToCheckpoint());
  EXPECT_EQ(s.message(), "checkpoint has a twin critic, the configuration has none");
}

}  // namespace
}  // namespace airdrop
