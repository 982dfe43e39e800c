// common/rl/networks.h against the learner: an actor process builds its initial
// policy with MakeInitialActor, the learner with Ddpg; weight version 0 is
// never sent, so the two must be the same network bit for bit.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/rl/networks.h"
#include "learner/ddpg.h"

namespace airdrop {
namespace {

config::RunConfig Config(config::Task task, const std::vector<std::string>& overrides) {
  auto cfg = config::BuildConfig("", task, overrides);
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return cfg.ok() ? *cfg : config::RunConfig();
}

void ExpectSameNetwork(const Mlp& a, const Mlp& b, const std::string& what) {
  EXPECT_EQ(a.LayerSizes(), b.LayerSizes()) << what;
  EXPECT_EQ(a.Activations(), b.Activations()) << what;
  EXPECT_EQ(a.max_batch(), b.max_batch()) << what;
  // Exact equality of every float: the same draws, not merely close ones.
  EXPECT_EQ(a.FlatParams(), b.FlatParams()) << what;
}

struct Case {
  config::Task task;
  std::vector<std::string> overrides;
};

TEST(InitialNetworks, ActorEqualsTheLearnersInitialActor) {
  const std::vector<Case> cases = {
      {config::TURN_ROUND, {}},
      {config::GUIDANCE, {}},
      {config::GUIDANCE, {"agent.twin_critics=true"}},
      {config::TURN_ROUND, {"agent.init_seed=12345", "agent.actor_hidden=8,16,8"}},
      {config::GUIDANCE, {"agent.init_seed=7", "replay.batch_size=32", "seed=99"}},
  };
  for (const Case& c : cases) {
    const config::RunConfig cfg = Config(c.task, c.overrides);
    const std::string what = config::TaskName(c.task) + " " +
                             (c.overrides.empty() ? std::string("defaults") : c.overrides[0]);
    const Ddpg ddpg(DdpgOptions::FromConfig(cfg));
    ExpectSameNetwork(MakeInitialActor(cfg), ddpg.actor(), what + ": actor");
    // The target actor starts as a copy.
    ExpectSameNetwork(MakeInitialActor(cfg), ddpg.target_actor(), what + ": target actor");
    const InitialNetworks all = MakeInitialNetworks(
        NetworkShape::FromConfig(cfg), cfg.agent().init_seed(), cfg.agent().twin_critics());
    ExpectSameNetwork(all.actor, ddpg.actor(), what + ": actor of all networks");
    ExpectSameNetwork(all.critic, ddpg.critic(), what + ": critic");
  }
}

TEST(InitialNetworks, ShapeFollowsTheConfiguration) {
  const config::RunConfig cfg =
      Config(config::GUIDANCE, {"agent.actor_hidden=8,16", "agent.critic_hidden=4"});
  const NetworkShape shape = NetworkShape::FromConfig(cfg);
  const DdpgOptions options = DdpgOptions::FromConfig(cfg);
  EXPECT_EQ(shape.state_dim, options.state_dim);
  EXPECT_EQ(shape.actor_hidden, (std::vector<int>{8, 16}));
  EXPECT_EQ(shape.critic_hidden, (std::vector<int>{4}));
  EXPECT_EQ(shape.max_batch, cfg.replay().batch_size());
  const Mlp actor = MakeInitialActor(cfg);
  EXPECT_EQ(actor.input_dim(), shape.state_dim);
  EXPECT_EQ(actor.output_dim(), 1);
  EXPECT_EQ(actor.num_layers(), 3);
}

TEST(InitialNetworks, SeedChangesTheWeightsNotTheShape) {
  const Mlp a = MakeInitialActor(Config(config::TURN_ROUND, {"agent.init_seed=1"}));
  const Mlp b = MakeInitialActor(Config(config::TURN_ROUND, {"agent.init_seed=2"}));
  EXPECT_EQ(a.LayerSizes(), b.LayerSizes());
  EXPECT_NE(a.FlatParams(), b.FlatParams());
}

TEST(InitialNetworks, TwinCriticIsDrawnAfterTheFirstCritic) {
  const NetworkShape shape;
  const InitialNetworks one = MakeInitialNetworks(shape, 5, /*twin_critics=*/false);
  const InitialNetworks two = MakeInitialNetworks(shape, 5, /*twin_critics=*/true);
  ExpectSameNetwork(one.actor, two.actor, "actor");
  ExpectSameNetwork(one.critic, two.critic, "critic");
  EXPECT_EQ(one.critic2.num_layers(), 0);
  ASSERT_EQ(two.critic2.num_layers(), static_cast<int>(shape.critic_hidden.size()) + 1);
  EXPECT_NE(two.critic2.FlatParams(), two.critic.FlatParams());
}

}  // namespace
}  // namespace airdrop
