// The drop task of spec §6 (common/sim/uav_env.h): wind and gusts, the ground
// track, the win rule, initial conditions, the observation, the pbrs
// potential and its aim point, and the evaluation's wind bands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/rl/baselines.h"
#include "common/rl/evaluation.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks.h"
#include "common/sim/tasks/drop.h"
#include "common/sim/uav_env.h"
#include "tests/common/drop_fixtures.h"

namespace airdrop {
namespace {

constexpr double kDeg = kPi / 180.0;

// Drop with its pbrs shaping on the aim point (reward.mode=pbrs, guidance's
// weights), which the potential's tests below are about; the default
// progress reward is tested in drop_progress_test.cc.
EnvParams Drop() {
  config::RunConfig cfg;
  cfg.set_task(config::DROP);
  cfg.mutable_reward()->set_mode(config::PBRS);
  cfg.mutable_reward()->set_w_heading(0.5);
  cfg.mutable_reward()->set_w_distance(0.5);
  cfg.mutable_reward()->set_w_manoeuvre(0.5);
  config::ResolveDefaults(&cfg);
  return EnvParams::FromConfig(cfg);
}
EnvParams Guidance() { return EnvParams::FromConfig(config::DefaultConfig(config::GUIDANCE)); }

EnvParams DropWithGusts() {
  EnvParams p = Drop();
  p.wind_gusts = true;
  return p;
}

// In the middle of the airspace, the drop position 250 m ahead on the
// run-in heading (North): one straight 100 m step later it is 150 m ahead.
UavState ShortFinal() {
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.psi = 0.0;
  s.psi_run = 0.0;
  s.target_x = 50250;
  s.target_z = 50000;
  return s;
}

// ---------------------------------------------------------------------------
// Wind and ground track.

TEST(DropWind, AStraightStepDriftsByTheWind) {
  const EnvParams p = Drop();
  UavState s;
  s.x = 30000;
  s.z = 40000;
  s.psi = 0.5 * kPi;  // East
  s.wind_x = 10.0;    // towards North
  s.wind_z = -5.0;    // towards West
  const UavState n = Propagate(s, 0.0, p);
  // v T along the heading plus W T.
  EXPECT_NEAR(n.x, 30000 + 10.0 * p.step_s, 1e-9);
  EXPECT_NEAR(n.z, 40000 + p.speed * p.step_s - 5.0 * p.step_s, 1e-9);
  EXPECT_EQ(n.psi, s.psi);  // wind moves the UAV, it does not turn it
}

TEST(DropWind, ATurnDriftsByTheWindToo) {
  const EnvParams p = Drop();
  UavState calm;
  calm.x = 30000;
  calm.z = 40000;
  calm.psi = 1.0;
  UavState windy = calm;
  windy.wind_x = -7.0;
  windy.wind_z = 12.0;
  const UavState a = Propagate(calm, 2.0, p), b = Propagate(windy, 2.0, p);
  EXPECT_NEAR(b.x - a.x, -7.0 * p.step_s, 1e-9);
  EXPECT_NEAR(b.z - a.z, 12.0 * p.step_s, 1e-9);
  EXPECT_EQ(b.psi, a.psi);
}

TEST(DropWind, GroundTrackIsTheAzimuthOfTheGroundVelocity) {
  const EnvParams p = Drop();
  UavState s;
  s.psi = 0.3;
  EXPECT_NEAR(GroundTrack(s, p), 0.3, 1e-12);  // no wind: the heading
  s.psi = 0.0;
  s.wind_z = 20.0;  // crosswind from the left
  EXPECT_NEAR(GroundTrack(s, p), std::atan2(20.0, p.speed), 1e-12);
  // Crabbing into the wind puts the track back on North.
  s.psi = kTwoPi - std::asin(20.0 / p.speed);
  EXPECT_NEAR(WrapPi(GroundTrack(s, p)), 0.0, 1e-12);
  // A tailwind leaves the track, a head-on wind too (it stays below v).
  s.psi = 0.5 * kPi;
  s.wind_z = -15.0;
  s.wind_x = 0.0;
  EXPECT_NEAR(GroundTrack(s, p), 0.5 * kPi, 1e-12);
}

// ---------------------------------------------------------------------------
// The win rule.

TEST(DropWin, NeedsTheRadiusAndTheRunInHeading) {
  const EnvParams p = Drop();
  UavState s = ShortFinal();
  s.x = s.target_x - 150.0;
  EXPECT_TRUE(IsDropWin(s, p));
  s.psi = 9.5 * kDeg;  // within the 10 degrees
  EXPECT_TRUE(IsDropWin(s, p));
  s.psi = kTwoPi - 9.5 * kDeg;
  EXPECT_TRUE(IsDropWin(s, p));
  s.psi = 10.5 * kDeg;  // inside 200 m but misaligned
  EXPECT_FALSE(IsDropWin(s, p));
  s.psi = kPi;  // against the run-in heading
  EXPECT_FALSE(IsDropWin(s, p));
  s.psi = 0.0;
  s.x = s.target_x - 210.0;  // aligned but outside the radius
  EXPECT_FALSE(IsDropWin(s, p));
}

TEST(DropWin, TestsTheGroundTrackNotTheHeading) {
  EnvParams p = Drop();
  p.run_in_tolerance_rad = 2.0 * kDeg;
  UavState s = ShortFinal();
  s.x = s.target_x - 150.0;
  s.wind_z = 15.0;  // the nose on psi_run, the track 4.3 degrees off it
  EXPECT_FALSE(IsDropWin(s, p));
  s.psi = kTwoPi - std::asin(15.0 / p.speed);  // crabbed: the track on psi_run
  EXPECT_TRUE(IsDropWin(s, p));
}

TEST(DropWin, AStepThatEndsAlignedInsideTheRadiusWins) {
  const EnvParams p = Drop();
  VecEnv env(p, 1);
  env.SetState(0, ShortFinal());
  StepOutput out;
  const float a = 0.0f;
  env.Step(&a, &out);
  EXPECT_EQ(out.outcome[0], Outcome::kWin);
  EXPECT_EQ(out.terminal[0], 1);
  // pbrs with Phi = 0 at the terminal state: the win reward minus Phi(s).
  EXPECT_NEAR(out.reward[0], p.win_reward - ShapingPotential(ShortFinal(), p), 1e-6);
}

TEST(DropWin, CrossingTheDropPositionMisalignedDoesNotWin) {
  const EnvParams p = Drop();
  VecEnv env(p, 1);
  UavState s = ShortFinal();
  s.psi_run = 0.5 * kPi;  // run in towards East, but the UAV flies North through it
  env.SetState(0, s);
  StepOutput out;
  const float a = 0.0f;
  int inside = 0;
  for (int t = 0; t < 6; ++t) {
    env.Step(&a, &out);
    EXPECT_EQ(out.outcome[0], Outcome::kNone) << "step " << t;
    inside += RangeToTarget(env.state(0)) <= p.drop_radius_m ? 1 : 0;
  }
  EXPECT_GE(inside, 3);  // it was inside the radius, misaligned
}

TEST(DropWin, TimeOutAt1500StepsIsNotTerminal) {
  const EnvParams p = Drop();
  EXPECT_EQ(p.max_steps, 1500);
  VecEnv env(p, 1);
  UavState s;
  s.x = 50000;
  s.z = 50000;
  s.target_x = 70000;
  s.target_z = 50000;
  env.SetState(0, s);
  StepOutput out;
  const float a = 1.0f;  // circles of 1.36 km: never near the drop position
  for (int t = 0; t < p.max_steps; ++t) {
    env.Step(&a, &out);
    if (t + 1 < p.max_steps) {
      ASSERT_EQ(out.done[0], 0) << "step " << t;
    }
  }
  EXPECT_EQ(out.outcome[0], Outcome::kTimeout);
  EXPECT_EQ(out.terminal[0], 0);
}

// ---------------------------------------------------------------------------
// Initial conditions.

TEST(DropInitialState, RangesAndSpreads) {
  const EnvParams p = Drop();
  EXPECT_EQ(p.wind_min_mps, 0.0);
  EXPECT_EQ(p.wind_max_mps, 15.0);
  double run_cos = 0, run_sin = 0, wind_cos = 0, wind_sin = 0, speed_sum = 0;
  double speed_lo = 1e9, speed_hi = 0;
  int quadrant[4] = {0, 0, 0, 0};
  const int n = 4000;
  for (int e = 0; e < n; ++e) {
    const UavState s = VecEnv::InitialState(p, 42, static_cast<uint64_t>(e));
    const double d = RangeToTarget(s);
    ASSERT_GE(d, p.guidance_min_range_m);
    ASSERT_LE(d, p.guidance_max_range_m);
    ASSERT_GE(s.psi_run, 0.0);
    ASSERT_LT(s.psi_run, kTwoPi);
    const double speed = std::hypot(s.wind_mean_x, s.wind_mean_z);
    ASSERT_LE(speed, p.wind_max_mps + 1e-12);
    ASSERT_EQ(s.wind_x, s.wind_mean_x);  // gusts start at 0
    ASSERT_EQ(s.wind_z, s.wind_mean_z);
    ASSERT_EQ(s.gust_x, 0.0);
    speed_lo = std::min(speed_lo, speed);
    speed_hi = std::max(speed_hi, speed);
    speed_sum += speed;
    run_cos += std::cos(s.psi_run);
    run_sin += std::sin(s.psi_run);
    wind_cos += s.wind_mean_x / speed;
    wind_sin += s.wind_mean_z / speed;
    ++quadrant[std::min(3, static_cast<int>(s.psi_run / (0.5 * kPi)))];
  }
  // Uniform speed in [0, 15]: mean 7.5 (sd of the mean 0.07).
  EXPECT_NEAR(speed_sum / n, 7.5, 0.3);
  EXPECT_LT(speed_lo, 0.1);
  EXPECT_GT(speed_hi, 14.9);
  // Uniform directions: mean resultant length about 1 / sqrt(n) = 0.016.
  EXPECT_LT(std::hypot(run_cos, run_sin) / n, 0.05);
  EXPECT_LT(std::hypot(wind_cos, wind_sin) / n, 0.05);
  for (int q : quadrant) EXPECT_NEAR(q, n / 4.0, n / 20.0);
}

TEST(DropInitialState, StartsWhereGuidanceStarts) {
  EnvParams windy_guidance = Guidance();
  windy_guidance.wind_min_mps = 5.0;
  windy_guidance.wind_max_mps = 10.0;
  for (uint64_t e = 0; e < 200; ++e) {
    const UavState g = VecEnv::InitialState(Guidance(), 7, e);
    for (const UavState& s :
         {VecEnv::InitialState(Drop(), 7, e), VecEnv::InitialState(windy_guidance, 7, e)}) {
      ASSERT_EQ(s.x, g.x);
      ASSERT_EQ(s.z, g.z);
      ASSERT_EQ(s.psi, g.psi);
      ASSERT_EQ(s.target_x, g.target_x);
      ASSERT_EQ(s.target_z, g.target_z);
    }
    // Guidance has no wind unless configured; then within its range.
    EXPECT_EQ(g.wind_x, 0.0);
    EXPECT_EQ(g.psi_run, 0.0);
    const UavState w = VecEnv::InitialState(windy_guidance, 7, e);
    const double speed = std::hypot(w.wind_x, w.wind_z);
    EXPECT_GE(speed, 5.0 - 1e-9);
    EXPECT_LE(speed, 10.0 + 1e-9);
  }
}

// ---------------------------------------------------------------------------
// Determinism and gusts.

TEST(DropVecEnv, EpisodeReplaysBitForBitWhateverTheWidth) {
  for (const EnvParams& p : {Drop(), DropWithGusts()}) {
    VecEnv one(p, 1), many(p, 8);
    one.Reset(0, 9, 3);
    for (int i = 0; i < 8; ++i) many.Reset(i, 9, static_cast<uint64_t>(i));
    StepOutput o1, o8;
    std::vector<float> a1(1), a8(8);
    for (int t = 0; t < 300; ++t) {
      a1[0] = std::sin(0.1f * static_cast<float>(t));
      for (int i = 0; i < 8; ++i) a8[static_cast<size_t>(i)] = (i == 3) ? a1[0] : -0.3f;
      one.Step(a1.data(), &o1);
      many.Step(a8.data(), &o8);
      ASSERT_EQ(o1.reward[0], o8.reward[3]) << "step " << t;
      ASSERT_EQ(one.state(0).x, many.state(3).x);
      ASSERT_EQ(one.state(0).wind_x, many.state(3).wind_x);
      ASSERT_EQ(one.state(0).wind_z, many.state(3).wind_z);
      for (int c = 0; c < ObservationSize(p); ++c) {
        ASSERT_EQ(o1.next_obs[static_cast<size_t>(c)],
                  o8.next_obs[static_cast<size_t>(3 * ObservationSize(p) + c)]);
      }
      if (o1.done[0]) break;
    }
  }
}

TEST(DropGusts, OffByDefaultTheWindStaysTheEpisodesMean) {
  const EnvParams p = Drop();
  EXPECT_FALSE(p.wind_gusts);
  VecEnv env(p, 1);
  env.Reset(0, 3, 1);
  const UavState start = env.state(0);
  ASSERT_GT(std::hypot(start.wind_x, start.wind_z), 0.0);
  StepOutput out;
  const float a = 0.2f;
  for (int t = 0; t < 200; ++t) {
    env.Step(&a, &out);
    ASSERT_EQ(env.state(0).wind_x, start.wind_x);
    ASSERT_EQ(env.state(0).wind_z, start.wind_z);
    ASSERT_EQ(env.state(0).gust_x, 0.0);
    if (out.done[0]) break;
  }
}

// Flies circles far from any edge and collects the gusts of 16 slots.
struct GustSamples {
  std::vector<double> x, z;  // by slot, then step
  double largest = 0;
  bool wind_is_mean_plus_gust = true;
};
GustSamples CollectGusts(const EnvParams& p, int steps) {
  EnvParams q = p;
  q.airspace_m = 1e7;
  q.max_steps = steps + 1;
  const int slots = 16;
  VecEnv env(q, slots);
  for (int i = 0; i < slots; ++i) {
    UavState s;
    s.x = s.z = 5e6;
    s.target_x = s.target_z = 1e6;
    s.wind_mean_x = s.wind_x = 3.0;
    s.wind_mean_z = s.wind_z = -2.0;
    env.SetState(i, s, 100 + static_cast<uint64_t>(i));
  }
  std::vector<float> actions(slots, 1.0f);
  StepOutput out;
  GustSamples g;
  for (int t = 0; t < steps; ++t) {
    env.Step(actions.data(), &out);
    for (int i = 0; i < slots; ++i) {
      const UavState& s = env.state(i);
      g.x.push_back(s.gust_x);
      g.z.push_back(s.gust_z);
      g.largest = std::max({g.largest, std::abs(s.gust_x), std::abs(s.gust_z)});
      g.wind_is_mean_plus_gust =
          g.wind_is_mean_plus_gust && s.wind_x == 3.0 + s.gust_x && s.wind_z == -2.0 + s.gust_z;
    }
  }
  return g;
}

TEST(DropGusts, AreAStationaryOuProcessAroundTheMeanWind) {
  const EnvParams p = DropWithGusts();
  EXPECT_EQ(p.gust_kappa, 0.1);  // spec §6
  EXPECT_EQ(p.gust_sigma_mps, 1.0);
  const int steps = 4000;
  const GustSamples g = CollectGusts(p, steps);
  EXPECT_TRUE(g.wind_is_mean_plus_gust);
  EXPECT_LE(g.largest, p.gust_max_mps);
  // Stationary variance sigma^2 / (2 kappa - kappa^2) = 5.26 (m/s)^2 and
  // lag-1 autocorrelation 1 - kappa = 0.9; the first 100 steps (ten
  // correlation times) are the approach to stationarity from 0.
  for (const std::vector<double>* series : {&g.x, &g.z}) {
    double sum = 0, sum_sq = 0, lag = 0;
    int n = 0;
    const int slots = 16;
    for (int t = 100; t < steps; ++t) {
      for (int i = 0; i < slots; ++i) {
        const size_t at = static_cast<size_t>(t) * slots + static_cast<size_t>(i);
        const double v = (*series)[at];
        const double previous = (*series)[at - slots];
        sum += v;
        sum_sq += v * v;
        lag += v * previous;
        ++n;
      }
    }
    const double mean = sum / n, variance = sum_sq / n - mean * mean;
    EXPECT_NEAR(mean, 0.0, 0.3);
    EXPECT_NEAR(variance, 1.0 / (2 * 0.1 - 0.1 * 0.1), 0.15 * 5.26);
    EXPECT_NEAR(lag / sum_sq, 0.9, 0.03);
  }
}

TEST(DropGusts, StayWithinTheirClip) {
  EnvParams p = DropWithGusts();
  p.gust_max_mps = 1.5;
  const GustSamples g = CollectGusts(p, 500);
  EXPECT_EQ(g.largest, 1.5);  // reached, never passed
  EXPECT_TRUE(g.wind_is_mean_plus_gust);
}

// ---------------------------------------------------------------------------
// Observation.

TEST(DropObservation, EachRowIsItsFormula) {
  EnvParams p = Drop();
  p.observe_edges = true;
  p.observe_planner = false;  // its row: PlannerRowIsTheDubinsBaselinesCommand
  ASSERT_EQ(ObservationSize(p), 10);
  VecEnv env(p, 1);
  UavState s;
  s.x = 40000;
  s.z = 30000;
  s.psi = 1.0;
  s.ns = 1.5;
  s.target_x = 52000;
  s.target_z = 41000;
  s.psi_run = 4.0;
  s.wind_x = s.wind_mean_x = 6.0;
  s.wind_z = s.wind_mean_z = -9.0;
  env.SetState(0, s);
  std::vector<float> obs(10);
  env.ObserveOne(0, obs.data());
  const double psi_los = std::atan2(41000.0 - 30000.0, 52000.0 - 40000.0);
  const double d = std::hypot(12000.0, 11000.0);
  const double expected[] = {
      d / 60000.0,
      WrapPi(psi_los - 1.0) / kPi,
      1.5 / 3.0,
      WrapPi(4.0 - 1.0) / kPi,
      WrapPi(4.0 - psi_los) / kPi,
      (6.0 * std::cos(1.0) - 9.0 * std::sin(1.0)) / 200.0,
      (-6.0 * std::sin(1.0) - 9.0 * std::cos(1.0)) / 200.0,
      std::min(1.0, RayToBoundary(40000, 30000, 1.0, 100000) / 10000.0),
      std::min(1.0, RayToBoundary(40000, 30000, 1.0 - 0.25 * kPi, 100000) / 10000.0),
      std::min(1.0, RayToBoundary(40000, 30000, 1.0 + 0.25 * kPi, 100000) / 10000.0),
  };
  for (int c = 0; c < 10; ++c) {
    EXPECT_NEAR(obs[static_cast<size_t>(c)], expected[c], 1e-6) << "row " << c;
  }
  // Across the heading is positive to the right of the nose: heading
  // North, a wind towards East.
  s.psi = 0.0;
  s.wind_x = 0.0;
  s.wind_z = 10.0;
  env.SetState(0, s);
  env.ObserveOne(0, obs.data());
  EXPECT_NEAR(obs[5], 0.0, 1e-7);
  EXPECT_NEAR(obs[6], 10.0 / 200.0, 1e-7);
}

// env.observe_planner: the planner's command for the first seven rows sits
// between them and the edge rays, and is what the Dubins baseline would do
// in that state.
TEST(DropObservation, PlannerRowIsTheDubinsBaselinesCommand) {
  EnvParams p = Drop();
  p.observe_edges = true;
  p.observe_planner = true;
  ASSERT_EQ(ObservationSize(p), 11);
  EnvParams plain = p;
  plain.observe_edges = false;
  plain.observe_planner = false;
  const ValueBounds bounds = ValueBoundsOf(p);
  ASSERT_EQ(bounds.obs_lo.size(), 11u);
  VecEnv env(p, 64);
  VecEnv reference(plain, 64);
  for (int i = 0; i < 64; ++i) {
    env.Reset(i, 5, static_cast<uint64_t>(i));
    reference.Reset(i, 5, static_cast<uint64_t>(i));
  }
  const BatchPolicy planner = DubinsDropPolicy(plain);
  std::vector<float> obs(64 * 11), ref(64 * 7), commands(64);
  int turning = 0;
  for (int step = 0; step < 40; ++step) {
    env.Observe(obs.data());
    reference.Observe(ref.data());
    planner(ConstMatrixMap(ref.data(), 7, 64), commands.data());
    std::vector<float> actions(64);
    for (int i = 0; i < 64; ++i) {
      const float* row = obs.data() + i * 11;
      for (int c = 0; c < 7; ++c) ASSERT_EQ(row[c], ref[static_cast<size_t>(i * 7 + c)]) << c;
      EXPECT_EQ(row[7], commands[static_cast<size_t>(i)]) << "episode " << i << " step " << step;
      EXPECT_GE(row[7], bounds.obs_lo[7]);
      EXPECT_LE(row[7], bounds.obs_hi[7]);
      const UavState& s = env.state(i);
      EXPECT_NEAR(row[8], std::min(1.0, RayToBoundary(s.x, s.z, s.psi, p.airspace_m) / 10000.0),
                  1e-6);
      turning += std::abs(row[7]) > 0.5 ? 1 : 0;
      actions[static_cast<size_t>(i)] = row[7];  // fly the planner
    }
    StepOutput out, out_ref;
    env.Step(actions.data(), &out);
    reference.Step(actions.data(), &out_ref);
  }
  EXPECT_GT(turning, 0);  // the row is not a constant
}

// ---------------------------------------------------------------------------
// Aim point and potential.

using testing_drop::OnRunInLine;

TEST(DropAimPoint, FollowsTheRunInLine) {
  const EnvParams p = Drop();
  const double radius = p.speed * p.speed / (p.gravity * p.ny_max);
  const double psi_run = 2.0;
  const double ux = std::cos(psi_run), uz = std::sin(psi_run);
  auto back_of = [&](const DropAim& aim) { return std::hypot(aim.x - 50000, aim.z - 50000); };
  // Far behind on the line: the entry of the run-in leg, and the path is
  // the distance to go.
  DropAim aim = DropAimPoint(OnRunInLine(20000, 0, psi_run), p);
  EXPECT_NEAR(aim.x, 50000 - p.run_in_leg_m * ux, 1e-6);
  EXPECT_NEAR(aim.z, 50000 - p.run_in_leg_m * uz, 1e-6);
  EXPECT_NEAR(aim.path_m, 20000, 1e-6);
  // On the leg: one turn radius ahead of the UAV.
  aim = DropAimPoint(OnRunInLine(2000, 0, psi_run), p);
  EXPECT_NEAR(back_of(aim), 2000 - radius, 1e-6);
  EXPECT_NEAR(aim.path_m, 2000, 1e-6);
  // Off the line: at least three times the offset behind the drop position.
  aim = DropAimPoint(OnRunInLine(2000, 800, psi_run), p);
  EXPECT_NEAR(back_of(aim), 2400, 1e-6);
  // Past the drop position: behind it, so the path goes round.
  aim = DropAimPoint(OnRunInLine(-500, 0, psi_run), p);
  EXPECT_NEAR(back_of(aim), 1500, 1e-6);
  EXPECT_NEAR(aim.path_m, 2000 + 1500, 1e-6);
  // Abeam: the entry of the leg.
  aim = DropAimPoint(OnRunInLine(0, -5000, psi_run), p);
  EXPECT_NEAR(back_of(aim), p.run_in_leg_m, 1e-6);
}

TEST(DropAimPoint, MovesContinuouslyWithTheUav) {
  const EnvParams p = Drop();
  Rng rng(17);
  for (int k = 0; k < 20000; ++k) {
    UavState s =
        OnRunInLine(rng.Uniform(-8000, 8000), rng.Uniform(-8000, 8000), rng.Uniform(0.0, kTwoPi));
    if (RangeToTarget(s) < 300.0) continue;
    const DropAim a = DropAimPoint(s, p);
    s.x += rng.Uniform(-1.0, 1.0);
    s.z += rng.Uniform(-1.0, 1.0);
    const DropAim b = DropAimPoint(s, p);
    // |d back| <= 3 |d position| (the steepest terms are 3 |e| and -3 b).
    ASSERT_LE(std::hypot(b.x - a.x, b.z - a.z), 3.0 * std::sqrt(2.0) + 1e-9);
    ASSERT_LE(std::abs(b.path_m - a.path_m), 7.0 * std::sqrt(2.0) + 1e-9);
  }
}

TEST(DropPotential, RewardsAnAlignedApproach) {
  const EnvParams p = Drop();
  const double psi_run = 0.7;
  const UavState aligned = OnRunInLine(2500, 0, psi_run);
  UavState reversed = aligned;
  reversed.psi = WrapTwoPi(psi_run + kPi);
  const UavState abeam = OnRunInLine(0, 2500, psi_run);  // as far, from the side
  UavState ahead = OnRunInLine(-2500, 0, psi_run);       // as far, past it
  ahead.psi = WrapTwoPi(psi_run + kPi);                  // flying back at it
  const double phi = ShapingPotential(aligned, p);
  EXPECT_GT(phi, ShapingPotential(reversed, p));
  EXPECT_GT(phi, ShapingPotential(abeam, p));
  EXPECT_GT(phi, ShapingPotential(ahead, p));
  // Each factor in [0, 1]: at most w_h + w_m + w_d.
  EXPECT_LE(phi, p.w_heading + p.w_manoeuvre + p.w_distance);
}

// pbrs: F = gamma Phi(s') - Phi(s) each step, so the discounted shaping of
// an episode telescopes to gamma^T Phi(s_T) - Phi(s_0), Phi(s_T) = 0 at a
// terminal state. Flies slot 0 to the end of its episode with random
// actions (or straight on) and checks each step's reward on the way.
struct Shaping {
  double discounted_sum = 0;
  int steps = 0;
  UavState last;
  bool terminal = false;
};
Shaping FlyOut(VecEnv* env, const EnvParams& p, Rng* rng, bool straight) {
  StepOutput out;
  Shaping result;
  double discount = 1;
  while (true) {
    const UavState before = env->state(0);
    const float a = straight ? 0.0f : static_cast<float>(rng->Uniform(-1.0, 1.0));
    env->Step(&a, &out);
    const double terminal_reward = out.outcome[0] == Outcome::kWin ? p.win_reward : 0.0;
    const double shaping = out.reward[0] - terminal_reward;
    const double phi_after = out.terminal[0] ? 0.0 : ShapingPotential(env->state(0), p);
    EXPECT_NEAR(shaping, p.gamma * phi_after - ShapingPotential(before, p), 2e-6);
    result.discounted_sum += discount * shaping;
    discount *= p.gamma;
    ++result.steps;
    if (out.done[0]) {
      result.last = env->state(0);
      result.terminal = out.terminal[0] != 0;
      return result;
    }
  }
}

TEST(DropPotential, ShapingTelescopesOverAnEpisode) {
  EnvParams p = DropWithGusts();
  p.max_steps = 400;
  Rng rng(5);
  VecEnv env(p, 1);
  env.Reset(0, 5, 0);
  const double phi0 = ShapingPotential(env.state(0), p);
  const Shaping timed_out = FlyOut(&env, p, &rng, /*straight=*/false);
  ASSERT_FALSE(timed_out.terminal);  // a time-out: Phi(s_T) counts
  EXPECT_EQ(timed_out.steps, 400);
  EXPECT_NEAR(timed_out.discounted_sum,
              std::pow(p.gamma, timed_out.steps) * ShapingPotential(timed_out.last, p) - phi0,
              1e-4);

  UavState s = ShortFinal();
  s.x -= 1000.0;  // 1.25 km out, aligned: straight on wins
  env.SetState(0, s, 1);
  const Shaping won = FlyOut(&env, p, &rng, /*straight=*/true);
  ASSERT_TRUE(won.terminal);
  EXPECT_TRUE(IsDropWin(won.last, p));
  EXPECT_NEAR(won.discounted_sum, -ShapingPotential(s, p), 1e-4);
}

// ---------------------------------------------------------------------------
// Evaluation.

TEST(DropEvaluation, ProportionalControllerReadsDeltaPsiFromRowOne) {
  const EnvParams drop = Drop();
  const EnvParams guidance = Guidance();
  // Column-major obs_dim x 1 with delta_psi / pi = 0.02 in row 1.
  std::vector<float> drop_obs = {0.5f, 0.02f, 0.0f, 0.9f, -0.9f, 0.05f, -0.05f};
  std::vector<float> guidance_obs = {0.5f, 0.02f, 0.0f};
  float drop_action = 0, guidance_action = 0;
  ProportionalPolicy(drop)(ConstMatrixMap(drop_obs.data(), 7, 1), &drop_action);
  ProportionalPolicy(guidance)(ConstMatrixMap(guidance_obs.data(), 3, 1), &guidance_action);
  EXPECT_EQ(drop_action, guidance_action);
  EXPECT_NE(drop_action, 0.0f);
}

TEST(DropEvaluation, ReportsWinsByWindBand) {
  const EnvParams p = BaselineParams(Drop());
  EvalOptions options;
  options.episodes = 120;
  const EvalResult r = Evaluate(p, options, ProportionalPolicy(p));
  ASSERT_EQ(r.wind_bands.size(), 3u);
  int64_t episodes = 0, wins = 0;
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.wind_bands[k].lo_mps, 5.0 * static_cast<double>(k));
    EXPECT_EQ(r.wind_bands[k].hi_mps, 5.0 * static_cast<double>(k + 1));
    EXPECT_GT(r.wind_bands[k].episodes, 20);
    episodes += r.wind_bands[k].episodes;
    wins += r.wind_bands[k].wins;
  }
  EXPECT_EQ(episodes, r.episodes);
  EXPECT_EQ(wins, r.wins);
  EXPECT_NE(r.ToJson().find("\"wind_bands\": [{\"lo_mps\": 0, \"hi_mps\": 5,"), std::string::npos)
      << r.ToJson();
  // Without wind there are no bands.
  const EvalResult calm = Evaluate(Guidance(), options, ProportionalPolicy(Guidance()));
  EXPECT_TRUE(calm.wind_bands.empty());
  EXPECT_EQ(calm.ToJson().find("wind_bands"), std::string::npos);
}

}  // namespace
}  // namespace airdrop
