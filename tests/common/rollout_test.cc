// common/rl/rollout.h: the rollout loop the actors and the in-process trainer
// share (no network).
#include "common/rl/rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/rl/evaluation.h"
#include "common/rl/networks.h"

namespace airdrop {
namespace {

config::RunConfig TurnRound() {
  auto cfg = config::BuildConfig("", config::TURN_ROUND, {});
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return cfg.ok() ? *cfg : config::RunConfig();
}

RolloutWorker Worker(const config::RunConfig& cfg, int envs, uint64_t actor_index) {
  return RolloutWorker(EnvParams::FromConfig(cfg), envs, NoiseOptionsFromConfig(cfg), cfg.seed(),
                       actor_index, MakeInitialActor(cfg));
}

// Steps until `episodes` episodes finished; returns everything produced.
void Roll(RolloutWorker& worker, size_t episodes, TransitionBuffer* buffer,
          std::vector<EpisodeRecord>* finished) {
  for (int step = 0; step < 1000000 && finished->size() < episodes; ++step) {
    worker.Step(buffer, finished);
  }
  ASSERT_GE(finished->size(), episodes);
}

TEST(Rollout, NoiseOptionsComeFromTheConfiguration) {
  const config::RunConfig cfg = TurnRound();
  const OuOptions o = NoiseOptionsFromConfig(cfg, 2.0);
  EXPECT_EQ(o.kappa, cfg.noise().kappa());
  EXPECT_EQ(o.mu, cfg.noise().mu());
  EXPECT_EQ(o.sigma, 2.0 * cfg.noise().sigma());
  EXPECT_EQ(o.dt, cfg.noise().dt());
  EXPECT_EQ(NoiseOptionsFromConfig(cfg).sigma, cfg.noise().sigma());
}

TEST(Rollout, StepAppendsOneTransitionPerEnvironmentInTheWireLayout) {
  const config::RunConfig cfg = TurnRound();
  RolloutWorker worker = Worker(cfg, 4, 0);
  TransitionBuffer buffer;
  std::vector<EpisodeRecord> finished;
  worker.Step(&buffer, &finished);
  worker.Step(&buffer, &finished);
  const size_t dim = static_cast<size_t>(worker.obs_dim());
  EXPECT_EQ(buffer.state_dim, worker.obs_dim());
  EXPECT_EQ(buffer.size(), 8u);
  EXPECT_EQ(buffer.states.size(), 8 * dim);
  EXPECT_EQ(buffer.next_states.size(), 8 * dim);
  EXPECT_EQ(buffer.actions.size(), 8u);
  EXPECT_EQ(buffer.terminals.size(), 8u);
  EXPECT_EQ(worker.env_steps(), 8u);
  for (float a : buffer.actions) {
    EXPECT_GE(a, -1.0f);
    EXPECT_LE(a, 1.0f);
  }
  // The first step's next states are the second step's states (no episode
  // of turn round ends after one step).
  ASSERT_TRUE(finished.empty());
  for (size_t i = 0; i < 4 * dim; ++i) EXPECT_EQ(buffer.next_states[i], buffer.states[4 * dim + i]);
  buffer.EraseFront(4);
  EXPECT_EQ(buffer.size(), 4u);
  EXPECT_EQ(buffer.states.size(), 4 * dim);
}

TEST(Rollout, SameSeedSameTransitionsOtherActorOtherEpisodes) {
  const config::RunConfig cfg = TurnRound();
  RolloutWorker a = Worker(cfg, 2, 0), b = Worker(cfg, 2, 0), other = Worker(cfg, 2, 1);
  TransitionBuffer ta, tb, to;
  std::vector<EpisodeRecord> fa, fb, fo;
  Roll(a, 3, &ta, &fa);
  Roll(b, 3, &tb, &fb);
  EXPECT_EQ(ta.states, tb.states);
  EXPECT_EQ(ta.actions, tb.actions);
  EXPECT_EQ(ta.rewards, tb.rewards);
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].actor_episode, fb[i].actor_episode);
    EXPECT_EQ(fa[i].steps, fb[i].steps);
    EXPECT_EQ(fa[i].total_reward, fb[i].total_reward);
  }
  // Another actor index: other initial conditions and other noise.
  RolloutWorker first = Worker(cfg, 2, 0);
  TransitionBuffer tf;
  std::vector<EpisodeRecord> ff;
  first.Step(&tf, &ff);
  other.Step(&to, &fo);
  EXPECT_NE(tf.states, to.states);
  EXPECT_NE(tf.actions, to.actions);
}

TEST(Rollout, FinishedEpisodesAreNumberedAndRestarted) {
  const config::RunConfig cfg = TurnRound();
  RolloutWorker worker = Worker(cfg, 3, 0);
  TransitionBuffer buffer;
  std::vector<EpisodeRecord> finished;
  Roll(worker, 5, &buffer, &finished);
  std::vector<bool> seen(worker.episodes_started(), false);
  double steps = 0;
  for (const EpisodeRecord& e : finished) {
    ASSERT_LT(e.actor_episode, seen.size());
    EXPECT_FALSE(seen[e.actor_episode]) << "episode " << e.actor_episode << " twice";
    seen[e.actor_episode] = true;
    EXPECT_GE(e.steps, 1);
    EXPECT_NE(e.outcome, Outcome::kNone);
    EXPECT_TRUE(std::isfinite(e.total_reward));
    steps += e.steps;
  }
  // Every finished episode was replaced: 3 running, all the others done.
  EXPECT_EQ(worker.episodes_started(), finished.size() + 3);
  EXPECT_LE(steps, static_cast<double>(worker.env_steps()));
}

