#include "learner/ddpg.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/config/config.h"

namespace airdrop {
namespace {

DdpgOptions SmallOptions() {
  DdpgOptions o;
  o.state_dim = 2;
  o.actor_hidden = {16, 16};
  o.critic_hidden = {16, 16};
  o.max_batch = 32;
  return o;
}

TEST(Ddpg, CriticActionGradientMatchesFiniteDifferences) {
  DdpgOptions o = SmallOptions();
  Ddpg ddpg(o);
  Mlp& critic = ddpg.mutable_critic();
  Rng rng(11);
  Matrix x(3, 6);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  critic.Forward(x);
  Matrix ones = Matrix::Ones(1, 6);
  Matrix grad = critic.Backward(ones, false, true);
  const float h = 1e-2f;
  for (int j = 0; j < 6; ++j) {
    Matrix xp = x, xm = x;
    xp(2, j) += h;
    xm(2, j) -= h;
    const double up = critic.Forward(xp).sum();
    const double down = critic.Forward(xm).sum();
    const double numeric = (up - down) / (2 * h);
    EXPECT_NEAR(grad(2, j), numeric, 3e-3 + 2e-2 * std::abs(numeric)) << "sample " << j;
  }
}

// A one-step problem: reward -(a - a*)^2 with a* depending on the state, every
// transition terminal. The actor must learn a*(s).
TEST(Ddpg, LearnsAContextualBandit) {
  DdpgOptions o = SmallOptions();
  o.actor_lr = 1e-3f;
  Ddpg ddpg(o);
  Rng rng(12);
  const int n = 32;
  std::vector<float> s(n * 2), s2(n * 2, 0.0f), a(n), r(n);
  std::vector<uint8_t> t(n, 1);
  std::vector<float> td;
  auto target = [](float s0) { return 0.6f * s0; };
  for (int it = 0; it < 3000; ++it) {
    for (int j = 0; j < n; ++j) {
      s[2 * j] = static_cast<float>(rng.Uniform(-1, 1));
      s[2 * j + 1] = 0.0f;
      a[j] = static_cast<float>(rng.Uniform(-1, 1));
      const float e = a[j] - target(s[2 * j]);
      r[j] = -e * e;
    }
    TrainingBatch b{n, 2, s.data(), a.data(), r.data(), s2.data(), t.data(), nullptr};
    UpdateStats stats;
    ASSERT_TRUE(ddpg.Update(b, &td, &stats).ok());
  }
  for (float s0 : {-0.8f, -0.3f, 0.0f, 0.5f, 0.9f}) {
    const float state[2] = {s0, 0.0f};
    EXPECT_NEAR(ddpg.Act(state), target(s0), 0.1f) << "s0 = " << s0;
  }
}

TEST(Ddpg, ReturnsAbsoluteTdErrorsAndWeightsScaleTheLoss) {
  DdpgOptions o = SmallOptions();
  Ddpg a(o), b(o);
  const int n = 4;
  std::vector<float> s(n * 2, 0.3f), s2(n * 2, 0.1f), act(n, 0.2f), r(n, 1.0f);
  std::vector<float> w_half(n, 0.5f);
  std::vector<uint8_t> t(n, 1);
  std::vector<float> td_a, td_b;
  UpdateStats sa, sb;
  ASSERT_TRUE(
      a.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td_a, &sa)
          .ok());
  ASSERT_TRUE(b.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), w_half.data()},
                       &td_b, &sb)
                  .ok());
  ASSERT_EQ(td_a.size(), 4u);
  for (int j = 0; j < n; ++j) {
    EXPECT_GE(td_a[j], 0.0f);
    EXPECT_FLOAT_EQ(td_a[j], td_b[j]);  // same nets before the step
  }
  EXPECT_NEAR(sb.critic_loss, 0.5 * sa.critic_loss, 1e-6);
  // Terminal: y = r, so |td| = |1 - Q(s, a)| with Q from the initial critic.
  EXPECT_NEAR(sa.mean_q, 1.0 - td_a[0], 1e-5);
}

