#include "common/sim/drop_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/status.h"

namespace airdrop {
namespace {

// The moving-goal search stops when the path is within this of v t.
constexpr double kLengthTolerance = 0.05;  // m
constexpr int kMaxForwardSteps = 200;
constexpr int kMaxBisections = 80;

// +1 for a right turn, -1 for a left one, 0 for a straight segment.
double TurnSign(SegmentType type) {
  return type == SegmentType::kRight ? 1.0 : (type == SegmentType::kLeft ? -1.0 : 0.0);
}

// The signed heading change (positive clockwise) over the first `distance`
// metres of a path.
double HeadingChange(const DubinsPath& path, double distance) {
  double change = 0.0;
  double remaining = distance;
  for (int i = 0; i < 3 && remaining > 0.0; ++i) {
    const double length = std::min(remaining, path.lengths[static_cast<size_t>(i)]);
    const SegmentType type = path.segment(i);
    if (type != SegmentType::kStraight) {
      change += TurnSign(type) * length / path.radius;
    }
    remaining -= length;
  }
  return change;
}

// The angle swept turning from heading `from` to `to` in direction `sign`, in [0, 2pi).
double TurnAngleTo(double from, double to, int sign) { return WrapTwoPi(sign * (to - from)); }

// Whether the first `distance` metres of a path turn both ways.
bool TurnReversesWithin(const DubinsPath& path, double distance) {
  double seen = 0.0;  // the sign of the first turn met
  double start = 0.0;
  for (int i = 0; i < 3 && start < distance; ++i) {
    const double length = path.lengths[static_cast<size_t>(i)];
    const double sign = TurnSign(path.segment(i));
    if (length > 0.0 && sign != 0.0) {
      if (seen != 0.0 && sign != seen) return true;
      seen = sign;
    }
    start += length;
  }
  return false;
}

// The pose after `length` metres at constant `curvature` (1/m, positive
// clockwise): an exact arc, as Propagate flies it.
Pose FlyArc(const Pose& pose, double curvature, double length) {
  const double sweep = curvature * length;
  const double half = 0.5 * sweep;
  const double sinc = std::abs(half) < 1e-6 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  Pose next = pose;
  next.x += length * sinc * std::cos(pose.psi + half);
  next.z += length * sinc * std::sin(pose.psi + half);
  next.psi = WrapTwoPi(pose.psi + sweep);
  return next;
}

}  // namespace

double CrabHeading(double track, double wind_x, double wind_z, double speed) {
  // Across the track the air velocity must cancel the wind:
  // v sin(psi - track) + W_across = 0.
  const double across = -wind_x * std::sin(track) + wind_z * std::cos(track);
  return WrapTwoPi(track - std::asin(std::clamp(across / speed, -1.0, 1.0)));
}

MovingGoalPlan PlanMovingGoal(const Pose& start, double goal_x, double goal_z, double track,
                              double wind_x, double wind_z, double speed, double radius) {
  const Pose goal_air = {goal_x, goal_z, CrabHeading(track, wind_x, wind_z, speed)};
  auto path_at = [&](double t) {
    Pose goal = goal_air;
    goal.x -= wind_x * t;
    goal.z -= wind_z * t;
    return ShortestDubinsPath(start, goal, radius);
  };
  // excess(t) = length(t) - v t. Where the path changes continuously its
  // length changes no faster than the goal moves, |W|, so a step of
  // excess / (v + |W|) cannot pass a root; where it jumps down (the best word
  // changes) the excess may turn negative, and the bracket is bisected.
  const double closing_speed = speed + std::hypot(wind_x, wind_z);
  MovingGoalPlan plan;
  plan.path = path_at(0.0);
  double excess = plan.path.length();
  for (int step = 0; step < kMaxForwardSteps; ++step) {
    if (excess <= kLengthTolerance) return plan;
    const double t_next = plan.time + excess / closing_speed;
    DubinsPath next = path_at(t_next);
    const double excess_next = next.length() - speed * t_next;
    if (excess_next >= -kLengthTolerance) {
      plan.time = t_next;
      plan.path = next;
      excess = excess_next;
      continue;
    }
    double lo = plan.time;
    double hi = t_next;
    for (int i = 0; i < kMaxBisections && (hi - lo) * speed > kLengthTolerance; ++i) {
      const double mid = 0.5 * (lo + hi);
      DubinsPath candidate = path_at(mid);
      if (candidate.length() - speed * mid >= 0.0) {
        lo = mid;
      } else {
        hi = mid;
        next = candidate;
      }
    }
    plan.time = hi;
    plan.path = next;
    return plan;
  }
  // Only a wind as fast as the UAV keeps the goal out of reach this long.
  plan.found = false;
  plan.time = 0.0;
  plan.path = path_at(0.0);
  return plan;
}

DubinsDropPlanner::DubinsDropPlanner(const EnvParams& params, const DubinsPolicyOptions& options)
    : speed_(params.speed),
      gravity_(params.gravity),
      ny_max_(params.ny_max),
      step_s_(params.step_s),
      range_scale_(params.guidance_max_range_m),
      tightest_radius_(params.speed * params.speed / (params.gravity * params.ny_max)),
      radius_(options.radius_margin * tightest_radius_),
      options_(options) {
  AIRDROP_CHECK(speed_ > 0.0 && gravity_ > 0.0 && ny_max_ > 0.0 && step_s_ > 0.0);
  AIRDROP_CHECK(range_scale_ > 0.0 && options.short_run_in_penalty >= 1.0);
  AIRDROP_CHECK(options.radius_margin >= 1.0 && options.run_in_spacing_m > 0.0);
  AIRDROP_CHECK(options.heading_time_s > 0.0 && options.approach_scale_m > 0.0);
}

// The drop geometry in the UAV's heading frame at the observation: origin
// at the UAV, azimuth 0 along its nose (x'), pi/2 to its right (z').
struct DubinsDropPlanner::Scene {
  double drop_x = 0, drop_z = 0;  // the drop point
  double run = 0;                 // the run-in heading
  double run_x = 0, run_z = 0;    // its unit vector
  double wind_x = 0, wind_z = 0;  // m/s
  double run_heading_air = 0;     // the crab heading that tracks the run-in heading
  double run_ground_speed = 0;    // on the run-in line, crabbed
};

double DubinsDropPlanner::Action(const float* observation) const {
  return Decide(observation).action;
}

DubinsDropPlanner::Choice DubinsDropPlanner::BestPlan(const Pose& from, const Scene& scene) const {
  // The goal is the run-in line, not a point: aim points at run-in lengths
  // from run_in_m down to min_run_in_m are planned, and the one that reaches
  // the drop point soonest wins, each metre of run-in given up counting as
  // (short_run_in_penalty - 1) metres of extra flight. A UAV a little past
  // its final turn, for which the nominal aim point needs a loop, thus joins
  // the line a little later instead, and one on the line aims at the
  // farthest point ahead of it. Far from the drop point every aim point
  // needs the same turns, and only the nominal one is planned.
  const DubinsPolicyOptions& o = options_;
  const double range = std::hypot(scene.drop_x - from.x, scene.drop_z - from.z);
  const double shortest = std::min(o.min_run_in_m, o.run_in_m);
  const int candidates =
      range <= o.run_in_m + 4.0 * radius_
          ? static_cast<int>(std::ceil((o.run_in_m - shortest) / o.run_in_spacing_m))
          : 0;
  Choice best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= candidates; ++k) {
    const double run_in = candidates == 0 ? o.run_in_m
                                          : o.run_in_m - (o.run_in_m - shortest) *
                                                             static_cast<double>(k) / candidates;
    MovingGoalPlan plan = PlanMovingGoal(from, scene.drop_x - run_in * scene.run_x,
                                         scene.drop_z - run_in * scene.run_z, scene.run,
                                         scene.wind_x, scene.wind_z, speed_, radius_);
    const double cost = plan.time + (run_in + o.short_run_in_penalty * (o.run_in_m - run_in)) /
                                        scene.run_ground_speed;
    if (cost < best.cost) {
      best.plan = plan;
      best.run_in_m = run_in;
      best.cost = cost;
    }
  }
  if (candidates > 0) {
    // A single turn, of whatever radius (down to the tightest) joins the
    // line from here. Replanned with the fixed radius, a UAV a metre off its
    // final turn has either a straight segment left or a loop to fly; this
    // candidate, continuous in the UAV's pose, flies the turn home instead.
    // Elsewhere a turn of radius R after a straight is never slower, so it
    // wins only on the final turn.
    for (const int sign : {1, -1}) {
      DirectTurn(from, scene, sign, &best);
    }
  }
  return best;
}

