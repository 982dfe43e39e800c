#include "common/sim/tasks/drop.h"

#include <algorithm>
#include <cmath>

#include "common/base/status.h"
#include "common/sim/drop_planner.h"
#include "common/sim/geometry.h"

namespace airdrop {
namespace {

// The rows the planner reads are the task's own seven.
constexpr int kDropRows = kDropPlannerObservationRows;

// DropAimPoint: how fast the aim point slides back behind the drop
// position with the UAV's offset from the run-in line and its distance past
// the drop position. Of 2, 3 and 4, 3 flew best for the controller that
// steers its track straight at the aim point (93.5 % of 1000 episodes of
// seed 4242 with run_in_leg_m = 8 km; README, "The drop task").
constexpr double kAimSlope = 3.0;

// The longest path drop's distance term measures: the range plus twice the
// run-in leg (the aim point's path is at most that; the planner's is
// clipped to it).
double LongestDropPath(const EnvParams& p) { return MaxRange(p) + 2.0 * p.run_in_leg_m; }

// The seven rows of drop.h's layout, without the planner's.
void WriteDropRows(const UavState& s, const LineOfSight& los, const EnvParams& p, float* rows) {
  const double psi_los = Azimuth(s.target_x - s.x, s.target_z - s.z);
  const double cos_psi = std::cos(s.psi), sin_psi = std::sin(s.psi);
  rows[0] = static_cast<float>(los.range / p.guidance_max_range_m);
  rows[1] = static_cast<float>(los.heading_error / kPi);
  rows[2] = static_cast<float>(s.ns / p.ny_max);
  rows[3] = static_cast<float>(WrapPi(s.psi_run - s.psi) / kPi);
  rows[4] = static_cast<float>(WrapPi(s.psi_run - psi_los) / kPi);
  rows[5] = static_cast<float>((s.wind_x * cos_psi + s.wind_z * sin_psi) / p.speed);
  rows[6] = static_cast<float>((-s.wind_x * sin_psi + s.wind_z * cos_psi) / p.speed);
}

}  // namespace

bool IsDropWin(const UavState& s, const EnvParams& p) {
  return RangeToTarget(s) <= p.drop_radius_m &&
         std::abs(WrapPi(GroundTrack(s, p) - s.psi_run)) <= p.run_in_tolerance_rad;
}

DropAim DropAimPoint(const UavState& s, const EnvParams& p) {
  const double run_x = std::cos(s.psi_run), run_z = std::sin(s.psi_run);
  const double to_drop_x = s.target_x - s.x, to_drop_z = s.target_z - s.z;
  const double behind = to_drop_x * run_x + to_drop_z * run_z;            // b
  const double offset = std::abs(to_drop_z * run_x - to_drop_x * run_z);  // |e|
  const double back =
      std::clamp(std::max({behind - MinTurnRadius(p), kAimSlope * offset, -kAimSlope * behind}),
                 0.0, p.run_in_leg_m);
  DropAim aim;
  aim.x = s.target_x - back * run_x;
  aim.z = s.target_z - back * run_z;
  aim.path_m = std::hypot(aim.x - s.x, aim.z - s.z) + back;
  return aim;
}

double PlannerPath(const UavState& s, const EnvParams& p) {
  // The planner reads the drop observation's rows; its time to go is flown
  // at the airspeed. Clipped to the bound of the aim point's path
  // (ShapingBounds).
  float rows[kDropRows];
  WriteDropRows(s, LineOfSightOf(s), p, rows);
  double time = DubinsDropPlanner(p, {}).TimeToGo(rows);
  // The planner flies to the drop point itself: a UAV a few metres off its
  // line on short final would need a loop. Drop wins inside the drop radius
  // on a track within the tolerance, so a straight flight on the present
  // track into the drop radius counts too, and the path ends where a win
  // does.
  const double track = GroundTrack(s, p);
  if (std::abs(WrapPi(track - s.psi_run)) <= p.run_in_tolerance_rad) {
    const double ux = std::cos(track), uz = std::sin(track);
    const double rx = s.target_x - s.x, rz = s.target_z - s.z;
    const double along = rx * ux + rz * uz;
    const double miss = std::abs(rx * uz - rz * ux);
    if (along > 0.0 && miss < p.drop_radius_m) {
      const double ground_speed =
          std::hypot(p.speed * std::cos(s.psi) + s.wind_x, p.speed * std::sin(s.psi) + s.wind_z);
      const double into_radius =
          std::max(0.0, along - std::sqrt(p.drop_radius_m * p.drop_radius_m - miss * miss));
      time = std::min(time, into_radius / ground_speed);
    }
  }
  return std::clamp(time * p.speed, 0.0, LongestDropPath(p));
}

double DropShapingPotential(const UavState& s, const EnvParams& p) {
  // Guidance's three factors, for the aim point instead of the drop
  // position, so that each stays in [0, 1] (the distance term in
  // [1 - (diagonal + 2 run_in_leg_m) / D_max, 1]) and guidance's measured
  // weights keep their meaning.
  const DropAim aim = DropAimPoint(s, p);
  const double aim_error = WrapPi(Azimuth(aim.x - s.x, aim.z - s.z) - GroundTrack(s, p));
  const double path_m = p.planner_path ? PlannerPath(s, p) : aim.path_m;
  return p.w_heading * HeadingFactor(aim_error) +
         p.w_manoeuvre * ManoeuvreFactor(s.ns / p.ny_max, aim_error) +
         p.w_distance * (1.0 - path_m / p.guidance_max_range_m);
}

void RefuseDropSettings(const config::RunConfig& cfg, const char* task_name,
                        std::vector<std::string>* problems) {
  const std::string not_this = std::string("not ") + task_name;
  if (cfg.reward().mode() == config::PROGRESS) {
    problems->push_back(
        "reward.mode=progress is defined for drop only (its path is the Dubins planner's), " +
        not_this);
  }
  if (cfg.reward().planner_path()) {
    problems->push_back(
        "reward.planner_path is defined for drop only (the planner flies to a run-in heading), " +
        not_this);
  }
  if (cfg.env().observe_planner()) {
    problems->push_back(
        "env.observe_planner is defined for drop only (the planner flies to a run-in heading), " +
        not_this);
  }
}

int DropTask::RowCount(const EnvParams& p) const { return kDropRows + (p.observe_planner ? 1 : 0); }

void DropTask::WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                         float* rows) const {
  WriteDropRows(s, los, p, rows);
  if (p.observe_planner) {
    rows[kDropRows] = static_cast<float>(DubinsDropPlanner(p, {}).Action(rows));
  }
}

