#include "common/sim/drop_planner.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/rl/baselines.h"
#include "common/rl/evaluation.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks.h"
#include "common/sim/tasks/drop.h"
#include "common/sim/uav_env.h"
#include "tests/common/drop_sim.h"

namespace airdrop {
namespace {

using testing::DropInitialState;
using testing::DropRunResult;
using testing::DropScenario;
using testing::RunDropEpisodes;
using testing::WriteDropObservation;

// The guidance task's model (v, Ny_max, T, airspace, 60 km d_LOS scale);
// with task GUIDANCE ProportionalPolicy reads delta_psi from row 1, where
// the drop observation has it too.
EnvParams DropParams() { return EnvParams::FromConfig(config::DefaultConfig(config::GUIDANCE)); }

double TightestRadius(const EnvParams& p) { return p.speed * p.speed / (p.gravity * p.ny_max); }

TEST(CrabHeading, HoldsTheTrackByTurningIntoTheCrossWind) {
  const double v = 200.0;
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const double track = rng.Uniform(0.0, kTwoPi);
    const double speed = rng.Uniform(0.0, 30.0), direction = rng.Uniform(0.0, kTwoPi);
    const double wind_x = speed * std::cos(direction), wind_z = speed * std::sin(direction);
    const double psi = CrabHeading(track, wind_x, wind_z, v);
    EXPECT_NEAR(WrapPi(GroundTrack(psi, wind_x, wind_z, v) - track), 0.0, 1e-9);
    // Wind blowing towards the right of the track: the nose turns left.
    const double across = -wind_x * std::sin(track) + wind_z * std::cos(track);
    if (std::abs(across) > 1e-6) {
      EXPECT_EQ(WrapPi(psi - track) < 0.0, across > 0.0);
    }
  }
  EXPECT_NEAR(CrabHeading(1.0, 0.0, 0.0, v), 1.0, 1e-15);
  // Heading North in a 10 m/s wind towards the East: 2.87 degrees left.
  EXPECT_NEAR(CrabHeading(0.0, 0.0, 10.0, v), kTwoPi - std::asin(0.05), 1e-12);
}

TEST(PlanMovingGoal, WithoutWindIsTheShortestPath) {
  const double v = 200.0, radius = 1500.0;
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const Pose start{rng.Uniform(-1e4, 1e4), rng.Uniform(-1e4, 1e4), rng.Uniform(0.0, kTwoPi)};
    const double gx = rng.Uniform(-3e4, 3e4), gz = rng.Uniform(-3e4, 3e4);
    const double track = rng.Uniform(0.0, kTwoPi);
    const MovingGoalPlan plan = PlanMovingGoal(start, gx, gz, track, 0.0, 0.0, v, radius);
    const DubinsPath path = ShortestDubinsPath(start, {gx, gz, track}, radius);
    ASSERT_TRUE(plan.found);
    EXPECT_NEAR(plan.time, path.length() / v, 1e-3);
    EXPECT_NEAR(plan.path.length(), path.length(), 0.1);
  }
}

