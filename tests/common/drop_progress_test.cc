// Drop's reward with the Dubins planner in it (common/sim/uav_env.h,
// PlannerPath; reward.mode=progress and reward.planner_path): the planner's
// path still to fly, the progress reward along it, its bounds and its
// configuration.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/rl/baselines.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks/drop.h"
#include "common/sim/uav_env.h"
#include "tests/common/drop_fixtures.h"

namespace airdrop {
namespace {

config::RunConfig DropConfig(const std::vector<std::string>& overrides) {
  config::RunConfig cfg;
  cfg.set_task(config::DROP);
  for (const std::string& o : overrides) {
    const Status st = config::ApplyOverride(&cfg, o);
    EXPECT_TRUE(st.ok()) << o << ": " << st.message();
  }
  config::ResolveDefaults(&cfg);
  return cfg;
}

EnvParams Progress() {
  return EnvParams::FromConfig(
      DropConfig({"reward.mode=progress", "reward.w_distance=0.01", "env.wind_gusts=true"}));
}

using testing_drop::OnRunInLine;

TEST(PlannerPath, OnTheRunInLineItIsTheDistanceIntoTheDropRadius) {
  // Where a straight flight on the present track wins, the path ends where
  // it enters the drop radius (not at the drop point, which a UAV a metre
  // off the line could reach only after a loop).
  const EnvParams p = Progress();
  for (const double behind : {3000.0, 12000.0, 40000.0}) {
    EXPECT_NEAR(PlannerPath(OnRunInLine(behind, 0, 0.9), p), behind - p.drop_radius_m, 1e-6)
        << behind;
    EXPECT_NEAR(PlannerPath(OnRunInLine(behind, 150, 0.9), p),
                behind - std::sqrt(200.0 * 200.0 - 150.0 * 150.0), 1e-6)
        << behind;
  }
  // 250 m off the line, the planner's path: a little longer than the range.
  const UavState off = OnRunInLine(12000, 250, 0.9);
  EXPECT_GT(PlannerPath(off, p), 12000.0);
  EXPECT_LT(PlannerPath(off, p), 12500.0);
}

TEST(PlannerPath, ATurnAwayCostsAtLeastTheTurnBack) {
  const EnvParams p = Progress();
  const double radius = p.speed * p.speed / (p.gravity * p.ny_max);
  const UavState aligned = OnRunInLine(12000, 0, 0.9);
  UavState reversed = aligned;
  reversed.psi = WrapTwoPi(aligned.psi + kPi);
  UavState abeam = aligned;
  abeam.psi = WrapTwoPi(aligned.psi + 0.5 * kPi);
  const double straight = PlannerPath(aligned, p);
  EXPECT_GT(PlannerPath(abeam, p), straight + 0.5 * radius);
  EXPECT_GT(PlannerPath(reversed, p), straight + kPi * radius);
  // Past the drop position, going on costs a whole new approach.
  EXPECT_GT(PlannerPath(OnRunInLine(-300, 0, 0.9), p), 2.0 * kPi * radius);
}

TEST(PlannerPath, AHeadwindOnTheRunInLengthensIt) {
  const EnvParams p = Progress();
  UavState calm = OnRunInLine(20200, 0, 0.0);  // North, 20 km out of the drop radius
  UavState headwind = calm;
  headwind.wind_x = -15.0;  // from the North
  UavState tailwind = calm;
  tailwind.wind_x = 15.0;
  // Time to go times the airspeed: 20 km at 185 or 215 m/s over the ground.
  EXPECT_NEAR(PlannerPath(headwind, p), 20000 * p.speed / (p.speed - 15.0), 300);
  EXPECT_NEAR(PlannerPath(tailwind, p), 20000 * p.speed / (p.speed + 15.0), 300);
}

// Flies slot 0 with `policy` to the end of its episode and checks each
// step's reward: w_d (P(s) - P(s')) / (v T), plus the win reward, with P(s')
// of the state where the step ended, terminal or not. Returns the shaping's
// undiscounted sum and the number of steps.
struct Flight {
  double shaping_sum = 0;
  int steps = 0;
  Outcome outcome = Outcome::kNone;
  double path_start = 0, path_end = 0;
};
Flight FlyOut(VecEnv* env, const EnvParams& p, const BatchPolicy& policy) {
  StepOutput out;
  Flight f;
  f.path_start = PlannerPath(env->state(0), p);
  std::vector<float> obs(static_cast<size_t>(env->obs_dim()));
  while (true) {
    const UavState before = env->state(0);
    env->Observe(obs.data());
    float a = 0;
    policy(ConstMatrixMap(obs.data(), env->obs_dim(), 1), &a);
    env->Step(&a, &out);
    const double terminal_reward = out.outcome[0] == Outcome::kWin ? p.win_reward : 0.0;
    const double shaping = out.reward[0] - terminal_reward;
    const double expected = p.w_distance *
                            (PlannerPath(before, p) - PlannerPath(env->state(0), p)) /
                            (p.speed * p.step_s);
    EXPECT_NEAR(shaping, expected, 1e-6);
    f.shaping_sum += shaping;
    ++f.steps;
    if (out.done[0]) {
      f.outcome = out.outcome[0];
      f.path_end = PlannerPath(env->state(0), p);
      return f;
    }
  }
}

TEST(ProgressReward, IsTheProgressAlongThePlannersPathAndSumsToIt) {
  const EnvParams p = Progress();
  VecEnv env(p, 1);
  Rng rng(11);
  const BatchPolicy random = [&rng](const ConstMatrixMap& obs, float* actions) {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      actions[j] = static_cast<float>(rng.Uniform(-1.0, 1.0));
    }
  };
  for (uint64_t episode = 0; episode < 3; ++episode) {
    env.Reset(0, 21, episode);
    const Flight f = FlyOut(&env, p, random);
    // Not discounted: the sum is the whole progress, wherever it ended.
    EXPECT_NEAR(f.shaping_sum, p.w_distance * (f.path_start - f.path_end) / (p.speed * p.step_s),
                1e-4);
  }
}

TEST(ProgressReward, ThePlannerEarnsNearlyAFullStepOfProgressEveryStep) {
  // Flying the planner's own plan, its path shrinks by about v T a step
  // (less in a headwind, more in a tailwind): the reward pays for flying the
  // shortest way and little else.
  const EnvParams p = Progress();
  VecEnv env(p, 1);
  const BatchPolicy planner = DubinsDropPolicy(p);
  int wins = 0;
  double per_step = 0;
  constexpr int kEpisodes = 20;
  for (uint64_t episode = 0; episode < kEpisodes; ++episode) {
    env.Reset(0, 33, episode);
    const Flight f = FlyOut(&env, p, planner);
    if (f.outcome != Outcome::kWin) continue;
    ++wins;
    per_step += f.shaping_sum / (p.w_distance * f.steps);
    EXPECT_EQ(f.path_end, 0.0);  // the path ends where the win does
  }
  ASSERT_GE(wins, kEpisodes - 2);
  EXPECT_NEAR(per_step / wins, 1.0, 0.1);
}

TEST(ProgressReward, StaysWithinTheValueBounds) {
  const EnvParams p = Progress();
  const ValueBounds b = ValueBoundsOf(p);
  VecEnv env(p, 4);
  Rng rng(3);
  StepOutput out;
  for (int i = 0; i < 4; ++i) env.Reset(i, 9, static_cast<uint64_t>(i));
  for (int t = 0; t < 600; ++t) {
    float a[4];
    for (float& x : a) x = static_cast<float>(rng.Uniform(-1.0, 1.0));
    env.Step(a, &out);
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(out.reward[static_cast<size_t>(i)], b.reward_lo);
      EXPECT_LE(out.reward[static_cast<size_t>(i)], b.reward_hi);
      if (out.done[static_cast<size_t>(i)]) {
        env.Reset(i, 9, 100 + static_cast<uint64_t>(t) * 4 + static_cast<uint64_t>(i));
      }
    }
  }
}