void DropTask::AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const {
  rows->push_back({0.0, MaxRange(p) / p.guidance_max_range_m});  // d_LOS / D_max
  rows->push_back({-1.0, 1.0});                                  // delta_psi / pi
  rows->push_back({-1.0, 1.0});                                  // ns / ny_max
  rows->push_back({-1.0, 1.0});                                  // wrap(psi_run - psi) / pi
  rows->push_back({-1.0, 1.0});                                  // wrap(psi_run - psi_LOS) / pi
  const double wind = WindSpeedBound(p) / p.speed;
  rows->push_back({-wind, wind});                       // wind along the heading / v
  rows->push_back({-wind, wind});                       // wind across the heading / v
  if (p.observe_planner) rows->push_back({-1.0, 1.0});  // the planner's command
}

void DropTask::PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const {
  // spec §6: drop starts as guidance does.
  PlaceTargetAtRange(p, p.guidance_min_range_m, p.guidance_max_range_m, rng, s);
}

void DropTask::DrawAfterWind(const EnvParams&, Rng* rng, UavState* s) const {
  // Last, so that the episode starts where guidance's same episode does.
  s->psi_run = rng->Uniform(0.0, kTwoPi);
}

bool DropTask::IsWin(const UavState& s, const LineOfSight&, const EnvParams& p) const {
  return IsDropWin(s, p);
}

bool DropTask::HasRewardMode(config::RewardMode mode) const {
  return mode == config::PBRS || mode == config::PROGRESS;
}

double DropTask::Potential(const UavState& s, const LineOfSight&, const EnvParams& p) const {
  return DropShapingPotential(s, p);
}

double DropTask::ProgressPath(const UavState& s, const EnvParams& p) const {
  return PlannerPath(s, p);
}