void DubinsDropPlanner::DirectTurn(const Pose& from, const Scene& scene, int sign,
                                   Choice* best) const {
  const DubinsPolicyOptions& o = options_;
  const double sweep = TurnAngleTo(from.psi, scene.run_heading_air, sign);
  if (sweep < 1e-3) return;
  // A unit-radius arc moves the UAV by `chord` in the air and the wind by
  // W sweep / v on the ground; the end lies on the line when the radius
  // cancels the UAV's offset from it, normal * (from + r h - drop) = 0.
  const double mid_heading = from.psi + sign * 0.5 * sweep;
  const double chord = 2.0 * std::sin(0.5 * sweep);
  const double h_x = chord * std::cos(mid_heading) + scene.wind_x * sweep / speed_;
  const double h_z = chord * std::sin(mid_heading) + scene.wind_z * sweep / speed_;
  const double normal_x = -scene.run_z, normal_z = scene.run_x;
  const double across_h = normal_x * h_x + normal_z * h_z;
  const double offset = normal_x * (scene.drop_x - from.x) + normal_z * (scene.drop_z - from.z);
  if (std::abs(across_h) < 1e-12) return;
  const double radius = offset / across_h;
  if (!(radius >= tightest_radius_)) return;
  const double join_x = from.x + radius * h_x - scene.drop_x;
  const double join_z = from.z + radius * h_z - scene.drop_z;
  const double run_in = -(join_x * scene.run_x + join_z * scene.run_z);
  if (run_in < std::min(o.min_run_in_m, o.run_in_m)) return;
  const double time = radius * sweep / speed_;
  const double cost =
      time + (run_in + o.short_run_in_penalty * std::max(0.0, o.run_in_m - run_in)) /
                 scene.run_ground_speed;
  if (cost >= best->cost) return;
  best->plan.path.start = from;
  best->plan.path.radius = radius;
  best->plan.path.word = sign > 0 ? DubinsWord::kRSR : DubinsWord::kLSL;
  best->plan.path.lengths = {radius * sweep, 0.0, 0.0};
  best->plan.time = time;
  best->plan.found = true;
  best->run_in_m = run_in;
  best->cost = cost;
}

