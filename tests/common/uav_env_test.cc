#include "common/sim/uav_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/sim/geometry.h"
#include "common/sim/shaping.h"
#include "common/sim/tasks.h"

namespace airdrop {
namespace {

// At the centre, heading north, the target 30 km due east: 90 degrees right.
UavState HeadingNorthTargetToTheRight() {
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 50000;
  s.target_z = 80000;
  return s;
}

// The configuration's defaults of each task: EnvParams has none of its own.
EnvParams TurnRound() { return EnvParams::FromConfig(config::DefaultConfig(config::TURN_ROUND)); }
EnvParams Guidance() { return EnvParams::FromConfig(config::DefaultConfig(config::GUIDANCE)); }
EnvParams Drop() { return EnvParams::FromConfig(config::DefaultConfig(config::DROP)); }

TEST(EnvParams, DefaultsAreTheConfigurationsTurnRoundDefaults) {
  const EnvParams p;
  const EnvParams turn_round = TurnRound();
  EXPECT_EQ(p.task, config::TURN_ROUND);
  EXPECT_EQ(p.max_steps, 300);
  EXPECT_EQ(p.speed, 200.0);
  EXPECT_EQ(p.reward_mode, turn_round.reward_mode);
  EXPECT_EQ(p.w_heading, 0.25);  // README: chosen by MC win rate over the spec's probe's 0.5
  EXPECT_EQ(p.w_manoeuvre, 0.25);
  EXPECT_EQ(p.w_distance, 0.0);
  EXPECT_EQ(p.w_heading, turn_round.w_heading);
  EXPECT_EQ(p.w_manoeuvre, turn_round.w_manoeuvre);
  EXPECT_EQ(p.guidance_max_range_m, turn_round.guidance_max_range_m);
  EXPECT_EQ(p.gamma, turn_round.gamma);
  EXPECT_EQ(ObservationSize(p), 2);
}

TEST(AngleWrap, WrapsIntoHalfOpenRanges) {
  EXPECT_DOUBLE_EQ(WrapTwoPi(0.0), 0.0);
  EXPECT_NEAR(WrapTwoPi(-0.1), kTwoPi - 0.1, 1e-12);
  EXPECT_NEAR(WrapTwoPi(kTwoPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(WrapTwoPi(-5 * kTwoPi - 1.0), kTwoPi - 1.0, 1e-9);
  EXPECT_LT(WrapTwoPi(-1e-18), kTwoPi);
  EXPECT_DOUBLE_EQ(WrapPi(kPi), kPi);  // pi stays pi: range is (-pi, pi]
  EXPECT_DOUBLE_EQ(WrapPi(-kPi), kPi);
  EXPECT_NEAR(WrapPi(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(WrapPi(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(WrapPi(7 * kTwoPi + 0.3), 0.3, 1e-9);
}

TEST(Azimuth, MeasuredFromNorthClockwise) {
  EXPECT_NEAR(Azimuth(1, 0), 0.0, 1e-12);         // North
  EXPECT_NEAR(Azimuth(0, 1), 0.5 * kPi, 1e-12);   // East
  EXPECT_NEAR(Azimuth(-1, 0), kPi, 1e-12);        // South
  EXPECT_NEAR(Azimuth(0, -1), 1.5 * kPi, 1e-12);  // West
}

TEST(Propagate, StraightLineAtZeroOverload) {
  EnvParams p = TurnRound();
  UavState s;
  s.x = 1000;
  s.z = 2000;
  s.psi = 0.5 * kPi;  // East
  UavState n = Propagate(s, 0.0, p);
  EXPECT_NEAR(n.x, 1000.0, 1e-9);
  EXPECT_NEAR(n.z, 2000.0 + p.speed * p.step_s, 1e-9);
  EXPECT_NEAR(n.psi, 0.5 * kPi, 1e-15);
}

TEST(Propagate, PositiveOverloadTurnsClockwise) {
  EnvParams p = TurnRound();
  UavState s;
  s.psi = 0.0;  // North
  UavState n = Propagate(s, 1.0, p);
  EXPECT_GT(n.psi, 0.0);
  EXPECT_NEAR(n.psi, p.gravity / p.speed * p.step_s, 1e-12);
  EXPECT_GT(n.z, 0.0);  // drifts East
}

TEST(Propagate, FullCircleReturnsToStartWithTheoreticalRadius) {
  EnvParams p = TurnRound();
  const int steps = 100;
  // Overload whose turn completes exactly 2 pi in `steps` steps.
  const double ns = kTwoPi * p.speed / (p.gravity * p.step_s * steps);
  const double radius = p.speed * p.speed / (p.gravity * ns);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.3;
  // Centre of a clockwise turn lies to the right of the heading.
  const double cx = s.x + radius * std::cos(s.psi + 0.5 * kPi);
  const double cz = s.z + radius * std::sin(s.psi + 0.5 * kPi);
  UavState t = s;
  for (int i = 0; i < steps; ++i) {
    t = Propagate(t, ns, p);
    EXPECT_NEAR(std::hypot(t.x - cx, t.z - cz), radius, 1e-6 * radius) << "step " << i;
  }
  EXPECT_NEAR(t.x, s.x, 1e-6);
  EXPECT_NEAR(t.z, s.z, 1e-6);
  EXPECT_NEAR(WrapPi(t.psi - s.psi), 0.0, 1e-9);
}

TEST(Propagate, ExactArcDiffersFromEuler) {
  // A hard turn: Euler would move along the initial heading only.
  EnvParams p = TurnRound();
  UavState s;
  UavState n = Propagate(s, 3.0, p);
  const double sweep = p.gravity * 3.0 / p.speed * p.step_s;
  const double r = p.speed * p.speed / (p.gravity * 3.0);
  EXPECT_NEAR(n.x, r * std::sin(sweep), 1e-9);
  EXPECT_NEAR(n.z, r * (1.0 - std::cos(sweep)), 1e-9);
}

TEST(HeadingError, SignedTowardsTheTarget) {
  UavState s;
  s.psi = 0.0;
  s.target_x = 1000;
  s.target_z = 1000;  // 45 degrees to the right
  EXPECT_NEAR(HeadingError(s), 0.25 * kPi, 1e-12);
  s.target_z = -1000;  // to the left
  EXPECT_NEAR(HeadingError(s), -0.25 * kPi, 1e-12);
}

TEST(RewardFactors, StayInUnitInterval) {
  Rng rng(5);
  for (int i = 0; i < 100000; ++i) {
    const double dpsi = rng.Uniform(-kPi, kPi);
    const double a = rng.Uniform(-1.0, 1.0);
    const double d0 = rng.Uniform(0.0, 1e5);
    const double d1 = d0 + rng.Uniform(-100.0, 100.0);
    for (double f :
         {HeadingFactor(dpsi), ManoeuvreFactor(a, dpsi), DistanceFactor(d0, d1, 100.0)}) {
      ASSERT_GE(f, 0.0);
      ASSERT_LE(f, 1.0);
    }
  }
  EXPECT_DOUBLE_EQ(HeadingFactor(0.0), 1.0);
  EXPECT_DOUBLE_EQ(HeadingFactor(kPi), 0.0);
  EXPECT_DOUBLE_EQ(DistanceFactor(1000, 900, 100), 1.0);
  EXPECT_DOUBLE_EQ(DistanceFactor(1000, 1100, 100), 0.0);
  EXPECT_DOUBLE_EQ(ManoeuvreFactor(0.5, 0.5 * kPi), 1.0);
  EXPECT_DOUBLE_EQ(ManoeuvreFactor(-1.0, kPi), 0.0);
}

TEST(VecEnv, InitialConditionsRespectTaskRanges) {
  for (EnvParams p : {TurnRound(), Guidance()}) {
    for (uint64_t e = 0; e < 2000; ++e) {
      UavState s = VecEnv::InitialState(p, 42, e);
      ASSERT_GE(s.x, 0.0);
      ASSERT_LE(s.x, p.airspace_m);
      ASSERT_GE(s.psi, 0.0);
      ASSERT_LT(s.psi, kTwoPi);
      const double d = RangeToTarget(s);
      if (p.task == config::GUIDANCE) {
        ASSERT_GE(d, p.guidance_min_range_m);
        ASSERT_LE(d, p.guidance_max_range_m);
      } else {
        ASSERT_GE(d, p.turn_round_min_target_m);
      }
    }
  }
}

TEST(VecEnv, DeterministicForSeedAndIndependentOfWidth) {
  EnvParams p = Guidance();
  VecEnv one(p, 1), many(p, 8);
  one.Reset(0, 9, 3);
  for (int i = 0; i < 8; ++i) many.Reset(i, 9, static_cast<uint64_t>(i));
  StepOutput o1, o8;
  std::vector<float> a1(1), a8(8);
  for (int t = 0; t < 50; ++t) {
    a1[0] = std::sin(0.1f * static_cast<float>(t));
    for (int i = 0; i < 8; ++i) a8[static_cast<size_t>(i)] = (i == 3) ? a1[0] : 0.2f;
    one.Step(a1.data(), &o1);
    many.Step(a8.data(), &o8);
    ASSERT_EQ(o1.reward[0], o8.reward[3]);
    ASSERT_EQ(one.state(0).x, many.state(3).x);
  }
  EXPECT_NE(VecEnv::InitialState(p, 9, 3).x, VecEnv::InitialState(p, 10, 3).x);
}

// The drop task (spec §6) left turn round and guidance as they were. The
// values below were printed by the model before wind and drop were added
// (same seeds, same actions); the episodes are bit-identical (checked with a
// hash of every observation, reward and state over 4000 steps of 16
// environments, both reward modes, edge rays on and off), and the
// tolerances only allow for another compiler's rounding.
TEST(VecEnv, TurnRoundAndGuidanceAreTheModelBeforeWind) {
  struct Start {
    uint64_t episode;
    double x, z, psi, target_x, target_z;
  };
  const Start turn_round[] = {{0, 43715.513847243325, 38808.790972313378, 1.6259015387043685,
                               5153.8091929996699, 73570.889295678804},
                              {1, 78798.363736209416, 57872.787889071507, 0.99114461623522454,
                               21030.463617112226, 67755.849482472011},
                              {7, 80881.872194498923, 90776.938036218897, 2.4816422486492846,
                               95152.669698317375, 8275.981287649347}};
  const Start guidance[] = {{0, 43715.513847243325, 38808.790972313378, 1.6259015387043685,
                             5153.8091929996699, 73570.889295678804},
                            {1, 78798.363736209416, 57872.787889071507, 0.99114461623522454,
                             87404.759214784339, 53947.230059498652},
                            {7, 80881.872194498923, 90776.938036218897, 2.4816422486492846,
                             79063.63242366226, 57172.624609675397}};
  for (const auto& [p, starts] :
       {std::pair{TurnRound(), turn_round}, std::pair{Guidance(), guidance}}) {
    for (int k = 0; k < 3; ++k) {
      const Start& e = starts[k];
      const UavState s = VecEnv::InitialState(p, 42, e.episode);
      EXPECT_NEAR(s.x, e.x, 1e-6);
      EXPECT_NEAR(s.z, e.z, 1e-6);
      EXPECT_NEAR(s.psi, e.psi, 1e-12);
      EXPECT_NEAR(s.target_x, e.target_x, 1e-6);
      EXPECT_NEAR(s.target_z, e.target_z, 1e-6);
      EXPECT_EQ(s.wind_x, 0.0);
      EXPECT_EQ(s.wind_z, 0.0);
    }
  }
  struct Run {
    EnvParams p;
    int steps = 0;
    double x = 0, z = 0, psi = 0, total_reward = 0;
    Outcome outcome = Outcome::kNone;
  };
  for (const Run& run : {Run{TurnRound(), 15, 54896.728669264885, 57492.258644229682,
                             4.8144208708063285, 0.4970840192399919, Outcome::kWin},
                         Run{Guidance(), 200, 63186.57198798356, 46413.857727903509,
                             5.1889965939751859, -1.896683854785806, Outcome::kNone}}) {
    VecEnv env(run.p, 1);
    env.Reset(0, 42, 3);
    StepOutput out;
    double total = 0;
    int steps = 0;
    for (int t = 0; t < 200; ++t) {
      const float a = std::sin(0.07f * static_cast<float>(t));
      env.Step(&a, &out);
      total += out.reward[0];
      ++steps;
      if (out.done[0]) break;
    }
    EXPECT_EQ(steps, run.steps);
    EXPECT_NEAR(env.state(0).x, run.x, 1e-5);
    EXPECT_NEAR(env.state(0).z, run.z, 1e-5);
    EXPECT_NEAR(env.state(0).psi, run.psi, 1e-9);
    EXPECT_NEAR(total, run.total_reward, 1e-5);
    EXPECT_EQ(out.outcome[0], run.outcome);
  }
}

// Setting the wind explicitly to none (and the gust parameters, gusts off)
// flies exactly the default episodes.
TEST(VecEnv, ExplicitlyNoWindIsTheDefault) {
  for (const config::Task task : {config::TURN_ROUND, config::GUIDANCE}) {
    const StatusOr<config::RunConfig> calm = config::BuildConfig(
        "", task,
        {"env.wind_min_mps=0", "env.wind_max_mps=0", "env.wind_gusts=false",
         "env.wind_gust_sigma_mps=3", "env.wind_gust_kappa=0.5", "env.run_in_tolerance_deg=5"});
    ASSERT_TRUE(calm.ok()) << calm.status().message();
    const EnvParams a = EnvParams::FromConfig(config::DefaultConfig(task));
    const EnvParams b = EnvParams::FromConfig(*calm);
    VecEnv env_a(a, 4), env_b(b, 4);
    for (int i = 0; i < 4; ++i) {
      env_a.Reset(i, 5, static_cast<uint64_t>(i));
      env_b.Reset(i, 5, static_cast<uint64_t>(i));
    }
    StepOutput out_a, out_b;
    std::vector<float> actions(4);
    for (int t = 0; t < 500; ++t) {
      for (int i = 0; i < 4; ++i) {
        actions[static_cast<size_t>(i)] = std::sin(0.03f * static_cast<float>(t * (i + 1)));
      }
      env_a.Step(actions.data(), &out_a);
      env_b.Step(actions.data(), &out_b);
      ASSERT_EQ(out_a.reward, out_b.reward) << "step " << t;
      ASSERT_EQ(out_a.next_obs, out_b.next_obs) << "step " << t;
      ASSERT_EQ(out_a.done, out_b.done) << "step " << t;
      for (int i = 0; i < 4; ++i) ASSERT_EQ(env_a.state(i).x, env_b.state(i).x);
    }
  }
}

TEST(VecEnv, TurnRoundWinsWhenHeadingWithinOneDegree) {
  EnvParams p = TurnRound();
  p.reward_mode = config::PAPER;
  VecEnv env(p, 1);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 70000;
  s.target_z = 50000 + 20000 * std::tan(2.0 * kPi / 180.0);  // 2 degrees right
  env.SetState(0, s);
  StepOutput out;
  // One degree right in one step: N_s = dpsi v / (g T).
  const float a =
      static_cast<float>(1.2 * kPi / 180.0 * p.speed / (p.gravity * p.step_s) / p.ny_max);
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kWin);
  EXPECT_EQ(out.terminal[0], 1);
  EXPECT_EQ(out.done[0], 1);
  EXPECT_GT(out.reward[0], 1.0f);  // terminal reward 1 plus the shaping
}

TEST(VecEnv, LeavingTheAirspaceIsATerminalLoss) {
  EnvParams p = TurnRound();
  VecEnv env(p, 1);
  UavState s;
  s.x = p.airspace_m - 50.0;  // 50 m from the North edge, heading North
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 0;
  s.target_z = 50000;  // target behind: no win this step
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kOutOfBounds);
  EXPECT_EQ(out.terminal[0], 1);
}

TEST(VecEnv, TimeoutEndsEpisodeWithoutTerminal) {
  EnvParams p = TurnRound();
  p.max_steps = 3;
  VecEnv env(p, 1);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 20000;  // behind
  s.target_z = 50000;
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  for (int i = 0; i < 2; ++i) {
    env.Step(&a, &out);
    EXPECT_EQ(out.done[0], 0);
  }
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kTimeout);
  EXPECT_EQ(out.done[0], 1);
  EXPECT_EQ(out.terminal[0], 0);  // a time-out bootstraps
}

TEST(VecEnv, GuidanceWinsInsideDropRadius) {
  EnvParams p = Guidance();
  VecEnv env(p, 1);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 50250;  // 250 m ahead: one 100 m step leaves 150 m
  s.target_z = 50000;
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kWin);
  EXPECT_NEAR(out.next_obs[0], 150.0 / 60000.0, 1e-6);
}

TEST(VecEnv, PaperRewardIsWeightedFactors) {
  EnvParams p = Guidance();
  p.reward_mode = config::PAPER;
  p.w_heading = 0.5;  // not a factor of guidance's paper shaping (Eq. 16): unused
  VecEnv env(p, 1);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 60000;  // straight ahead
  s.target_z = 50000;
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  // Flying straight at the target: q = 1, m = 1 (no overload, no error).
  EXPECT_NEAR(out.reward[0], 0.5 * 1.0 + 0.5 * 1.0, 1e-6);
}

TEST(VecEnv, PaperRewardOfTurnRoundHasNoDistanceFactor) {
  EnvParams p = TurnRound();
  p.reward_mode = config::PAPER;
  p.w_heading = 0.5;
  p.w_manoeuvre = 0.25;
  p.w_distance = 0.5;  // not a factor of turn round's paper shaping (Eq. 15): unused
  VecEnv env(p, 1);
  const UavState s = HeadingNorthTargetToTheRight();
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  const double h = HeadingFactor(HeadingError(env.state(0)));
  const double m = ManoeuvreFactor(0.0, 0.5 * kPi);
  EXPECT_NEAR(out.reward[0], 0.5 * h + 0.25 * m, 1e-6);
}

TEST(VecEnv, PbrsRewardIsPotentialDifference) {
  EnvParams p = TurnRound();
  p.reward_mode = config::PBRS;
  VecEnv env(p, 1);
  const UavState s = HeadingNorthTargetToTheRight();
  env.SetState(0, s);
  auto phi = [&](const UavState& u) {
    const double d = HeadingError(u);
    return p.w_heading * HeadingFactor(d) + p.w_manoeuvre * ManoeuvreFactor(u.ns / p.ny_max, d);
  };
  const double before = phi(s);
  StepOutput out;
  const float a = 0.5f;
  env.Step(&a, &out);
  const double after = phi(env.state(0));
  EXPECT_NEAR(out.reward[0], p.gamma * after - before, 1e-6);
  // Telescoping: over an episode the shaping sums to gamma^T Phi(s_T) - Phi(s_0)
  // in discounted terms, so it cannot be farmed by never finishing.
}

TEST(VecEnv, NanActionIsCountedAndTreatedAsZero) {
  EnvParams p = TurnRound();
  VecEnv env(p, 1);
  env.Reset(0, 1, 1);
  const double psi = env.state(0).psi;
  StepOutput out;
  const float a = std::nanf("");
  env.Step(&a, &out);
  EXPECT_EQ(env.nan_actions(), 1u);
  EXPECT_DOUBLE_EQ(env.state(0).psi, psi);
  EXPECT_TRUE(std::isfinite(out.reward[0]));
}

}  // namespace
}  // namespace airdrop

namespace airdrop {
namespace {

TEST(EdgeObservation, RaysMeasureDistanceToTheBoundary) {
  EXPECT_NEAR(RayToBoundary(90000, 50000, 0.0, 100000), 10000, 1e-6);       // North
  EXPECT_NEAR(RayToBoundary(90000, 50000, kPi, 100000), 90000, 1e-6);       // South
  EXPECT_NEAR(RayToBoundary(50000, 99000, 0.5 * kPi, 100000), 1000, 1e-6);  // East
  EXPECT_NEAR(RayToBoundary(50000, 50000, 0.25 * kPi, 100000), 50000 * std::sqrt(2.0), 1e-6);
  EXPECT_EQ(RayToBoundary(-1, 50000, 0.0, 100000), 0.0);
}

TEST(EdgeObservation, AppendsThreeClippedRays) {
  EnvParams p;
  p.task = config::GUIDANCE;
  p.observe_edges = true;
  p.edge_ray_range_m = 10000;
  ASSERT_EQ(ObservationSize(p), 6);
  VecEnv env(p, 1);
  UavState s;
  s.x = 95000;  // 5 km from the North edge, heading North
  s.z = 50000;
  s.psi = 0.0;
  s.target_x = 60000;
  s.target_z = 50000;
  env.SetState(0, s);
  float obs[6];
  env.ObserveOne(0, obs);
  EXPECT_NEAR(obs[3], 0.5f, 1e-6f);                          // ahead: 5 km / 10 km
  EXPECT_NEAR(obs[4], 5000 * std::sqrt(2.0) / 10000, 1e-5);  // 45 degrees left
  EXPECT_NEAR(obs[5], 5000 * std::sqrt(2.0) / 10000, 1e-5);  // 45 degrees right
  p.observe_edges = false;
  EXPECT_EQ(ObservationSize(p), 3);
}

TEST(VecEnv, OutOfBoundsPenaltyIsTheTerminalReward) {
  EnvParams p = TurnRound();
  p.reward_mode = config::PAPER;
  p.w_heading = 0;
  p.w_manoeuvre = 0;
  p.out_of_bounds_penalty = 2.0;
  VecEnv env(p, 1);
  UavState s;
  s.x = p.airspace_m - 50.0;
  s.z = 50000;
  s.target_x = 0;
  s.target_z = 50000;
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kOutOfBounds);
  EXPECT_FLOAT_EQ(out.reward[0], -2.0f);
}

// ValueBoundsOf (what the replay accepts) holds every observation and
// reward the model produces: random bang-bang and smooth actions, every
// task (drop also with gusts, once with a clip that binds), both reward
// modes (drop has pbrs only), edge rays on and off, terminal rewards
// included.
TEST(ValueBounds, HoldEverythingTheModelProduces) {
  EnvParams drop_gusts = Drop();
  drop_gusts.wind_gusts = true;
  EnvParams drop_clipped = drop_gusts;
  drop_clipped.gust_max_mps = 2.0;
  EnvParams windy_guidance = Guidance();
  windy_guidance.wind_max_mps = 20.0;
  windy_guidance.wind_gusts = true;
  for (EnvParams p : {TurnRound(), Guidance(), windy_guidance, Drop(), drop_gusts, drop_clipped}) {
    for (config::RewardMode mode : {config::PAPER, config::PBRS}) {
      if (p.task == config::DROP && mode == config::PAPER) continue;
      for (bool edges : {false, true}) {
        p.reward_mode = mode;
        p.observe_edges = edges;
        p.out_of_bounds_penalty = 2.0;
        p.w_smoothness = 0.1;
        const ValueBounds b = ValueBoundsOf(p);
        ASSERT_EQ(static_cast<int>(b.obs_lo.size()), ObservationSize(p));
        VecEnv env(p, 16);
        Rng rng(7, static_cast<uint64_t>(mode) * 2 + edges);
        std::vector<float> obs(16 * static_cast<size_t>(ObservationSize(p))), actions(16);
        StepOutput out;
        uint64_t episode = 0, steps = 0;
        for (int i = 0; i < 16; ++i) env.Reset(i, 11, episode++);
        for (int t = 0; t < 3000; ++t) {
          for (float& a : actions) {
            a = static_cast<float>(t % 3 == 0 ? (rng.Uniform() < 0.5 ? -1.0 : 1.0)
                                              : rng.Uniform(-1, 1));
          }
          env.Step(actions.data(), &out);
          for (int i = 0; i < 16; ++i) {
            if (out.outcome[static_cast<size_t>(i)] == Outcome::kNone &&
                out.done[static_cast<size_t>(i)]) {
              continue;
            }
            ++steps;
            const float r = out.reward[static_cast<size_t>(i)];
            ASSERT_GE(r, b.reward_lo) << "task " << p.task << " mode " << mode;
            ASSERT_LE(r, b.reward_hi) << "task " << p.task << " mode " << mode;
            for (int c = 0; c < ObservationSize(p); ++c) {
              const float v =
                  out.next_obs[(static_cast<size_t>(i) * static_cast<size_t>(ObservationSize(p))) +
                               static_cast<size_t>(c)];
              ASSERT_GE(v, b.obs_lo[static_cast<size_t>(c)]) << "component " << c;
              ASSERT_LE(v, b.obs_hi[static_cast<size_t>(c)]) << "component " << c;
            }
            if (out.done[static_cast<size_t>(i)]) env.Reset(i, 11, episode++);
          }
        }
        EXPECT_GT(steps, 40000u);
        // Tight enough to matter: 5 per step is outside for the defaults.
        EXPECT_LT(b.reward_hi, 5.0);
        if (p.task == config::DROP) {
          // The wind rows: the strongest wind the model can produce.
          const float wind = static_cast<float>(WindSpeedBound(p) / p.speed);
          EXPECT_NEAR(b.obs_hi[5], wind, 2e-4f);
          EXPECT_NEAR(b.obs_lo[6], -wind, 2e-4f);
        }
      }
    }
  }
}

}  // namespace
}  // namespace airdrop