TEST(PlannerPotential, ReplacesTheAimPointsPathInTheDistanceTerm) {
  const EnvParams aim = EnvParams::FromConfig(DropConfig({}));
  const EnvParams planner = EnvParams::FromConfig(DropConfig({"reward.planner_path=true"}));
  UavState s = OnRunInLine(12000, 0, 0.9);
  s.psi = WrapTwoPi(s.psi + kPi);  // flying away: the planner sees the turn back
  const DropAim point = DropAimPoint(s, aim);
  const double difference = ShapingPotential(s, aim) - ShapingPotential(s, planner);
  EXPECT_NEAR(difference,
              aim.w_distance * (PlannerPath(s, planner) - point.path_m) / aim.guidance_max_range_m,
              1e-9);
  EXPECT_GT(difference, 0.0);
}

TEST(ProgressConfig, IsForDropOnlyWithTheDistanceWeightOnly) {
  const auto fails = [](config::Task task, const std::vector<std::string>& overrides,
                        const std::string& needle) {
    config::RunConfig cfg;
    cfg.set_task(task);
    for (const std::string& o : overrides) ASSERT_TRUE(config::ApplyOverride(&cfg, o).ok()) << o;
    config::ResolveDefaults(&cfg);
    const Status st = config::Validate(cfg);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.message().find(needle), std::string::npos) << st.message();
  };
  fails(config::GUIDANCE, {"reward.mode=progress"},
        "reward.mode=progress is defined for drop only");
  fails(config::DROP, {"reward.mode=progress", "reward.w_heading=0.5"}, "reward.w_heading");
  fails(config::GUIDANCE, {"reward.planner_path=true"}, "reward.planner_path is defined for drop");
  // Unset, progress's other weights default to 0 and the configuration holds.
  EXPECT_TRUE(config::Validate(DropConfig({"reward.mode=progress"})).ok());
}

}  // namespace
}  // namespace airdrop
