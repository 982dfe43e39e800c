#include "common/sim/tasks/guidance.h"

#include "common/base/strings.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks/drop.h"

namespace airdrop {

void GuidanceTask::WriteRows(const UavState& s, const LineOfSight& los, const EnvParams& p,
                             float* rows) const {
  rows[0] = static_cast<float>(los.range / p.guidance_max_range_m);
  rows[1] = static_cast<float>(los.heading_error / kPi);
  rows[2] = static_cast<float>(s.ns / p.ny_max);
}

void GuidanceTask::AddRowBounds(const EnvParams& p, std::vector<Interval>* rows) const {
  rows->push_back({0.0, MaxRange(p) / p.guidance_max_range_m});  // d_LOS / D_max
  rows->push_back({-1.0, 1.0});                                  // delta_psi / pi
  rows->push_back({-1.0, 1.0});                                  // ns / ny_max
}

void GuidanceTask::PlaceTarget(const EnvParams& p, Rng* rng, UavState* s) const {
  PlaceTargetAtRange(p, p.guidance_min_range_m, p.guidance_max_range_m, rng, s);
}

bool GuidanceTask::IsWin(const UavState&, const LineOfSight& los, const EnvParams& p) const {
  return los.range <= p.drop_radius_m;
}

bool GuidanceTask::HasRewardMode(config::RewardMode mode) const {
  return mode == config::PAPER || mode == config::PBRS;
}

double GuidanceTask::Potential(const UavState& s, const LineOfSight& los,
                               const EnvParams& p) const {
  return TargetPotential(p, los, s.ns);
}

double GuidanceTask::PaperTerm(const LineOfSight& before, const LineOfSight& after,
                               double step_length, const EnvParams& p) const {
  return p.w_distance * DistanceFactor(before.range, after.range, step_length);  // Eq. 16
}

Interval GuidanceTask::ShapingBounds(const EnvParams& p) const {
  if (p.reward_mode == config::PBRS) return PbrsShapingBounds(p, MaxRange(p));
  Interval paper;  // Eq. 16: w_d q + w_m m
  AddWeighted(p.w_distance, 0, 1, &paper);
  AddWeighted(p.w_manoeuvre, 0, 1, &paper);
  return paper;
}

// Sources: spec §2 (max_steps), spec §4 / Tables 2, 6 (episodes M, learn_every
// K, batch k, capacity D), Tables 7, 8 (networks), spec §3 and README
// (reward: the mode and weights with the best Monte-Carlo win rate), README
// (validate_every for keep_best_policy; twin_critics, "Stable guidance").
TaskDefaults GuidanceTask::Defaults() const {
  return {
      .max_steps = 1000,
      .wind_min_mps = 0.0,
      .wind_max_mps = 0.0,
      .episodes = 6000,
      .learn_every = 64,
      .batch_size = 64,
      .capacity = 10000,
      .actor_hidden = {32, 64, 64},
      .critic_hidden = {32, 64, 64, 64},
      .reward_mode = config::PBRS,
      .w_heading = 0.5,
      .w_distance = 0.5,
      .w_manoeuvre = 0.5,
      .validate_every = 100,
      .twin_critics = true,
      .action_repeat = 1,
      .observe_planner = false,
  };
}

void GuidanceTask::Validate(const config::RunConfig& cfg,
                            std::vector<std::string>* problems) const {
  RefuseDropSettings(cfg, name(), problems);
  const config::RewardConfig& reward = cfg.reward();
  if (reward.mode() == config::PAPER && reward.w_heading() != 0.0) {
    problems->push_back("reward.w_heading must be 0 for " + std::string(name()) +
                        " with reward.mode=paper, whose shaping is F = w_d q + w_m m (spec §3, "
                        "Eq. 16) (got " +
                        strings::Format(reward.w_heading()) + ")");
  }
}

}  // namespace airdrop
