// The geometric baseline of the drop task (spec §6): shortest Dubins paths
// planned in the air mass to a moving goal, replanned from the observation
// at every step and flown by following the plan's curvature, with a
// crab-corrected line-following law on the run-in. It is the classical
// anchor a learned drop policy must beat.
//
// In the air mass the UAV flies exact circles and straight lines at speed v
// whatever the wind; the wind only carries the air mass, and with it the
// UAV, over the ground. So the planner works in the air frame, in which a
// fixed ground point moves at -W (McGee & Hedrick 2005): the goal is reached
// at the smallest time t for which the Dubins path to where the goal point
// is at t, in the crab heading whose ground track is the run-in heading, is
// v t long. The goal is the run-in line: aim points a short leg before the
// drop point (and, near it, shorter ones, and a single turn of whatever
// radius joins the line) compete on the time to the drop point. Once on the
// run-in line a vector field (Nelson et al. 2007) holds the UAV on it.
// Like the proportional controller it ignores the airspace's edges: the
// observation does not show them.
//
// Thread-safety: free functions and an immutable planner; a BatchPolicy made
// here holds no state between calls and may be called from any one thread at
// a time (like every BatchPolicy).
#pragma once

#include "common/sim/dubins.h"
#include "common/sim/dynamics.h"
#include "common/sim/geometry.h"

namespace airdrop {

// The air heading whose ground track is `track` in a wind (wind_x, wind_z)
// (m/s, towards North and East) at airspeed `speed`: the heading turned into
// the cross wind by asin(W_across / v). A cross wind of v or more is clipped
// (no heading holds the track then).
// (GroundTrack, in common/sim/dynamics.h, is its inverse.)
double CrabHeading(double track, double wind_x, double wind_z, double speed);

// A Dubins path in the air frame to a goal point fixed on the ground.
struct MovingGoalPlan {
  DubinsPath path;    // from the start, in the air frame (air-mass positions)
  double time = 0;    // s: the path ends where the ground goal is at `time`
  bool found = true;  // false if no time was found (then `path` is to the goal at t = 0)
};

// Plans from `start` (a ground pose at time 0, where the air and ground
// frames coincide) to the ground point (goal_x, goal_z), arriving with ground
// track `track`, in a constant wind at airspeed `speed` with turn radius
// `radius` (in the air frame). Finds the smallest t >= 0 with
// length(Dubins(start, (goal - W t, CrabHeading(track)))) = speed * t: the
// length jumps where the best word changes, so the search steps forward no
// faster than the goal can approach and bisects the first bracket; at a
// jump it returns the earliest time whose path is no longer than speed * t.
// Flying the path in the air mass and drifting by W t puts the UAV on the
// goal at `time` with ground track `track` (away from a jump; the tests
// check this).
MovingGoalPlan PlanMovingGoal(const Pose& start, double goal_x, double goal_z, double track,
                              double wind_x, double wind_z, double speed, double radius);

// Tuning of the planner. The defaults were chosen by closed-loop measurement
// over 1000 random drop episodes each with and without wind and gusts (the
// simulator of tests/common/drop_planner_test.cc).
struct DubinsPolicyOptions {
  // Turn radius of the plans as a multiple of the tightest, v^2 / (g Ny_max)
  // (1.36 km at the defaults). The margin is room to correct: a UAV that the
  // discrete steps or a gust leave a little outside its final turn joins the
  // line with a turn tighter than the plan's. 1.1 beat 1.0, 1.05, 1.2 and 1.3;
  // with 1.0 a tenth of the episodes (under 1 % with 1.1) took 15 % longer
  // than the shortest path at the tightest radius, most of them a loop.
  double radius_margin = 1.1;
  // The nominal aim point lies this far before the drop point on the run-in
  // line, so that the UAV is established on the run-in track over it. 500 m
  // to 1 km won most (a longer leg flies more of the manoeuvre near an edge
  // of the airspace, which the planner cannot see).
  double run_in_m = 1000.0;
  // Near the drop point aim points are also tried at shorter run-ins, spaced
  // by at most run_in_spacing_m down to min_run_in_m, and the soonest arrival
  // over the drop point wins, a metre of run-in given up costing
  // short_run_in_penalty (>= 1) metres of flight.
  double run_in_spacing_m = 250.0;
  double min_run_in_m = 0.0;
  double short_run_in_penalty = 1.5;
  // The command is the plan's mean curvature over its first smoothing_m
  // metres (at least one step): an arc longer than that is flown exactly, a
  // small heading correction (a gust moves the goal) is spread over several
  // steps. 400 m cut the action changes in gusts by 3x at no cost in wins.
  double smoothing_m = 400.0;
  // Line following near the run-in line; off: the plan all the way.
  bool line_following = true;
  // It takes over from capture_lead_m before the nominal aim point up to the
  // drop point, when the UAV is within capture_cross_m of the run-in line and
  // its ground track within capture_heading_rad of the vector field's.
  double capture_lead_m = 2000.0;
  double capture_cross_m = 600.0;
  double capture_heading_rad = 45.0 * kPi / 180.0;
  // The vector field: ground track wanted = run-in heading -
  // approach_angle_rad * (2/pi) atan(cross-track / approach_scale_m).
  double approach_angle_rad = 45.0 * kPi / 180.0;
  double approach_scale_m = 500.0;
  // Time constant of the heading loop of line following.
  double heading_time_s = 1.0;
};

// The drop task's observation rows the planner reads (spec §6, in this
// order; further rows are ignored): d_LOS / range_scale, delta_psi / pi,
// N_s / Ny_max, wrap(psi_run - psi) / pi, wrap(psi_run - psi_LOS) / pi,
// wind along and across the heading / v.
inline constexpr int kDropPlannerObservationRows = 7;

class DubinsDropPlanner {
 public:
  // Uses speed, gravity, ny_max and guidance_max_range_m (the d_LOS scale of
  // observation row 0) of `params`.
  DubinsDropPlanner(const EnvParams& params, const DubinsPolicyOptions& options);

