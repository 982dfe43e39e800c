// The drop task (spec §6): guidance with wind (and optional gusts) and a
// run-in heading psi_run to meet: win within drop_radius_m of the drop
// position with the ground track within run_in_tolerance_rad of psi_run
// (IsDropWin). Episodes start as guidance's do, then draw psi_run uniform in
// [0, 2pi) after the wind.
//
// Observation (7 rows, then 1 with observe_planner):
//   d_LOS / D_max, delta_psi / pi, N_s / Ny_max,
//   wrap(psi_run - psi) / pi, wrap(psi_run - psi_LOS) / pi,
//   (W_x cos psi + W_z sin psi) / v   (wind along the heading),
//   (-W_x sin psi + W_z cos psi) / v  (across, > 0 to the right),
//   with env.observe_planner the Dubins planner's command for those rows
//   (common/sim/drop_planner.h).
// D_max is guidance_max_range_m; N_s the overload of the last step.
//
// Shaping: pbrs towards an aim point on the run-in line (DropAimPoint), or
// with reward.planner_path along the planner's path (PlannerPath); or
// progress, the planner's path flown each step. No paper mode.
//
// Thread-safety: immutable and free functions of values.
#pragma once

#include <string>
#include <vector>

#include "common/sim/task.h"

namespace airdrop {

// spec §6's win rule of drop: d_LOS <= drop_radius_m and
// |wrap(chi - psi_run)| <= run_in_tolerance_rad. Baselines and evaluation
// use this one definition.
bool IsDropWin(const UavState& s, const EnvParams& p);

// The point the drop task's pbrs shaping steers the ground track at, and
// the length of the path it suggests: straight to the aim point, then along
// the run-in line to the drop position. A geometric heuristic for the
// shortest way to arrive aligned (not a planner): pbrs leaves the optimal
// policy as it is whatever the potential, and a potential close to the
// optimal value makes the learner's residual small.
//
// The aim point lies on the run-in line, `back` metres behind the drop
// position (against psi_run), with
//   back = clamp(max(b - R, 3 |e|, -3 b), 0, run_in_leg_m),
// b how far the UAV is behind the drop position along psi_run (negative
// once past it), e its distance from the run-in line and R the minimum turn
// radius v^2 / (g Ny_max) (1.36 km):
//   - b - R: on the line the aim point runs one turn radius ahead of the
//     UAV's projection, line-of-sight path following whose look-ahead lets
//     the available turn rate join the line without overshoot;
//   - 3 |e|: off the line it is never closer to the drop position than
//     three times the offset, so the UAV joins the line well before the
//     drop position instead of cutting in at a steep angle (a pass across
//     the line near the drop position cannot win);
//   - -3 b: past the drop position it moves behind it, so the shaping asks
//     for another run-in rather than for the drop position against psi_run;
//   - run_in_leg_m: far away it is the entry of the run-in leg (8 km, about
//     six turn radii: room to turn onto the line and settle on it).
// Steering the ground track straight at this aim point (a controller that
// sees the state) wins about 92 % of drop's episodes; README, "The drop
// task".
// Every term is continuous in the UAV's position, so the aim point moves
// continuously and meets the UAV only at the drop position. It steers
// starts behind the drop position straight; starts ahead of it are sent
// round with detours the learner has to improve on.
struct DropAim {
  double x = 0, z = 0;  // the aim point
  double path_m = 0;    // |UAV - aim point| + back, in [0, diagonal + 2 run_in_leg_m]
};
DropAim DropAimPoint(const UavState& s, const EnvParams& p);

// Drop with reward.planner_path (and reward.mode=progress): the path the
// Dubins planner (common/sim/drop_planner.h, DubinsDropPlanner::TimeToGo)
// still has to fly from s to the drop point on the run-in heading, at the
// airspeed, in metres (clipped to [0, diagonal + 2 run_in_leg_m]). It
// replaces path_m in the distance term below: the planner's time to go is
// the best classical estimate of the optimal value there is, and pbrs leaves
// the optimal policy as it is whatever the potential.
double PlannerPath(const UavState& s, const EnvParams& p);

// The pbrs potential Phi(s) of drop: guidance's three factors (spec §3) for
// the aim point of DropAimPoint, with the ground track in place of the
// heading (the track is what the win tests):
//   w_h h(delta_aim) + w_m m(N_s / Ny_max, delta_aim) + w_d (1 - path_m / D_max),
//   delta_aim = wrap(azimuth(aim point - UAV) - chi),
// path_m PlannerPath with reward.planner_path.
double DropShapingPotential(const UavState& s, const EnvParams& p);

// What only drop defines (reward.mode=progress, reward.planner_path,
// env.observe_planner), refused in the configuration of another task,
// `task_name`: every other task's Validate appends this.
void RefuseDropSettings(const config::RunConfig& cfg, const char* task_name,
                        std::vector<std::string>* problems);

class DropTask final : public Task {
 public:
  config::Task id() const override { return config::DROP; }
  const char* name() const override { return "drop"; }
  int HeadingErrorRow() const override { return 1; }

  void PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const override;
  void DrawAfterWind(const EnvParams& p, Rng* rng, UavState* s) const override;
  bool IsWin(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;

  bool HasRewardMode(config::RewardMode mode) const override;
  double Potential(const UavState& s, const LineOfSight& los, const EnvParams& p) const override;
  double ProgressPath(const UavState& s, const EnvParams& p) const override;
  Interval ShapingBounds(const EnvParams& p) const override;

  TaskDefaults Defaults() const override;
  PaperFactors PaperShapingFactors() const override { return {}; }
  void Validate(const config::RunConfig& cfg, std::vector<std::string>* problems) const override;

 protected:
  int RowCount(const EnvParams& p) const override;
  void WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                 float* rows) const override;
  void AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const override;
};

}  // namespace airdrop
