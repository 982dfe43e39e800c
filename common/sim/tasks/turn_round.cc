#include "common/sim/tasks/turn_round.h"

#include <cmath>

#include "common/base/strings.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks/drop.h"

namespace airdrop {

void TurnRoundTask::WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                              float* rows) const {
  rows[0] = static_cast<float>(los.heading_error / kPi);
  rows[1] = static_cast<float>(s.ns / p.ny_max);
}

void TurnRoundTask::AddRowBounds(const EnvParams&, std::vector<Interval>* rows) const {
  rows->push_back({-1.0, 1.0});  // delta_psi / pi
  rows->push_back({-1.0, 1.0});  // ns / ny_max
}

void TurnRoundTask::PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const {
  PlaceTargetAtRange(p, p.turn_round_min_target_m, 1e300, rng, s);
}

bool TurnRoundTask::IsWin(const UavState&, const LineOfSight& los, const EnvParams& p) const {
  return std::abs(los.heading_error) <= p.win_heading_rad;
}

bool TurnRoundTask::HasRewardMode(config::RewardMode mode) const {
  return mode == config::PAPER || mode == config::PBRS;
}

double TurnRoundTask::Potential(const UavState& s, const LineOfSight& los,
                                const EnvParams& p) const {
  return TargetPotential(p, los, s.ns);
}

double TurnRoundTask::PaperTerm(const LineOfSight&, const LineOfSight& after, double,
                                const EnvParams& p) const {
  return p.w_heading * HeadingFactor(after.heading_error);  // Eq. 15
}

Interval TurnRoundTask::ShapingBounds(const EnvParams& p) const {
  if (p.reward_mode == config::PBRS) return PbrsShapingBounds(p, MaxRange(p));
  Interval paper;  // Eq. 15: w_h h + w_m m
  AddWeighted(p.w_heading, 0, 1, &paper);
  AddWeighted(p.w_manoeuvre, 0, 1, &paper);
  return paper;
}

// Sources: spec §2 (max_steps), spec §4 / Tables 2, 6 (episodes M, learn_every
// K, batch k, capacity D), Tables 3, 4 (networks), spec §3 and README
// (reward: the mode and weights with the best Monte-Carlo win rate), README
// (validate_every for keep_best_policy). Phi = 0.25 h + 0.25 m beat the spec's
// probe's 0.5 h + 0.5 m over 40 in-process seeds (98.5 % against 95.6 %
// mean, no seed below 95 % against 4; deploy/seed_sweep.sh, README).
// TASK_UNSPECIFIED gets this column too (config::Validate refuses it).
TaskDefaults TurnRoundTask::Defaults() const {
  return {
      .max_steps = 300,
      .wind_min_mps = 0.0,
      .wind_max_mps = 0.0,
      .episodes = 1000,
      .learn_every = 32,
      .batch_size = 32,
      .capacity = 5000,
      .actor_hidden = {32, 64},
      .critic_hidden = {32, 64},
      .reward_mode = config::PBRS,
      .w_heading = 0.25,
      .w_distance = 0.0,
      .w_manoeuvre = 0.25,
      .validate_every = 50,
      .twin_critics = false,
      .action_repeat = 1,
      .observe_planner = false,
  };
}

void TurnRoundTask::Validate(const config::RunConfig& cfg,
                             std::vector<std::string>* problems) const {
  RefuseDropSettings(cfg, name(), problems);
  const config::RewardConfig& reward = cfg.reward();
  if (reward.mode() == config::PAPER && reward.w_distance() != 0.0) {
    problems->push_back("reward.w_distance must be 0 for " + std::string(name()) +
                        " with reward.mode=paper, whose shaping is F = w_h h + w_m m (spec §3, "
                        "Eq. 15) (got " +
                        strings::Format(reward.w_distance()) + ")");
  }
}

}  // namespace airdrop