// Random starts, ground goals and winds up to 15 m/s; the plans are flown
// open loop in the air mass and drifted by the wind.
TEST(PlanMovingGoal, FlownInTheAirAndDriftedItEndsOnTheGoalOnTheRunInTrack) {
  const double v = 200.0, radius = 1500.0;
  Rng rng(3);
  int jumps = 0;
  const int cases = 1000;
  for (int i = 0; i < cases; ++i) {
    const Pose start{0.0, 0.0, rng.Uniform(0.0, kTwoPi)};
    const double range = rng.Uniform(500.0, 40000.0), bearing = rng.Uniform(0.0, kTwoPi);
    const double gx = range * std::cos(bearing), gz = range * std::sin(bearing);
    const double track = rng.Uniform(0.0, kTwoPi);
    const double wind = rng.Uniform(0.0, 15.0), direction = rng.Uniform(0.0, kTwoPi);
    const double wx = wind * std::cos(direction), wz = wind * std::sin(direction);
    const MovingGoalPlan plan = PlanMovingGoal(start, gx, gz, track, wx, wz, v, radius);
    ASSERT_TRUE(plan.found);
    ASSERT_LE(plan.path.length(), v * plan.time + 0.1);
    // Where the best word changes the length can jump below v t: the path
    // is then shorter than the time allows (the next step replans anyway).
    if (plan.path.length() < v * plan.time - 0.1) {
      ++jumps;
      continue;
    }
    const Pose end_air = SamplePath(plan.path, v * plan.time);
    EXPECT_NEAR(end_air.x + wx * plan.time, gx, 0.2);
    EXPECT_NEAR(end_air.z + wz * plan.time, gz, 0.2);
    const double final_heading = SamplePath(plan.path, plan.path.length()).psi;
    EXPECT_NEAR(WrapPi(GroundTrack(final_heading, wx, wz, v) - track), 0.0, 1e-9);
    // The environment's own integrator, with the wind in the state, flying
    // each segment at its overload in a whole number of steps, agrees.
    EnvParams p = DropParams();
    UavState s;
    s.psi = start.psi;
    s.wind_x = wx;
    s.wind_z = wz;
    for (int k = 0; k < 3; ++k) {
      const double length = plan.path.lengths[static_cast<size_t>(k)];
      if (length <= 0.0) continue;
      const SegmentType type = plan.path.segment(k);
      const double ns =
          type == SegmentType::kStraight
              ? 0.0
              : (type == SegmentType::kRight ? 1.0 : -1.0) * v * v / (p.gravity * radius);
      const int steps = 1 + static_cast<int>(length / 50.0);
      p.step_s = length / v / steps;
      for (int j = 0; j < steps; ++j) s = Propagate(s, ns, p);
    }
    EXPECT_NEAR(s.x, gx, 0.2);
    EXPECT_NEAR(s.z, gz, 0.2);
    EXPECT_NEAR(WrapPi(GroundTrack(s.psi, wx, wz, v) - track), 0.0, 1e-6);
  }
  std::printf("moving goal: %d of %d plans at a jump of the length\n", jumps, cases);
  EXPECT_LE(jumps, cases / 20);
}

TEST(PlanMovingGoal, FindsTheEarliestTime) {
  const double v = 200.0, radius = 1500.0;
  Rng rng(4);
  for (int i = 0; i < 100; ++i) {
    const Pose start{0.0, 0.0, rng.Uniform(0.0, kTwoPi)};
    const double range = rng.Uniform(500.0, 15000.0), bearing = rng.Uniform(0.0, kTwoPi);
    const double gx = range * std::cos(bearing), gz = range * std::sin(bearing);
    const double track = rng.Uniform(0.0, kTwoPi);
    const double wind = rng.Uniform(0.0, 15.0), direction = rng.Uniform(0.0, kTwoPi);
    const double wx = wind * std::cos(direction), wz = wind * std::sin(direction);
    const MovingGoalPlan plan = PlanMovingGoal(start, gx, gz, track, wx, wz, v, radius);
    const double psi_goal = CrabHeading(track, wx, wz, v);
    // No earlier time on a fine grid has a path short enough.
    for (int k = 0; k < 400; ++k) {
      const double t = plan.time * k / 400.0 - 1e-3;
      if (t < 0.0) continue;
      const double length =
          ShortestDubinsPath(start, {gx - wx * t, gz - wz * t, psi_goal}, radius).length();
      EXPECT_GT(length, v * t) << "case " << i << " t " << t << " of " << plan.time;
    }
  }
}

