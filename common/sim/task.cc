#include "common/sim/task.h"

#include <algorithm>

#include "common/base/status.h"
#include "common/sim/geometry.h"

namespace airdrop {
namespace {

constexpr int kEdgeRays = 3;

}  // namespace

int Task::ObservationSize(const EnvParams& p) const {
  return RowCount(p) + (p.observe_edges ? kEdgeRays : 0);
}

void Task::Observe(const UavState& s, const LineOfSight& los, const EnvParams& p,
                   float* observation) const {
  WriteRows(s, los, p, observation);
  if (p.observe_edges) {
    float* ray = observation + RowCount(p);
    for (double offset : {0.0, -0.25 * kPi, 0.25 * kPi}) {
      const double d = RayToBoundary(s.x, s.z, s.psi + offset, p.airspace_m);
      *ray++ = static_cast<float>(std::min(1.0, d / p.edge_ray_range_m));
    }
  }
}

std::vector<Interval> Task::ObservationBounds(const EnvParams& p) const {
  std::vector<Interval> rows;
  AddRowBounds(p, &rows);
  AIRDROP_CHECK(static_cast<int>(rows.size()) == RowCount(p));
  if (p.observe_edges) rows.insert(rows.end(), kEdgeRays, Interval{0.0, 1.0});
  return rows;
}

void Task::DrawAfterWind(const EnvParams&, Rng*, UavState*) const {}

double Task::PaperTerm(const LineOfSight&, const LineOfSight&, double, const EnvParams&) const {
  AIRDROP_CHECK(false && "reward.mode=paper is not a mode of this task");
  return 0.0;
}

double Task::ProgressPath(const UavState&, const EnvParams&) const {
  AIRDROP_CHECK(false && "reward.mode=progress is not a mode of this task");
  return 0.0;
}

void Task::ApplyDefaults(config::RunConfig* cfg) const {
  const TaskDefaults d = Defaults();

  config::EnvConfig* env = cfg->mutable_env();
  if (!env->has_max_steps()) {
    env->set_max_steps(d.max_steps);
  }
  if (!env->has_wind_min_mps()) {
    env->set_wind_min_mps(d.wind_min_mps);
  }
  if (!env->has_wind_max_mps()) {
    env->set_wind_max_mps(d.wind_max_mps);
  }
  if (!env->has_observe_planner()) {
    env->set_observe_planner(d.observe_planner);
  }

  config::ScheduleConfig* schedule = cfg->mutable_schedule();
  if (!schedule->has_episodes()) {
    schedule->set_episodes(d.episodes);
  }
  if (!schedule->has_validate_every_episodes()) {
    schedule->set_validate_every_episodes(d.validate_every);
  }

  config::ReplayConfig* replay = cfg->mutable_replay();
  if (!replay->has_learn_every()) {
    replay->set_learn_every(d.learn_every);
  }
  if (!replay->has_batch_size()) {
    replay->set_batch_size(d.batch_size);
  }
  if (!replay->has_capacity()) {
    replay->set_capacity(d.capacity);
  }

  config::AgentConfig* agent = cfg->mutable_agent();
  if (!agent->has_twin_critics()) {
    agent->set_twin_critics(d.twin_critics);
  }
  if (!agent->has_action_repeat()) {
    agent->set_action_repeat(d.action_repeat);
  }
  if (agent->actor_hidden_size() == 0) {
    agent->mutable_actor_hidden()->Add(d.actor_hidden.begin(), d.actor_hidden.end());
  }
  if (agent->critic_hidden_size() == 0) {
    agent->mutable_critic_hidden()->Add(d.critic_hidden.begin(), d.critic_hidden.end());
  }

  config::RewardConfig* reward = cfg->mutable_reward();
  if (!reward->has_mode()) {
    reward->set_mode(d.reward_mode);
  }
  const PaperFactors factors = PaperShapingFactors();
  const bool paper = reward->mode() == config::PAPER;
  const bool progress = reward->mode() == config::PROGRESS;  // w_d only
  if (!reward->has_w_heading()) {
    reward->set_w_heading(progress || (paper && !factors.heading) ? 0.0 : d.w_heading);
  }
  if (!reward->has_w_distance()) {
    reward->set_w_distance(paper && !factors.distance ? 0.0 : d.w_distance);
  }
  if (!reward->has_w_manoeuvre()) {
    reward->set_w_manoeuvre(progress ? 0.0 : d.w_manoeuvre);
  }
}

void PlaceTargetAtRange(const EnvParams& p, double min_range_m, double max_range_m, Rng* rng,
                        UavState* s) {
  for (int attempt = 0;; ++attempt) {
    s->target_x = rng->Uniform(0.0, p.airspace_m);
    s->target_z = rng->Uniform(0.0, p.airspace_m);
    const double d = RangeToTarget(*s);
    if (d >= min_range_m && d <= max_range_m) break;
    if (attempt > 100000) {  // the configuration makes the region (nearly) empty
      AIRDROP_CHECK(false && "no admissible target position: check env ranges");
    }
  }
}

}  // namespace airdrop