DubinsDropPlanner::Scene DubinsDropPlanner::SceneOf(const float* observation, double range_scale,
                                                    double speed) {
  // The observation fixes the drop point, the run-in heading and the wind in
  // the heading frame; row 4 is row 3 - row 1.
  const double range = static_cast<double>(observation[0]) * range_scale;
  const double bearing = static_cast<double>(observation[1]) * kPi;
  Scene scene;
  scene.drop_x = range * std::cos(bearing);
  scene.drop_z = range * std::sin(bearing);
  scene.run = static_cast<double>(observation[3]) * kPi;
  scene.run_x = std::cos(scene.run);
  scene.run_z = std::sin(scene.run);
  scene.wind_x = static_cast<double>(observation[5]) * speed;
  scene.wind_z = static_cast<double>(observation[6]) * speed;
  scene.run_heading_air = CrabHeading(scene.run, scene.wind_x, scene.wind_z, speed);
  scene.run_ground_speed = speed * std::cos(WrapPi(scene.run_heading_air - scene.run)) +
                           scene.wind_x * scene.run_x + scene.wind_z * scene.run_z;
  return scene;
}

double DubinsDropPlanner::TimeToGo(const float* observation) const {
  return BestPlan(Pose{}, SceneOf(observation, range_scale_, speed_)).cost;
}

DubinsDropPlanner::Decision DubinsDropPlanner::Decide(const float* observation) const {
  const Scene scene = SceneOf(observation, range_scale_, speed_);
  // The UAV relative to the drop point along the run-in line (negative before
  // it) and across it (positive to the right of the line).
  const double along = -(scene.drop_x * scene.run_x + scene.drop_z * scene.run_z);
  const double cross = scene.drop_x * scene.run_z - scene.drop_z * scene.run_x;

  const DubinsPolicyOptions& o = options_;
  Decision decision;
  if (o.line_following && along <= 0.0 && along >= -(o.run_in_m + o.capture_lead_m) &&
      std::abs(cross) <= o.capture_cross_m) {
    // Line following: the vector field's ground track, flown with the crab
    // heading that holds it in this wind.
    const double track_wanted =
        scene.run - o.approach_angle_rad * (2.0 / kPi) * std::atan(cross / o.approach_scale_m);
    const double track = GroundTrack(0.0, scene.wind_x, scene.wind_z, speed_);
    if (std::abs(WrapPi(track - track_wanted)) <= o.capture_heading_rad) {
      const double heading_error =
          WrapPi(CrabHeading(track_wanted, scene.wind_x, scene.wind_z, speed_));
      const double ns = speed_ * heading_error / (gravity_ * o.heading_time_s);
      decision.line_following = true;
      decision.action = std::clamp(ns / ny_max_, -1.0, 1.0);
      return decision;
    }
  }

  const Choice choice = BestPlan(Pose{}, scene);
  decision.plan = choice.plan;
  decision.run_in_m = choice.run_in_m;
  // The plan's mean curvature over the smoothing window: an arc longer than
  // the window is flown exactly (in the air frame), a switch from turn to
  // straight or back within it is averaged, which the next plan absorbs.
  const double step_length = speed_ * step_s_;
  const double window = std::max(step_length, o.smoothing_m);
  double curvature = HeadingChange(choice.plan.path, window) / window;
  if (TurnReversesWithin(choice.plan.path, window)) {
    // An average of a right and a left turn is neither, and the next plan
    // may well start with the same short turn again, step after step. So
    // the average and full turns either way are each flown for one step, and
    // the one with the soonest arrival from where it ends is taken.
    double best_cost = std::numeric_limits<double>::infinity();
    const double average = curvature;
    for (const double candidate : {average, 1.0 / radius_, -1.0 / radius_}) {
      Pose next = FlyArc(Pose{}, candidate, step_length);
      next.x += scene.wind_x * step_s_;
      next.z += scene.wind_z * step_s_;
      const double cost = BestPlan(next, scene).cost;
      if (cost < best_cost) {
        best_cost = cost;
        curvature = candidate;
      }
    }
    decision.reversal = true;
  }
  const double ns = speed_ * speed_ * curvature / gravity_;
  decision.action = std::clamp(ns / ny_max_, -1.0, 1.0);
  return decision;
}

}  // namespace airdrop