  // The action in [-1, 1] for one observation column (at least
  // kDropPlannerObservationRows values). Deterministic, no state.
  double Action(const float* observation) const;

  // What Action decided, and why (tests, traces).
  struct Decision {
    double action = 0;
    bool line_following = false;  // else the plan below was followed
    // In the UAV's heading frame at the observation: a Dubins path, or a
    // single turn of its own radius when that joins the line soonest.
    MovingGoalPlan plan;
    double run_in_m = 0;    // of the plan's aim point
    bool reversal = false;  // the plan turned both ways within the smoothing
                            // window: the command was chosen by a one-step look-ahead
  };
  Decision Decide(const float* observation) const;

  // The planner's estimate of the time (s) to the drop point from the
  // observation, on the run-in heading: the cost of the best plan (its
  // flight to an aim point, the run-in leg from there, and the penalty of a
  // short run-in). The drop task's planner shaping (reward.planner_path)
  // takes it as the path still to fly.
  double TimeToGo(const float* observation) const;

  double radius() const { return radius_; }
  const DubinsPolicyOptions& options() const { return options_; }

 private:
  struct Scene;
  static Scene SceneOf(const float* observation, double range_scale, double speed);
  struct Choice {
    MovingGoalPlan plan;
    double run_in_m = 0;
    double cost = 0;  // s: time to the drop point plus the short run-in's penalty
  };
  // The best aim point's plan from `from` (a ground pose in the scene's frame).
  Choice BestPlan(const Pose& from, const Scene& scene) const;
  // Replaces *best by the single turn in direction `sign` onto the run-in
  // line from `from`, if there is one, tight enough and faster.
  void DirectTurn(const Pose& from, const Scene& scene, int sign, Choice* best) const;

  double speed_ = 0, gravity_ = 0, ny_max_ = 0, step_s_ = 0, range_scale_ = 0;
  double tightest_radius_ = 0;  // v^2 / (g Ny_max)
  double radius_ = 0;           // of the plans
  DubinsPolicyOptions options_;
};

}  // namespace airdrop