// An observation column of a UAV at (0, 0) heading `psi`, the drop point at
// (drop_x, drop_z), run-in heading psi_run, wind (wx, wz).
std::array<float, kDropPlannerObservationRows> Observe(double psi, double drop_x, double drop_z,
                                                       double psi_run, double wx, double wz) {
  UavState s;
  s.psi = psi;
  s.target_x = drop_x;
  s.target_z = drop_z;
  s.psi_run = psi_run;
  s.wind_x = wx;
  s.wind_z = wz;
  std::array<float, kDropPlannerObservationRows> obs{};
  WriteDropObservation(s, DropParams(), obs.data());
  return obs;
}

TEST(DubinsDropPlanner, OnTheRunInLineWithoutWindFliesStraight) {
  const DubinsDropPlanner planner(DropParams(), {});
  for (const double before : {8000.0, 1500.0, 400.0}) {
    const double psi_run = 0.7;
    const auto obs =
        Observe(psi_run, before * std::cos(psi_run), before * std::sin(psi_run), psi_run, 0.0, 0.0);
    const DubinsDropPlanner::Decision d = planner.Decide(obs.data());
    EXPECT_NEAR(d.action, 0.0, 1e-4) << before;
    // Established on the run-in: line following.
    EXPECT_EQ(d.line_following, before < 3000.0) << before;
  }
}

TEST(DubinsDropPlanner, CrabsIntoACrossWindOnTheRunIn) {
  const DubinsDropPlanner planner(DropParams(), {});
  const double psi_run = 0.0, before = 1500.0;
  // Wind 10 m/s towards the East, across the northbound run-in from the left.
  const double wz = 10.0;
  const auto nose_on_track = Observe(psi_run, before, 0.0, psi_run, 0.0, wz);
  EXPECT_LT(planner.Action(nose_on_track.data()), -0.1);  // turns left, into the wind
  const double crab = CrabHeading(psi_run, 0.0, wz, 200.0);
  const auto crabbed = Observe(crab, before, 0.0, psi_run, 0.0, wz);
  EXPECT_NEAR(planner.Action(crabbed.data()), 0.0, 1e-3);  // holds the crab
}

TEST(DubinsDropPlanner, TurnsTowardsTheSideTheRunInComesFrom) {
  // The drop point 20 km ahead; a run-in towards the East comes from the
  // West: the first turn is to the left, and its mirror image to the right.
  const DubinsDropPlanner planner(DropParams(), {});
  const auto from_west = Observe(0.0, 20000.0, 0.0, 0.5 * kPi, 0.0, 0.0);
  const auto from_east = Observe(0.0, 20000.0, 0.0, 1.5 * kPi, 0.0, 0.0);
  EXPECT_LT(planner.Action(from_west.data()), 0.0);
  EXPECT_GT(planner.Action(from_east.data()), 0.0);
}

TEST(DubinsDropPlanner, MirroredObservationGivesTheOppositeAction) {
  const EnvParams p = DropParams();
  const DubinsDropPlanner planner(p, {});
  DropScenario scenario;
  scenario.params = p;
  int mismatches = 0;
  const int cases = 500;
  for (int i = 0; i < cases; ++i) {
    const UavState s = DropInitialState(scenario, 31, static_cast<uint64_t>(i));
    std::array<float, kDropPlannerObservationRows> obs{}, mirrored{};
    WriteDropObservation(s, p, obs.data());
    mirrored = obs;
    for (const int row : {1, 2, 3, 4, 6}) {
      mirrored[static_cast<size_t>(row)] = -obs[static_cast<size_t>(row)];
    }
    const double a = planner.Action(obs.data()), b = planner.Action(mirrored.data());
    mismatches += std::abs(a + b) > 1e-4 ? 1 : 0;
  }
  // Only a near tie between a left and a right plan may break the symmetry.
  EXPECT_LE(mismatches, cases / 100);
}