config::RunConfig TurnRoundRepeating(int repeat) {
  auto cfg = config::BuildConfig("", config::TURN_ROUND,
                                 {"agent.action_repeat=" + std::to_string(repeat)});
  EXPECT_TRUE(cfg.ok()) << cfg.status().message();
  return cfg.ok() ? *cfg : config::RunConfig();
}

TEST(Rollout, ActionRepeatHoldsTheActionAndSumsTheDiscountedRewards) {
  // One environment deciding every 3 steps: replaying its first episode
  // step by step with the held actions gives each transition's reward
  // (sum_i gamma^i r_i over the block), its next state and its terminal.
  constexpr int kRepeat = 3;
  const config::RunConfig cfg = TurnRoundRepeating(kRepeat);
  RolloutWorker worker = Worker(cfg, 1, 0);
  TransitionBuffer buffer;
  std::vector<EpisodeRecord> finished;
  Roll(worker, 1, &buffer, &finished);
  const int steps = finished[0].steps;
  const size_t blocks = static_cast<size_t>((steps + kRepeat - 1) / kRepeat);
  ASSERT_GE(buffer.size(), blocks);
  EXPECT_EQ(worker.env_steps() % kRepeat, 0u);

  const EnvParams params = EnvParams::FromConfig(cfg);
  VecEnv env(params, 1);
  env.Reset(0, cfg.seed(), 0);  // actor 0's episode 0
  const size_t dim = static_cast<size_t>(env.obs_dim());
  std::vector<float> obs(dim);
  StepOutput out;
  double reward = 0, discount = 1;
  size_t block = 0;
  int seen_steps = 0;
  for (int t = 0; t < steps; ++t) {
    if (t % kRepeat == 0) {
      env.Observe(obs.data());
      for (size_t d = 0; d < dim; ++d) ASSERT_EQ(buffer.states[block * dim + d], obs[d]) << t;
      reward = 0, discount = 1;
    }
    const float a = buffer.actions[block];
    env.Step(&a, &out);
    ++seen_steps;
    reward += discount * out.reward[0];
    discount *= cfg.agent().gamma();
    if (out.done[0] || (t + 1) % kRepeat == 0) {
      EXPECT_NEAR(buffer.rewards[block], reward, 1e-6) << "block " << block;
      for (size_t d = 0; d < dim; ++d) {
        EXPECT_EQ(buffer.next_states[block * dim + d], out.next_obs[d]) << "block " << block;
      }
      EXPECT_EQ(buffer.terminals[block], out.terminal[0]) << "block " << block;
      ++block;
    }
    if (out.done[0]) break;
  }
  EXPECT_EQ(seen_steps, steps);
  EXPECT_EQ(block, blocks);
}

// A policy trained with action repeat is tested and validated deciding
// every eval.action_repeat steps: by default every step, with 0 as trained.
TEST(Rollout, EvaluationDecidesEveryEvalActionRepeatSteps) {
  config::RunConfig cfg = TurnRoundRepeating(4);
  EXPECT_EQ(EnvParams::ForEvaluation(cfg).action_repeat, 1);
  EXPECT_EQ(EnvParams::FromConfig(cfg).action_repeat, 4);  // the actors' rollouts
  cfg.mutable_eval()->set_action_repeat(0);
  EXPECT_EQ(EnvParams::ForEvaluation(cfg).action_repeat, 4);
  cfg.mutable_eval()->set_action_repeat(2);
  EXPECT_EQ(EnvParams::ForEvaluation(cfg).action_repeat, 2);
  EXPECT_EQ(EnvParams::ForEvaluation(config::DefaultConfig(config::DROP)).action_repeat, 1);
  EXPECT_EQ(EnvParams::FromConfig(config::DefaultConfig(config::DROP)).action_repeat, 4);
}

TEST(Rollout, ActionRepeatHoldsInEvaluationAndBootstrapsWithGammaToTheK) {
  const config::RunConfig cfg = TurnRoundRepeating(4);
  EnvParams params = EnvParams::FromConfig(cfg);
  EXPECT_EQ(params.action_repeat, 4);
  Mlp actor = MakeInitialActor(cfg);
  EvalOptions options;
  options.episodes = 4;
  options.trace_episodes = 4;
  const EvalResult r = Evaluate(params, options, MlpPolicy(&actor));
  int changes_inside_blocks = 0, changes_at_decisions = 0;
  for (const EpisodeTrace& t : r.traces) {
    for (size_t i = 1; i < t.actions.size(); ++i) {
      if (t.actions[i] == t.actions[i - 1]) continue;
      (i % 4 == 0 ? changes_at_decisions : changes_inside_blocks) += 1;
    }
  }
  EXPECT_EQ(changes_inside_blocks, 0);
  EXPECT_GT(changes_at_decisions, 0);  // the untrained actor does change its mind
  // The bounds of a transition's reward cover k steps of shaping.
  const ValueBounds one = ValueBoundsOf(EnvParams::FromConfig(TurnRound()));
  const ValueBounds four = ValueBoundsOf(params);
  EXPECT_LT(four.reward_lo, one.reward_lo);
  EXPECT_GT(four.reward_hi, one.reward_hi);
}

TEST(Rollout, ActionRepeatMustDivideTheStepLimit) {
  auto bad = config::BuildConfig("", config::TURN_ROUND, {"agent.action_repeat=7"});
  ASSERT_FALSE(bad.ok());  // turn round's 300 steps
  EXPECT_NE(bad.status().message().find("env.max_steps (300) must be a multiple of "
                                        "agent.action_repeat (7)"),
            std::string::npos)
      << bad.status().message();
  EXPECT_FALSE(config::BuildConfig("", config::TURN_ROUND, {"agent.action_repeat=0"}).ok());
  EXPECT_TRUE(config::BuildConfig("", config::DROP, {"agent.action_repeat=4"}).ok());
}

}  // namespace
}  // namespace airdrop
