#include "common/sim/dubins.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/sim/geometry.h"
#include "common/sim/uav_env.h"

namespace airdrop {
namespace {

constexpr double kRadius = 1500.0;

Pose RandomPose(Rng* rng, double half_width) {
  return {rng->Uniform(-half_width, half_width), rng->Uniform(-half_width, half_width),
          rng->Uniform(0.0, kTwoPi)};
}

// Mirror image across the North axis: z -> -z turns clockwise into
// anticlockwise, so psi -> -psi and every L becomes an R.
Pose Mirror(const Pose& p) { return {p.x, -p.z, WrapTwoPi(-p.psi)}; }

DubinsWord MirrorWord(DubinsWord word) {
  switch (word) {
    case DubinsWord::kLSL:
      return DubinsWord::kRSR;
    case DubinsWord::kRSR:
      return DubinsWord::kLSL;
    case DubinsWord::kLSR:
      return DubinsWord::kRSL;
    case DubinsWord::kRSL:
      return DubinsWord::kLSR;
    case DubinsWord::kRLR:
      return DubinsWord::kLRL;
    case DubinsWord::kLRL:
      return DubinsWord::kRLR;
  }
  return word;
}

void ExpectPoseNear(const Pose& actual, const Pose& expected, double position_tolerance) {
  EXPECT_NEAR(actual.x, expected.x, position_tolerance);
  EXPECT_NEAR(actual.z, expected.z, position_tolerance);
  EXPECT_NEAR(WrapPi(actual.psi - expected.psi), 0.0, 1e-9);
}

// An independent oracle: the normalised closed forms of Shkel & Lumelsky
// (2001) as Walker's dubins.c writes them, in a frame whose angle grows
// anticlockwise. Our psi grows clockwise (x North, z East seen from above),
// so their L is our R. Returns the six lengths (infinity where a word has no
// path) in kAllDubinsWords order.
std::vector<double> OracleLengths(const Pose& start, const Pose& goal, double radius) {
  auto mod2pi = [](double a) { return a - kTwoPi * std::floor(a / kTwoPi); };
  const double dx = goal.x - start.x, dz = goal.z - start.z;
  const double d = std::hypot(dx, dz) / radius;
  const double theta = d > 0 ? mod2pi(std::atan2(dz, dx)) : 0.0;
  const double alpha = mod2pi(start.psi - theta), beta = mod2pi(goal.psi - theta);
  const double sa = std::sin(alpha), sb = std::sin(beta), ca = std::cos(alpha), cb = std::cos(beta),
               c_ab = std::cos(alpha - beta);
  const double inf = std::numeric_limits<double>::infinity();
  double their_lsl = inf, their_rsr = inf, their_lsr = inf, their_rsl = inf, their_rlr = inf,
         their_lrl = inf;
  {
    const double p_sq = 2 + d * d - 2 * c_ab + 2 * d * (sa - sb);
    if (p_sq >= 0) {
      const double tmp = std::atan2(cb - ca, d + sa - sb);
      their_lsl = mod2pi(tmp - alpha) + std::sqrt(p_sq) + mod2pi(beta - tmp);
    }
  }
  {
    const double p_sq = 2 + d * d - 2 * c_ab + 2 * d * (sb - sa);
    if (p_sq >= 0) {
      const double tmp = std::atan2(ca - cb, d - sa + sb);
      their_rsr = mod2pi(alpha - tmp) + std::sqrt(p_sq) + mod2pi(tmp - beta);
    }
  }
  {
    const double p_sq = -2 + d * d + 2 * c_ab + 2 * d * (sa + sb);
    if (p_sq >= 0) {
      const double p = std::sqrt(p_sq);
      const double tmp = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
      their_lsr = mod2pi(tmp - alpha) + p + mod2pi(tmp - beta);
    }
  }
  {
    const double p_sq = -2 + d * d + 2 * c_ab - 2 * d * (sa + sb);
    if (p_sq >= 0) {
      const double p = std::sqrt(p_sq);
      const double tmp = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
      their_rsl = mod2pi(alpha - tmp) + p + mod2pi(beta - tmp);
    }
  }
  {
    const double tmp = (6.0 - d * d + 2 * c_ab + 2 * d * (sa - sb)) / 8.0;
    if (std::abs(tmp) <= 1) {
      const double phi = mod2pi(std::atan2(ca - cb, d - sa + sb));
      const double p = mod2pi(kTwoPi - std::acos(tmp));
      const double t = mod2pi(alpha - phi + mod2pi(p / 2.0));
      their_rlr = t + p + mod2pi(alpha - beta - t + mod2pi(p));
    }
  }
  {
    const double tmp = (6.0 - d * d + 2 * c_ab + 2 * d * (sb - sa)) / 8.0;
    if (std::abs(tmp) <= 1) {
      const double phi = mod2pi(std::atan2(ca - cb, d + sa - sb));
      const double p = mod2pi(kTwoPi - std::acos(tmp));
      const double t = mod2pi(-alpha - phi + p / 2.0);
      their_lrl = t + p + mod2pi(mod2pi(beta) - alpha - t + mod2pi(p));
    }
  }
  // Ours: LSL RSR LSR RSL RLR LRL = theirs: RSR LSL RSL LSR LRL RLR.
  return {radius * their_rsr, radius * their_lsl, radius * their_rsl,
          radius * their_lsr, radius * their_lrl, radius * their_rlr};
}

TEST(DubinsPath, StraightAheadIsOneStraightSegment) {
  // Far from the origin the goal's heading and the line between the points
  // differ by rounding, which must not become an almost full turn.
  Rng rng(3);
  for (const double offset : {0.0, 1e5, 1e7}) {
    for (int i = 0; i < 100; ++i) {
      const double psi = rng.Uniform(0.0, kTwoPi);
      const double d = rng.Uniform(10.0, 20000.0);
      const Pose start{offset + 1000.0, -offset - 2000.0, psi};
      const Pose goal{start.x + d * std::cos(psi), start.z + d * std::sin(psi), psi};
      const DubinsPath path = ShortestDubinsPath(start, goal, kRadius);
      const double tolerance = 1e-6 + 1e-12 * offset;
      EXPECT_NEAR(path.length(), d, tolerance) << offset;
      EXPECT_EQ(path.segment(1), SegmentType::kStraight);
      EXPECT_NEAR(path.lengths[1], d, tolerance);
      EXPECT_NEAR(path.lengths[0], 0.0, tolerance);
      EXPECT_NEAR(path.lengths[2], 0.0, tolerance);
    }
  }
}

TEST(DubinsPath, TinyStepAheadIsNotALoop) {
  // Rounding must not turn "no turn" into a full circle.
  const Pose start{0.0, 0.0, 1.0};
  for (const double d : {1e-9, 1e-6, 1e-3, 1.0}) {
    const Pose goal{d * std::cos(1.0), d * std::sin(1.0), 1.0};
    EXPECT_NEAR(ShortestDubinsPath(start, goal, kRadius).length(), d, 1e-6) << d;
  }
  EXPECT_NEAR(ShortestDubinsPath(start, start, kRadius).length(), 0.0, 1e-9);
}

TEST(DubinsPath, UTurnIsAHalfCircleTowardsTheGoalSide) {
  // Heading North; the goal 2R to the East heading South: a right turn.
  const DubinsPath right = ShortestDubinsPath({0, 0, 0}, {0, 2 * kRadius, kPi}, kRadius);
  EXPECT_NEAR(right.length(), kPi * kRadius, 1e-6);
  EXPECT_EQ(right.segment(0), SegmentType::kRight);
  EXPECT_NEAR(right.lengths[0], kPi * kRadius, 1e-6);
  // To the West: the mirror image, a left turn.
  const DubinsPath left = ShortestDubinsPath({0, 0, 0}, {0, -2 * kRadius, kPi}, kRadius);
  EXPECT_NEAR(left.length(), kPi * kRadius, 1e-6);
  EXPECT_EQ(left.segment(0), SegmentType::kLeft);
  // Half-way round, the UAV heads East.
  const Pose half = SamplePath(right, 0.5 * kPi * kRadius);
  ExpectPoseNear(half, {kRadius, kRadius, 0.5 * kPi}, 1e-6);
}

TEST(DubinsPath, GoalOnTheStartCircleIsASingleArc) {
  // A quarter turn right ends R ahead and R to the right, heading East.
  const DubinsPath quarter = ShortestDubinsPath({0, 0, 0}, {kRadius, kRadius, 0.5 * kPi}, kRadius);
  EXPECT_NEAR(quarter.length(), 0.5 * kPi * kRadius, 1e-6);
  EXPECT_EQ(quarter.segment(0), SegmentType::kRight);
  // Three quarters round: the arc is one candidate; nothing may be longer.
  const Pose behind{-kRadius, kRadius, 1.5 * kPi};
  const DubinsPath three = ShortestDubinsPath({0, 0, 0}, behind, kRadius);
  EXPECT_LE(three.length(), 1.5 * kPi * kRadius + 1e-6);
  ExpectPoseNear(SamplePath(three, three.length()), behind, 1e-6);
}

TEST(DubinsPath, WordsThatCannotJoinThePosesHaveNoPath) {
  // The start's right circle and the goal's left circle coincide: no RSL.
  EXPECT_FALSE(DubinsWordPath({0, 0, 0}, {0, 0, kPi}, kRadius, DubinsWord::kRSL));
  // More than 4R apart: no three-arc path.
  EXPECT_FALSE(DubinsWordPath({0, 0, 0}, {10 * kRadius, 0, 0}, kRadius, DubinsWord::kRLR));
  EXPECT_FALSE(DubinsWordPath({0, 0, 0}, {10 * kRadius, 0, 0}, kRadius, DubinsWord::kLRL));
  // The same-side words always exist; no radius, no path.
  EXPECT_TRUE(DubinsWordPath({0, 0, 0}, {0, 0, kPi}, kRadius, DubinsWord::kLSL));
  EXPECT_FALSE(DubinsWordPath({0, 0, 0}, {1, 0, 0}, 0.0, DubinsWord::kLSL));
}

TEST(DubinsPath, EveryWordEndsOnTheGoalPose) {
  Rng rng(20260101);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const double half_width = i % 2 ? 3.0 * kRadius : 30.0 * kRadius;
    const Pose start = RandomPose(&rng, half_width), goal = RandomPose(&rng, half_width);
    for (const DubinsWord word : kAllDubinsWords) {
      const std::optional<DubinsPath> path = DubinsWordPath(start, goal, kRadius, word);
      if (!path) continue;
      ++checked;
      EXPECT_EQ(path->word, word);
      for (const double length : path->lengths) {
        EXPECT_GE(length, 0.0);
      }
      // Each arc turns less than once round.
      EXPECT_LT(path->lengths[0], kTwoPi * kRadius);
      EXPECT_LT(path->lengths[2], kTwoPi * kRadius);
      ExpectPoseNear(SamplePath(*path, path->length()), goal, 1e-6 * half_width);
    }
  }
  EXPECT_GT(checked, 2000 * 4);  // the CSC words nearly always exist
}

TEST(DubinsPath, ShortestIsTheMinimumOverTheSixWordsAndMatchesTheClosedForms) {
  Rng rng(77);
  for (int i = 0; i < 2000; ++i) {
    const double half_width = i % 2 ? 2.0 * kRadius : 20.0 * kRadius;
    const Pose start = RandomPose(&rng, half_width), goal = RandomPose(&rng, half_width);
    const DubinsPath shortest = ShortestDubinsPath(start, goal, kRadius);
    const std::vector<double> oracle = OracleLengths(start, goal, kRadius);
    double minimum = std::numeric_limits<double>::infinity();
    for (size_t w = 0; w < kAllDubinsWords.size(); ++w) {
      const std::optional<DubinsPath> path =
          DubinsWordPath(start, goal, kRadius, kAllDubinsWords[w]);
      if (path) minimum = std::min(minimum, path->length());
      // The CSC words have one solution each; ours must be it.
      if (w < 4) {
        ASSERT_EQ(path.has_value(), std::isfinite(oracle[w])) << DubinsWordName(kAllDubinsWords[w]);
        if (path) {
          EXPECT_NEAR(path->length(), oracle[w], 1e-6 * kRadius)
              << DubinsWordName(kAllDubinsWords[w]);
        }
      }
    }
    EXPECT_DOUBLE_EQ(shortest.length(), minimum);
    EXPECT_NEAR(shortest.length(), *std::min_element(oracle.begin(), oracle.end()), 1e-6 * kRadius);
    // Never shorter than the straight line between the points.
    EXPECT_GE(shortest.length(), std::hypot(goal.x - start.x, goal.z - start.z) - 1e-6);
  }
}

TEST(DubinsPath, MirroredPosesGiveTheMirroredWordAndTheSameLength) {
  Rng rng(5);
  for (int i = 0; i < 1000; ++i) {
    const double half_width = i % 2 ? 2.0 * kRadius : 20.0 * kRadius;
    const Pose start = RandomPose(&rng, half_width), goal = RandomPose(&rng, half_width);
    const DubinsPath path = ShortestDubinsPath(start, goal, kRadius);
    const DubinsPath mirrored = ShortestDubinsPath(Mirror(start), Mirror(goal), kRadius);
    EXPECT_NEAR(mirrored.length(), path.length(), 1e-6);
    EXPECT_EQ(mirrored.word, MirrorWord(path.word));
    for (int s = 0; s < 3; ++s) {
      EXPECT_NEAR(mirrored.lengths[static_cast<size_t>(s)], path.lengths[static_cast<size_t>(s)],
                  1e-6);
    }
    // And so is every pose along it.
    const Pose mid = SamplePath(path, 0.37 * path.length());
    ExpectPoseNear(SamplePath(mirrored, 0.37 * path.length()), Mirror(mid), 1e-6);
  }
}

TEST(DubinsPath, SampledPathIsContinuousWithBoundedCurvature) {
  Rng rng(11);
  for (int i = 0; i < 200; ++i) {
    const Pose start = RandomPose(&rng, 5.0 * kRadius), goal = RandomPose(&rng, 5.0 * kRadius);
    const DubinsPath path = ShortestDubinsPath(start, goal, kRadius);
    ExpectPoseNear(SamplePath(path, 0.0), start, 1e-9);
    const int n = 500;
    const double ds = path.length() / n;
    Pose previous = SamplePath(path, 0.0);
    for (int k = 1; k <= n; ++k) {
      const Pose pose = SamplePath(path, k * ds);
      // A chord of a curve of curvature <= 1/R: no longer than the arc, no
      // shorter than a circle's chord, and within the headings flown.
      const double chord = std::hypot(pose.x - previous.x, pose.z - previous.z);
      const double turn = WrapPi(pose.psi - previous.psi);
      EXPECT_LE(chord, ds * (1.0 + 1e-9) + 1e-9);
      EXPECT_GE(chord, 2.0 * kRadius * std::sin(0.5 * ds / kRadius) - 1e-6);
      EXPECT_LE(std::abs(turn), ds / kRadius + 1e-9);
      if (chord > 1e-6) {
        const double direction = Azimuth(pose.x - previous.x, pose.z - previous.z);
        EXPECT_LE(std::abs(WrapPi(direction - previous.psi)), ds / kRadius + 1e-6);
      }
      previous = pose;
    }
  }
}

TEST(DubinsPath, SamplingBeyondTheEndContinuesStraight) {
  const Pose goal{kRadius, kRadius, 0.5 * kPi};
  const DubinsPath path = ShortestDubinsPath({0, 0, 0}, goal, kRadius);
  ExpectPoseNear(SamplePath(path, path.length() + 500.0), {kRadius, kRadius + 500.0, 0.5 * kPi},
                 1e-6);
  ExpectPoseNear(SamplePath(path, -10.0), {0, 0, 0}, 1e-12);
}

TEST(AdvancePose, AnArcIsTheStepPropagateFlies) {
  // The planner's geometry and the environment's integrator agree: a step at
  // constant overload N flies the arc of radius v^2 / (g N).
  const EnvParams p = EnvParams::FromConfig(config::DefaultConfig(config::GUIDANCE));
  UavState s;
  s.x = 100.0;
  s.z = -50.0;
  s.psi = 2.0;
  for (const double ns : {-3.0, -1.2, 0.0, 0.7, 3.0}) {
    const UavState n = Propagate(s, ns, p);
    const double length = p.speed * p.step_s;
    const Pose start{s.x, s.z, s.psi};
    const Pose pose = ns == 0.0
                          ? AdvancePose(start, SegmentType::kStraight, length, 1.0)
                          : AdvancePose(start, ns > 0 ? SegmentType::kRight : SegmentType::kLeft,
                                        length, p.speed * p.speed / (p.gravity * std::abs(ns)));
    ExpectPoseNear(pose, {n.x, n.z, n.psi}, 1e-9);
  }
}

}  // namespace
}  // namespace airdrop