TEST(DubinsDropPolicy, ActsPerColumnAndIgnoresFurtherRows) {
  const EnvParams p = DropParams();
  const BatchPolicy policy = DubinsDropPolicy(p);
  const DubinsDropPlanner planner(p, {});
  DropScenario scenario;
  scenario.params = p;
  const int n = 20, rows = kDropPlannerObservationRows + 2;
  std::vector<float> obs(static_cast<size_t>(n * rows), 0.0f);
  std::vector<float> expected(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    float* column = obs.data() + static_cast<ptrdiff_t>(j) * rows;
    WriteDropObservation(DropInitialState(scenario, 8, static_cast<uint64_t>(j)), p, column);
    column[rows - 2] = 123.0f;  // e.g. edge rays: not read
    column[rows - 1] = -7.0f;
    expected[static_cast<size_t>(j)] = static_cast<float>(planner.Action(column));
  }
  std::vector<float> actions(static_cast<size_t>(n), 9.0f);
  policy(ConstMatrixMap(obs.data(), rows, n), actions.data());
  for (int j = 0; j < n; ++j) {
    EXPECT_EQ(actions[static_cast<size_t>(j)], expected[static_cast<size_t>(j)]);
    EXPECT_LE(std::abs(actions[static_cast<size_t>(j)]), 1.0f);
  }
}

// Closed loop (tests/common/drop_sim.h): spec §6 episodes, the planner and
// the proportional controller on the same ones.
struct ClosedLoop {
  DropRunResult planner, proportional;
  double time_ratio = 0;  // steps to win / the Dubins time at the tightest radius, mean
};

ClosedLoop Fly(const DropScenario& scenario, int episodes, uint64_t seed,
               bool with_proportional = true) {
  ClosedLoop c;
  c.planner = RunDropEpisodes(scenario, DubinsDropPolicy(scenario.params), episodes, seed);
  if (with_proportional) {
    c.proportional = RunDropEpisodes(scenario, ProportionalPolicy(scenario.params), episodes, seed);
  }
  // The reference time: the shortest path from the start to the drop point
  // itself, in the run-in track, at the tightest radius, in the episode's
  // (mean) wind.
  double ratio = 0;
  int wins = 0;
  for (int i = 0; i < episodes; ++i) {
    const testing::DropEpisodeResult& e = c.planner.episodes[static_cast<size_t>(i)];
    if (e.outcome != Outcome::kWin) continue;
    const UavState s = DropInitialState(scenario, seed, static_cast<uint64_t>(i));
    const double reference =
        PlanMovingGoal({s.x, s.z, s.psi}, s.target_x, s.target_z, s.psi_run, s.wind_x, s.wind_z,
                       scenario.params.speed, TightestRadius(scenario.params))
            .time /
        scenario.params.step_s;
    ratio += e.steps / reference;
    ++wins;
  }
  c.time_ratio = wins ? ratio / wins : 0.0;
  return c;
}

void Print(const std::string& name, const ClosedLoop& c) {
  auto band = [&](const DropRunResult& r, double lo, double hi) {
    int n = 0, wins = 0;
    for (const testing::DropEpisodeResult& e : r.episodes) {
      if (e.wind_speed < lo || e.wind_speed >= hi) continue;
      ++n;
      wins += e.bounded_outcome() == Outcome::kWin ? 1 : 0;
    }
    return n ? static_cast<double>(wins) / n : 0.0;
  };
  std::printf(
      "%s, %zu episodes\n"
      "  planner:      win %.3f (%.3f in the airspace; by wind 0-5/5-10/10-15 m/s %.3f %.3f "
      "%.3f), mean steps to win %.1f (%.3f x the Dubins time at the tightest radius), "
      "mean |da| %.4f\n"
      "  proportional: win %.3f (%.3f in the airspace), mean steps to win %.1f\n",
      name.c_str(), c.planner.episodes.size(), c.planner.win_rate(false), c.planner.win_rate(true),
      band(c.planner, 0, 5), band(c.planner, 5, 10), band(c.planner, 10, 1e9),
      c.planner.mean_steps_to_win(), c.time_ratio, c.planner.mean_abs_action_change(),
      c.proportional.win_rate(false), c.proportional.win_rate(true),
      c.proportional.mean_steps_to_win());
}