Interval DropTask::ShapingBounds(const EnvParams& p) const {
  if (p.reward_mode == config::PBRS) return PbrsShapingBounds(p, LongestDropPath(p));
  AIRDROP_CHECK(p.reward_mode == config::PROGRESS);
  // w_d (P - P') / (v T), P in [0, longest].
  const double most = LongestDropPath(p) / (p.speed * p.step_s);
  Interval progress;
  AddWeighted(p.w_distance, -most, most, &progress);
  return progress;
}

// Chosen by measurement (seed 1, in process, MC test on the 1000 evaluation
// episodes; README, "The drop task"): guidance's twin critics, with
//   - networks twice guidance's width (actor 64-64-64, critic
//     64-128-128-64): 96.1 % mean over seeds 1-5 in process against 95.3 %
//     with guidance's 32-64-64 / 32-64-64-64, for more training time
//     (README).
//   - reward.mode=progress, w_d = 0.01: the progress along the Dubins
//     planner's path each step. Guidance's pbrs shaping on an aim point
//     reached 51 % (425 time-outs); pbrs on the planner's path 71 % with
//     gamma 0.998 and collapsed with 0.99 (pbrs telescopes: far from the
//     drop point the critic's true Q is nearly flat); progress 93-95 %.
//   - without action repeat, learn_every 8 (guidance: 64) and a replay
//     of 100000 transitions (about 200 episodes; 800 with repeat 4):
//     with guidance's 64 and 15000 every setting collapsed and recovered
//     again and again (validation 0-93 %); with 8 or 4 the validation
//     stays at 88-97 % after 500 episodes (16: still collapsed; 4 was no
//     better than 8 and takes 1.4x as long).
//   - 3000 episodes: long enough for the validation to settle.
//   - action_repeat 4 with learn_every 2 (one update per 8 environment
//     steps, as learn_every 8 without repeat): the agent decides every 2 s
//     and holds its action. 96.9 % [96.5, 97.3] over seeds 1-5 in process
//     against 96.1 % without, and the planner's win rate in the 0-5 and
//     5-10 m/s bands; with T = 0.5 s one action changes Q too little for
//     the critic to tell a straight leg from a slight curve (README,
//     "Action repeat"). Seed 1: repeat 2 94.9 %, repeat 4 with
//     learn_every 8 (4x fewer updates) 95.2 %.
//   - env.observe_planner: the Dubins planner's command as an eighth
//     observation row, with the policy tested (and validated) deciding
//     every step (eval.action_repeat 1, every task's default): 97.4 % over
//     seeds 1-5 in process, by wind band 98.3 / 97.7 / 96.3 % against the
//     planner's 97.5 / 97.7 / 96.2 %; without the row 96.8 % (95.5 % in
//     10-15 m/s), with it but tested holding 97.1 % (96.2 %). Without it
//     the 10-15 m/s band stayed half a point under the planner whatever
//     else was tried (README, "Drop results"). With edge rays as well
//     96.6 % (seeds 1-4), with action repeat 2 96.9 % (seeds 1-2).
// Wind: spec §6's [0, 15] m/s.
TaskDefaults DropTask::Defaults() const {
  return {
      .max_steps = 1500,
      .wind_min_mps = 0.0,
      .wind_max_mps = 15.0,
      .episodes = 3000,
      .learn_every = 2,
      .batch_size = 64,
      .capacity = 100000,
      .actor_hidden = {64, 64, 64},
      .critic_hidden = {64, 128, 128, 64},
      .reward_mode = config::PROGRESS,
      .w_heading = 0.0,
      .w_distance = 0.01,
      .w_manoeuvre = 0.0,
      .validate_every = 100,
      .twin_critics = true,
      .action_repeat = 4,
      .observe_planner = true,
  };
}

void DropTask::Validate(const config::RunConfig& cfg, std::vector<std::string>* problems) const {
  if (cfg.reward().mode() == config::PAPER) {
    // spec §3's paper shaping (Eqs. 15-16) knows nothing of a run-in heading:
    // added every step it would pay for flying at the drop position from any
    // side, and for never finishing (README).
    problems->push_back(
        "reward.mode=paper is not defined for drop, whose run-in heading the paper's shaping does "
        "not know: use reward.mode=pbrs");
  }
}

}  // namespace airdrop