TEST(Ddpg, RejectsNonFiniteBatchWithoutTouchingNetworks) {
  DdpgOptions o = SmallOptions();
  Ddpg ddpg(o);
  const auto before = ddpg.critic().FlatParams();
  const int n = 4;
  std::vector<float> s(n * 2, 0.3f), s2(n * 2, 0.1f), act(n, 0.2f), r(n, 1.0f);
  std::vector<uint8_t> t(n, 0);
  r[2] = std::nanf("");
  std::vector<float> td;
  UpdateStats st;
  Status status =
      ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("reward at index 2"), std::string::npos) << status.message();
  s2[1] = std::numeric_limits<float>::infinity();
  r[2] = 0.0f;
  EXPECT_FALSE(
      ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  EXPECT_FALSE(
      ddpg.Update({n, 3, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  EXPECT_FALSE(
      ddpg.Update({0, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  EXPECT_EQ(ddpg.critic().FlatParams(), before);
  EXPECT_EQ(ddpg.updates(), 0);
}

TEST(Ddpg, SoftTargetsTrailTheOnlineNetworks) {
  DdpgOptions o = SmallOptions();
  o.tau = 0.5f;
  Ddpg ddpg(o);
  const auto target_before = ddpg.target_critic().FlatParams();
  const int n = 8;
  std::vector<float> s(n * 2, 0.3f), s2(n * 2, 0.1f), act(n, 0.2f), r(n, 5.0f);
  std::vector<uint8_t> t(n, 0);
  std::vector<float> td;
  UpdateStats st;
  ASSERT_TRUE(
      ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  const auto online = ddpg.critic().FlatParams();
  const auto target = ddpg.target_critic().FlatParams();
  for (size_t i = 0; i < online.size(); ++i) {
    EXPECT_NEAR(target[i], 0.5f * online[i] + 0.5f * target_before[i], 1e-6f);
  }
}

TEST(Ddpg, TwinCriticsAndCheckpointRoundTrip) {
  DdpgOptions o = SmallOptions();
  o.twin_critics = true;
  o.policy_delay = 2;
  o.target_noise = 0.2f;
  Ddpg ddpg(o);
  const int n = 8;
  std::vector<float> s(n * 2, 0.3f), s2(n * 2, 0.1f), act(n, 0.2f), r(n, 1.0f);
  std::vector<uint8_t> t(n, 0);
  std::vector<float> td;
  UpdateStats st;
  ASSERT_TRUE(
      ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  EXPECT_FALSE(st.actor_updated);  // delayed
  ASSERT_TRUE(
      ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr}, &td, &st)
          .ok());
  EXPECT_TRUE(st.actor_updated);
  Ddpg restored(o);
  ASSERT_TRUE(restored.LoadCheckpoint(ddpg.ToCheckpoint()).ok());
  EXPECT_EQ(restored.actor().FlatParams(), ddpg.actor().FlatParams());
  EXPECT_EQ(restored.target_critic().FlatParams(), ddpg.target_critic().FlatParams());
  EXPECT_EQ(restored.updates(), 2);
  DdpgOptions other = o;
  other.critic_hidden = {8};
  Ddpg mismatched(other);
  EXPECT_FALSE(mismatched.LoadCheckpoint(ddpg.ToCheckpoint()).ok());
}

TEST(Ddpg, PolicySmoothnessPullsNeighbouringActionsTogether) {
  // States s and s' alternate between two points; the critic's reward is
  // flat, so without the smoothness term the actor's outputs there barely
  // move, with it they meet. Terminal transitions are exempt.
  auto gap_after = [](float lambda, bool terminal) {
    DdpgOptions o = SmallOptions();
    o.policy_smoothness = lambda;
    o.actor_lr = 1e-2f;
    Ddpg ddpg(o);
    const int n = 8;
    std::vector<float> s(n * 2), s2(n * 2), act(n, 0.0f), r(n, 0.0f);
    for (int j = 0; j < n; ++j) {
      const float x = j % 2 ? 0.9f : -0.9f;
      s[2 * j] = x, s[2 * j + 1] = 0.0f;
      s2[2 * j] = -x, s2[2 * j + 1] = 0.0f;
    }
    std::vector<uint8_t> t(n, terminal ? 1 : 0);
    std::vector<float> td;
    UpdateStats st;
    for (int k = 0; k < 300; ++k) {
      EXPECT_TRUE(ddpg.Update({n, 2, s.data(), act.data(), r.data(), s2.data(), t.data(), nullptr},
                              &td, &st)
                      .ok());
    }
    const float a[2] = {0.9f, 0.0f}, b[2] = {-0.9f, 0.0f};
    return std::abs(ddpg.Act(a) - ddpg.Act(b));
  };
  const float initial = [] {
    Ddpg ddpg(SmallOptions());
    const float a[2] = {0.9f, 0.0f}, b[2] = {-0.9f, 0.0f};
    return std::abs(ddpg.Act(a) - ddpg.Act(b));
  }();
  ASSERT_GT(initial, 0.05f);
  EXPECT_GT(gap_after(0.0f, false), 0.5f * initial);  // the control: no term
  EXPECT_LT(gap_after(10.0f, false), 0.2f * initial);
  EXPECT_GT(gap_after(10.0f, true), 0.5f * initial);
}

TEST(Ddpg, ActionRepeatBootstrapsWithGammaToTheK) {
  // A transition spans agent.action_repeat steps (common/rl/rollout.h).
  auto cfg = config::BuildConfig("", config::DROP, {});  // drop's default: 4
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_FLOAT_EQ(DdpgOptions::FromConfig(*cfg).gamma, std::pow(0.99f, 4.0f));
  auto two = config::BuildConfig("", config::GUIDANCE, {"agent.action_repeat=2"});
  ASSERT_TRUE(two.ok()) << two.status().message();
  EXPECT_FLOAT_EQ(DdpgOptions::FromConfig(*two).gamma, 0.99f * 0.99f);
  auto paper = config::BuildConfig("", config::DROP, {"agent.action_repeat=1"});
  ASSERT_TRUE(paper.ok());
  EXPECT_FLOAT_EQ(DdpgOptions::FromConfig(*paper).gamma, 0.99f);
}

}  // namespace
}  // namespace airdrop