TEST(DropClosedLoop, WithoutWindFarTargetsThePlannerWinsNearlyAll) {
  DropScenario scenario;
  scenario.params = DropParams();
  scenario.min_range_m = 10000.0;
  scenario.max_wind_mps = 0.0;
  const ClosedLoop c = Fly(scenario, 300, 990000);
  Print("no wind, drop point 10-60 km", c);
  EXPECT_GE(c.planner.win_rate(false), 0.99);
  // Some episodes cannot be won inside the airspace (a start at an edge
  // heading out, a drop point at an edge with the run-in away from it), and
  // the planner does not see the edges.
  EXPECT_GE(c.planner.win_rate(true), 0.95);
  EXPECT_LE(c.time_ratio, 1.05);
  EXPECT_LE(c.planner.mean_abs_action_change(), 0.05);
  EXPECT_LE(c.proportional.win_rate(false), 0.3);
}

TEST(DropClosedLoop, InWindUpTo15MetresPerSecondThePlannerStillWins) {
  DropScenario scenario;
  scenario.params = DropParams();
  const ClosedLoop c = Fly(scenario, 300, 990001);
  Print("wind 0-15 m/s, drop point 5-60 km", c);
  EXPECT_GE(c.planner.win_rate(false), 0.99);
  EXPECT_GE(c.planner.win_rate(true), 0.95);
  EXPECT_LE(c.time_ratio, 1.05);
  EXPECT_LE(c.planner.mean_abs_action_change(), 0.05);
  EXPECT_LE(c.proportional.win_rate(false), 0.4);
  EXPECT_GE(c.planner.win_rate(true) - c.proportional.win_rate(true), 0.5);
}

TEST(DropClosedLoop, InGustsThePlannerStillWins) {
  DropScenario scenario;
  scenario.params = DropParams();
  scenario.gusts = true;
  const ClosedLoop c = Fly(scenario, 200, 990002);
  Print("wind 0-15 m/s with OU gusts (kappa 0.1, sigma 1 m/s), drop point 5-60 km", c);
  EXPECT_GE(c.planner.win_rate(false), 0.99);
  EXPECT_GE(c.planner.win_rate(true), 0.94);
  EXPECT_LE(c.time_ratio, 1.06);
  EXPECT_LE(c.planner.mean_abs_action_change(), 0.08);
  EXPECT_LE(c.proportional.win_rate(false), 0.4);
}

TEST(DropClosedLoop, InWindsBeyondTheTasksTheWindCorrectionCarriesThePlanner) {
  // At 15 m/s replanning alone absorbs the drift (the planner fed zero wind
  // wins as often); at 25-45 m/s the air-frame plan and the crab are what
  // keeps it winning (fed zero wind it wins 73 %, the rest time out).
  DropScenario scenario;
  scenario.params = DropParams();
  scenario.min_wind_mps = 25.0;
  scenario.max_wind_mps = 45.0;
  const ClosedLoop c = Fly(scenario, 100, 990003, /*with_proportional=*/false);
  std::printf(
      "wind 25-45 m/s, drop point 5-60 km, %zu episodes: planner win %.3f, %.3f x the "
      "Dubins time at the tightest radius\n",
      c.planner.episodes.size(), c.planner.win_rate(false), c.time_ratio);
  EXPECT_GE(c.planner.win_rate(false), 0.99);
  EXPECT_LE(c.time_ratio, 1.05);
}

