#include "common/sim/task_defaults.h"

#include <cstdint>
#include <vector>

namespace airdrop::config {
namespace {

struct TaskDefaults {
  int32_t max_steps;
  double wind_min_mps;
  double wind_max_mps;
  int32_t episodes;
  int32_t learn_every;
  int32_t batch_size;
  int32_t capacity;
  std::vector<int32_t> actor_hidden;
  std::vector<int32_t> critic_hidden;
  RewardMode reward_mode;
  double w_heading;
  double w_distance;
  double w_manoeuvre;
  int32_t validate_every;
  bool twin_critics;
  int32_t action_repeat;
  bool observe_planner;
};

// ===========================================================================
// Task-dependent defaults: the ONE place to change them. These are the fields
// that config.proto leaves without a [default]. TASK_UNSPECIFIED gets the
// turn-round column (Validate() rejects it anyway).
//
// With reward.mode=paper a weight whose factor the task's paper shaping
// does not have (SPEC 3: turn round w_h h + w_m m, guidance w_d q + w_m m)
// gets 0, whatever the column below says.
//
// The reward rows follow SPEC 3: the mode and weights with the best
// Monte-Carlo win rate. For turn round, Phi = 0.25 h + 0.25 m beat SPEC's
// probe's 0.5 h + 0.5 m over 40 in-process seeds (98.5 % against 95.6 %
// mean, no seed below 95 % against 4; deploy/seed_sweep.sh, README).
//
// Drop (SPEC 6), chosen by measurement (seed 1, in process, MC test on the
// 1000 evaluation episodes; README, "The drop task"): guidance's twin
// critics, with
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
// ===========================================================================
TaskDefaults TaskDefaultsFor(Task task) {
  const auto pick = [task](auto turn_round, auto guidance, auto drop) {
    return task == DROP ? drop : task == GUIDANCE ? guidance : turn_round;
  };
  using Sizes = std::vector<int32_t>;
  // clang-format off
  // Sources: SPEC 2 and 6 (max_steps, wind), SPEC 4 / Tables 2, 6
  // (episodes M, learn_every K, batch k, capacity D), Tables 3, 4, 7, 8
  // (networks), SPEC 3 and README (reward: chosen by MC win rate), README
  // (validate_every for keep_best_policy; twin_critics, "Stable guidance").
  return {
      //                     turn round     guidance               drop
      .max_steps      = pick(300,           1000,                  1500),
      .wind_min_mps   = pick(0.0,           0.0,                   0.0),
      .wind_max_mps   = pick(0.0,           0.0,                   15.0),
      .episodes       = pick(1000,          6000,                  3000),
      .learn_every    = pick(32,            64,                    2),
      .batch_size     = pick(32,            64,                    64),
      .capacity       = pick(5000,          10000,                 100000),
      .actor_hidden   = pick(Sizes{32, 64}, Sizes{32, 64, 64},     Sizes{64, 64, 64}),
      .critic_hidden  = pick(Sizes{32, 64}, Sizes{32, 64, 64, 64}, Sizes{64, 128, 128, 64}),
      .reward_mode    = pick(PBRS,          PBRS,                  PROGRESS),
      .w_heading      = pick(0.25,          0.5,                   0.0),
      .w_distance     = pick(0.0,           0.5,                   0.01),
      .w_manoeuvre    = pick(0.25,          0.5,                   0.0),
      .validate_every = pick(50,            100,                   100),
      .twin_critics   = pick(false,         true,                  true),
      .action_repeat  = pick(1,             1,                     4),
      .observe_planner = pick(false,        false,                 true),
  };
  // clang-format on
}

}  // namespace

bool PaperModeUsesHeading(Task task) { return task == TURN_ROUND || task == TASK_UNSPECIFIED; }
bool PaperModeUsesDistance(Task task) { return task == GUIDANCE; }

int ObservationDim(Task task, bool observe_edges, bool observe_planner) {
  int dim = 2;  // turn round: delta_psi, N_s (SPEC 2)
  if (task == GUIDANCE) {
    dim = 3;  // d_LOS, delta_psi, N_s (SPEC 2)
  } else if (task == DROP) {
    dim = 7;                     // guidance's, run-in angles and the wind (SPEC 6; uav_env.h)
    if (observe_planner) ++dim;  // the Dubins planner's command
  }
  return dim + (observe_edges ? 3 : 0);
}

void ApplyTaskDefaults(RunConfig* cfg) {
  const TaskDefaults d = TaskDefaultsFor(cfg->task());

  EnvConfig* env = cfg->mutable_env();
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

  ScheduleConfig* schedule = cfg->mutable_schedule();
  if (!schedule->has_episodes()) {
    schedule->set_episodes(d.episodes);
  }
  if (!schedule->has_validate_every_episodes()) {
    schedule->set_validate_every_episodes(d.validate_every);
  }

  ReplayConfig* replay = cfg->mutable_replay();
  if (!replay->has_learn_every()) {
    replay->set_learn_every(d.learn_every);
  }
  if (!replay->has_batch_size()) {
    replay->set_batch_size(d.batch_size);
  }
  if (!replay->has_capacity()) {
    replay->set_capacity(d.capacity);
  }

  AgentConfig* agent = cfg->mutable_agent();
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

  RewardConfig* reward = cfg->mutable_reward();
  if (!reward->has_mode()) {
    reward->set_mode(d.reward_mode);
  }
  const bool paper = reward->mode() == PAPER;
  const bool progress = reward->mode() == PROGRESS;  // w_d only
  if (!reward->has_w_heading()) {
    reward->set_w_heading(progress || (paper && !PaperModeUsesHeading(cfg->task())) ? 0.0
                                                                                    : d.w_heading);
  }
  if (!reward->has_w_distance()) {
    reward->set_w_distance(paper && !PaperModeUsesDistance(cfg->task()) ? 0.0 : d.w_distance);
  }
  if (!reward->has_w_manoeuvre()) {
    reward->set_w_manoeuvre(progress ? 0.0 : d.w_manoeuvre);
  }
}

}  // namespace airdrop::config