// The test simulator above and the model's drop task (common/sim/uav_env.cc)
// are written independently: they must agree on the observation and the
// win rule, or the closed-loop figures above say nothing about the model.
TEST(DropSimulatorAgreesWithTheModel, SameObservationRowsAndWinRule) {
  const EnvParams p = EnvParams::FromConfig(config::DefaultConfig(config::DROP));
  ASSERT_GE(ObservationSize(p), kDropPlannerObservationRows);
  VecEnv env(p, 1);
  std::vector<float> model(static_cast<size_t>(ObservationSize(p)));
  std::array<float, kDropPlannerObservationRows> sim{};
  Rng rng(4242, 0);
  int wins = 0;
  for (int i = 0; i < 2000; ++i) {
    UavState s = VecEnv::InitialState(p, 4242, static_cast<uint64_t>(i));
    s.ns = rng.Uniform(-p.ny_max, p.ny_max);
    if (i % 2 == 0) {  // half of them near the drop point, to exercise the win rule
      s.x = s.target_x + rng.Uniform(-300.0, 300.0);
      s.z = s.target_z + rng.Uniform(-300.0, 300.0);
      s.psi = WrapTwoPi(s.psi_run + rng.Uniform(-0.4, 0.4));
    }
    env.SetState(0, s);
    env.ObserveOne(0, model.data());
    WriteDropObservation(s, p, sim.data());
    for (int r = 0; r < kDropPlannerObservationRows; ++r) {
      ASSERT_NEAR(model[static_cast<size_t>(r)], sim[static_cast<size_t>(r)], 1e-6)
          << "row " << r << ", state " << i;
    }
    DropScenario sc;
    sc.params = p;
    const bool won = IsDropWin(s, p);
    EXPECT_EQ(won, DropWon(s, sc)) << "state " << i;
    wins += won ? 1 : 0;
  }
  EXPECT_GT(wins, 50) << "the near states must include wins";
}

// In the model's own drop task (Evaluate, spec §6's evaluation), on the same
// episodes: the planner far above the proportional controller.
TEST(DubinsDropPolicyInTheModel, WinsFarMoreThanTheProportionalController) {
  const EnvParams p = BaselineParams(EnvParams::FromConfig(config::DefaultConfig(config::DROP)));
  ASSERT_EQ(p.action_repeat, 1);  // drop's default holds for 4; baselines do not
  EvalOptions o;
  o.episodes = 400;
  o.seed = 515000;  // neither the evaluation (990000) nor the validation seed
  const EvalResult dubins = Evaluate(p, o, DubinsDropPolicy(p));
  const EvalResult proportional = Evaluate(p, o, ProportionalPolicy(p));
  std::printf("[drop model] Dubins %.1f %% (%.1f steps to win), proportional %.1f %%\n",
              100 * dubins.win_rate, dubins.mean_steps_to_win, 100 * proportional.win_rate);
  EXPECT_GE(dubins.win_rate, 0.93);
  EXPECT_EQ(dubins.timeouts, 0) << "the planner's losses are the airspace's edges";
  EXPECT_LT(proportional.win_rate, 0.5 * dubins.win_rate);
}

// Drop's default holds a policy's action for 4 steps; a baseline is tested
// deciding every step (BaselineParams, airdrop-eval --baseline): the same
// episodes as with action_repeat 1 given, and not those of the planner
// holding its action.
TEST(DubinsDropPolicyInTheModel, BaselinesDecideEveryStepWhateverTheTasksActionRepeat) {
  const EnvParams held = EnvParams::FromConfig(config::DefaultConfig(config::DROP));
  ASSERT_EQ(held.action_repeat, 4);
  EnvParams every_step = held;
  every_step.action_repeat = 1;
  EvalOptions o;
  o.episodes = 100;
  o.seed = 515000;
  const EvalResult baseline = Evaluate(BaselineParams(held), o, DubinsDropPolicy(held));
  const EvalResult reference = Evaluate(every_step, o, DubinsDropPolicy(every_step));
  const EvalResult holding = Evaluate(held, o, DubinsDropPolicy(held));
  EXPECT_EQ(baseline.ToJson(), reference.ToJson());
  EXPECT_NE(baseline.ToJson(), holding.ToJson()) << "holding for 4 steps changes the flights";
}

}  // namespace
}  // namespace airdrop
