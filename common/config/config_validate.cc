#include "common/config/config_validate.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/base/limits.h"
#include "common/base/strings.h"
#include "common/config/config.h"
#include "common/config/config_reflect.h"
#include "common/sim/dynamics.h"
#include "common/sim/tasks.h"

namespace airdrop::config {
namespace {

using strings::Format;

// Collects the problems of one section. Non-finite doubles are reported once
// by Finite(), so the range checks skip them.
class Problems {
 public:
  void Add(std::string problem) { problems_.push_back(std::move(problem)); }

  // Every double / float anywhere in `message` (the section at `prefix`).
  void Finite(const google::protobuf::Message& message, std::string_view prefix) {
    reflect::ForEachFloatingValue(message, prefix, [this](const std::string& path, double value) {
      if (!std::isfinite(value)) {
        Add(path + " must be finite (got " + Format(value) + ")");
      }
    });
  }

  template <typename T>
  void Above(std::string_view name, T value, T bound) {
    if (!IsFinite(value) || value > bound) {
      return;
    }
    Add(std::string(name) + " must be > " + Format(bound) + " (got " + Format(value) + ")");
  }
  template <typename T>
  void AtLeast(std::string_view name, T value, T bound) {
    if (!IsFinite(value) || value >= bound) {
      return;
    }
    Add(std::string(name) + " must be >= " + Format(bound) + " (got " + Format(value) + ")");
  }
  // value in [low, high]
  template <typename T>
  void Closed(std::string_view name, T value, T low, T high) {
    if (!IsFinite(value) || (value >= low && value <= high)) {
      return;
    }
    Add(std::string(name) + " must be in [" + Format(low) + ", " + Format(high) + "] (got " +
        Format(value) + ")");
  }
  // value in (low, high]
  template <typename T>
  void OpenClosed(std::string_view name, T value, T low, T high) {
    if (!IsFinite(value) || (value > low && value <= high)) {
      return;
    }
    Add(std::string(name) + " must be in (" + Format(low) + ", " + Format(high) + "] (got " +
        Format(value) + ")");
  }
  // value in [low, high)
  template <typename T>
  void ClosedOpen(std::string_view name, T value, T low, T high) {
    if (!IsFinite(value) || (value >= low && value < high)) {
      return;
    }
    Add(std::string(name) + " must be in [" + Format(low) + ", " + Format(high) + ") (got " +
        Format(value) + ")");
  }
  // A double the learner keeps as a float: 0, or of a magnitude a float holds
  // without turning it into 0, a denormal or inf.
  void FloatRange(std::string_view name, double value) {
    const double magnitude = std::abs(value);
    if (!std::isfinite(value) || value == 0.0 || (magnitude >= FLT_MIN && magnitude <= FLT_MAX)) {
      return;
    }
    Add(std::string(name) + " must be 0 or of a magnitude in [" + Format(FLT_MIN) + ", " +
        Format(FLT_MAX) + "], the range of the learner's floats (got " + Format(value) + ")");
  }

  Status Result() const {
    return problems_.empty() ? Status::Ok() : Status::Error(strings::Join(problems_, "; "));
  }

 private:
  template <typename T>
  static bool IsFinite(T value) {
    if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(value);
    } else {
      return true;
    }
  }

  std::vector<std::string> problems_;
};

void CheckHidden(std::string_view name, const google::protobuf::RepeatedField<int32_t>& sizes,
                 Problems* p) {
  if (sizes.empty()) {
    p->Add(std::string(name) + " must not be empty");
    return;
  }
  for (int i = 0; i < sizes.size(); ++i) {
    p->Closed(std::string(name) + "[" + std::to_string(i) + "]", sizes.Get(i), 1,
              limits::kMaxHiddenUnits);
  }
}

// spec §6: a speed range in [0, speed), gusts a stable OU process, and the
// strongest wind (mean plus the largest gust, sqrt(2) x the per-component
// clip) below the UAV's airspeed, so it always makes headway over the ground
// and its ground track is defined.
void CheckWind(const EnvConfig& env, Problems* p) {
  p->AtLeast("env.wind_min_mps", env.wind_min_mps(), 0.0);
  if (env.wind_max_mps() < env.wind_min_mps()) {
    p->Add("env.wind_max_mps must be >= env.wind_min_mps (got " + Format(env.wind_max_mps()) +
           " < " + Format(env.wind_min_mps()) + ")");
  }
  p->OpenClosed("env.wind_gust_kappa", env.wind_gust_kappa(), 0.0, 1.0);
  p->AtLeast("env.wind_gust_sigma_mps", env.wind_gust_sigma_mps(), 0.0);
  p->AtLeast("env.wind_gust_max_mps", env.wind_gust_max_mps(), 0.0);
  const double gust = env.wind_gusts() ? std::sqrt(2.0) * env.wind_gust_max_mps() : 0.0;
  const double strongest = env.wind_max_mps() + gust;
  if (std::isfinite(strongest) && env.speed_mps() > 0.0 && strongest >= env.speed_mps()) {
    if (env.wind_gusts()) {
      p->Add(
          "env.wind_max_mps + sqrt(2) * env.wind_gust_max_mps must be < env.speed_mps, or the "
          "wind can stop the UAV over the ground (got " +
          Format(env.wind_max_mps()) + " + sqrt(2) * " + Format(env.wind_gust_max_mps()) + " = " +
          Format(strongest) + " >= " + Format(env.speed_mps()) + ")");
    } else {
      p->Add(
          "env.wind_max_mps must be < env.speed_mps, or the wind can stop the UAV over the "
          "ground (got " +
          Format(env.wind_max_mps()) + " >= " + Format(env.speed_mps()) + ")");
    }
  }
}

// "turn_round, guidance or drop": every task of the registry.
std::string TaskNames() {
  std::string names;
  const auto tasks = AllTasks();
  for (size_t i = 0; i < tasks.size(); ++i) {
    names += i == 0 ? "" : i + 1 == tasks.size() ? " or " : ", ";
    names += tasks[i]->name();
  }
  return names;
}

}  // namespace

Status ValidateEnv(const EnvConfig& env) {
  Problems p;
  p.Finite(env, "env");
  p.Above("env.airspace_size_m", env.airspace_size_m(), 0.0);
  p.Above("env.speed_mps", env.speed_mps(), 0.0);
  p.Above("env.ny_max_g", env.ny_max_g(), 0.0);
  p.Above("env.gravity_mps2", env.gravity_mps2(), 0.0);
  p.Above("env.step_s", env.step_s(), 0.0);
  p.OpenClosed("env.win_heading_deg", env.win_heading_deg(), 0.0, 180.0);
  p.AtLeast("env.turn_round_min_target_m", env.turn_round_min_target_m(), 0.0);
  p.Above("env.drop_radius_m", env.drop_radius_m(), 0.0);
  p.Above("env.edge_ray_range_m", env.edge_ray_range_m(), 0.0);
  p.AtLeast("env.guidance_min_range_m", env.guidance_min_range_m(), 0.0);
  p.Above("env.guidance_max_range_m", env.guidance_max_range_m(), 0.0);
  if (env.guidance_min_range_m() >= env.guidance_max_range_m()) {
    p.Add("env.guidance_min_range_m must be < env.guidance_max_range_m (got " +
          Format(env.guidance_min_range_m()) + " >= " + Format(env.guidance_max_range_m()) + ")");
  }
  // A start-to-target distance at least the diagonal cannot be sampled.
  const double diagonal = std::sqrt(2.0) * env.airspace_size_m();
  if (std::isfinite(diagonal) && env.airspace_size_m() > 0.0) {
    if (env.turn_round_min_target_m() >= diagonal) {
      p.Add("env.turn_round_min_target_m must be < the airspace diagonal " + Format(diagonal) +
            " (got " + Format(env.turn_round_min_target_m()) + ")");
    }
    if (env.guidance_min_range_m() >= diagonal) {
      p.Add("env.guidance_min_range_m must be < the airspace diagonal " + Format(diagonal) +
            " (got " + Format(env.guidance_min_range_m()) + ")");
    }
  }
  p.AtLeast("env.max_steps", env.max_steps(), 1);
  CheckWind(env, &p);
  p.OpenClosed("env.run_in_tolerance_deg", env.run_in_tolerance_deg(), 0.0, 180.0);
  return p.Result();
}

Status ValidateReward(const RewardConfig& reward) {
  Problems p;
  p.Finite(reward, "reward");
  if (reward.mode() == REWARD_MODE_UNSPECIFIED) {
    p.Add("reward.mode must be paper, pbrs or progress (got " + RewardModeName(reward.mode()) +
          ")");
  }
  if (reward.mode() == PROGRESS && (reward.w_heading() != 0.0 || reward.w_manoeuvre() != 0.0)) {
    p.Add(
        "reward.mode=progress has the one term w_d (P(s) - P(s')) / (v T): reward.w_heading and "
        "reward.w_manoeuvre must be 0 (got " +
        Format(reward.w_heading()) + ", " + Format(reward.w_manoeuvre()) + ")");
  }
  p.Closed("reward.win_reward", reward.win_reward(), 0.0, 1e3);
  p.Closed("reward.w_heading", reward.w_heading(), 0.0, 1e3);
  p.Closed("reward.w_distance", reward.w_distance(), 0.0, 1e3);
  p.Closed("reward.w_manoeuvre", reward.w_manoeuvre(), 0.0, 1e3);
  p.Closed("reward.w_smoothness", reward.w_smoothness(), 0.0, 1e3);
  p.Closed("reward.out_of_bounds_penalty", reward.out_of_bounds_penalty(), 0.0, 1e3);
  p.Closed("reward.run_in_leg_m", reward.run_in_leg_m(), 0.0, 1e6);
  return p.Result();
}

Status ValidateAgent(const AgentConfig& agent, int state_dim) {
  Problems p;
  p.Finite(agent, "agent");
  CheckHidden("agent.actor_hidden", agent.actor_hidden(), &p);
  CheckHidden("agent.critic_hidden", agent.critic_hidden(), &p);
  // The actor must fit the learner's weights message (idl/airdrop.idl).
  if (agent.actor_hidden_size() > limits::kMaxActorHiddenLayers) {
    p.Add("agent.actor_hidden must have at most " + Format(limits::kMaxActorHiddenLayers) +
          " layers, the bound of the weights message (got " + Format(agent.actor_hidden_size()) +
          ")");
  } else {
    long long params = 0;
    int inputs = state_dim;
    for (const int32_t units : agent.actor_hidden()) {
      params += static_cast<long long>(inputs) * units + units;
      inputs = units;
    }
    params += inputs + 1;  // the output layer: one action
    if (params > limits::kMaxActorParams) {
      p.Add("agent.actor_hidden gives an actor of " + Format(params) +
            " parameters, more than the " + Format(limits::kMaxActorParams) +
            " of the weights message");
    }
  }
  p.OpenClosed("agent.actor_lr", agent.actor_lr(), 0.0, 1.0);
  p.OpenClosed("agent.critic_lr", agent.critic_lr(), 0.0, 1.0);
  p.Closed("agent.gamma", agent.gamma(), 0.0, 1.0);
  p.Closed("agent.action_repeat", agent.action_repeat(), 1, 64);
  p.OpenClosed("agent.tau", agent.tau(), 0.0, 1.0);
  p.ClosedOpen("agent.adam_beta1", agent.adam_beta1(), 0.0, 1.0);
  p.ClosedOpen("agent.adam_beta2", agent.adam_beta2(), 0.0, 1.0);
  p.Above("agent.adam_eps", agent.adam_eps(), 0.0);
  p.AtLeast("agent.policy_delay", agent.policy_delay(), 1);
  p.AtLeast("agent.target_noise", agent.target_noise(), 0.0);
  p.AtLeast("agent.target_noise_clip", agent.target_noise_clip(), 0.0);
  p.AtLeast("agent.grad_clip_norm", agent.grad_clip_norm(), 0.0);
  p.Above("agent.reward_scale", agent.reward_scale(), 0.0);
  p.Closed("agent.policy_smoothness", agent.policy_smoothness(), 0.0, 1e3);
  // DdpgOptions keeps these as floats (learner/ddpg.h).
  for (const auto& [name, value] : std::initializer_list<std::pair<const char*, double>>{
           {"agent.actor_lr", agent.actor_lr()},
           {"agent.critic_lr", agent.critic_lr()},
           {"agent.tau", agent.tau()},
           {"agent.adam_eps", agent.adam_eps()},
           {"agent.target_noise", agent.target_noise()},
           {"agent.target_noise_clip", agent.target_noise_clip()},
           {"agent.grad_clip_norm", agent.grad_clip_norm()},
           {"agent.reward_scale", agent.reward_scale()}}) {
    p.FloatRange(name, value);
  }
  return p.Result();
}

Status ValidateNoise(const NoiseConfig& noise) {
  Problems p;
  p.Finite(noise, "noise");
  p.AtLeast("noise.kappa", noise.kappa(), 0.0);
  p.AtLeast("noise.sigma", noise.sigma(), 0.0);
  p.Above("noise.dt", noise.dt(), 0.0);
  const double decay = noise.kappa() * noise.dt();
  if (std::isfinite(decay) && noise.kappa() >= 0.0 && noise.dt() > 0.0 && decay >= 2.0) {
    p.Add("noise.kappa * noise.dt must be < 2, or the OU update diverges (got " +
          Format(noise.kappa()) + " * " + Format(noise.dt()) + " = " + Format(decay) + ")");
  }
  return p.Result();
}

Status ValidateReplay(const ReplayConfig& replay) {
  Problems p;
  p.Finite(replay, "replay");
  p.Closed("replay.alpha", replay.alpha(), limits::kReplayAlphaMin, limits::kReplayAlphaMax);
  p.Closed("replay.beta0", replay.beta0(), 0.0, 1.0);
  p.AtLeast("replay.beta_increment", replay.beta_increment(), 0.0);
  p.Above("replay.priority_eps", replay.priority_eps(), 0.0);
  p.AtLeast("replay.capacity", replay.capacity(), 1);
  p.AtLeast("replay.batch_size", replay.batch_size(), 1);
  if (replay.batch_size() > replay.capacity()) {
    p.Add("replay.batch_size must be <= replay.capacity (got " + Format(replay.batch_size()) +
          " > " + Format(replay.capacity()) + ")");
  } else if (replay.batch_size() > limits::kMaxWireBatch) {
    p.Add("replay.batch_size must be <= " + Format(limits::kMaxWireBatch) +
          ", the wire bound of a sample batch (got " + Format(replay.batch_size()) + ")");
  }
  p.Closed("replay.max_batch_transitions", replay.max_batch_transitions(), 1,
           limits::kMaxWireBatch);
  p.Closed("replay.max_stream_gap", replay.max_stream_gap(), 0.0, 1e12);
  p.AtLeast("replay.learn_every", replay.learn_every(), 1);
  // Only meaningful when [batch_size, capacity] is not empty (reported above).
  if (replay.batch_size() <= replay.capacity() &&
      (replay.min_size() < replay.batch_size() || replay.min_size() > replay.capacity())) {
    p.Add("replay.min_size must be in [replay.batch_size, replay.capacity] = [" +
          Format(replay.batch_size()) + ", " + Format(replay.capacity()) + "] (got " +
          Format(replay.min_size()) + ")");
  }
  // The rate limiter (replay/rate_limiter.h) needs a lead of at least one
  // sample and one insert's worth of samples, k / K.
  if (replay.batch_size() >= 1 && replay.learn_every() >= 1) {
    const double samples_per_insert =
        static_cast<double>(replay.batch_size()) / static_cast<double>(replay.learn_every());
    const double least = std::max(1.0, samples_per_insert);
    const double tolerance = replay.samples_per_insert_tolerance();
    if (std::isfinite(tolerance) && tolerance < least) {
      p.Add(
          "replay.samples_per_insert_tolerance must be >= max(1, replay.batch_size / "
          "replay.learn_every) = " +
          Format(least) + " (got " + Format(tolerance) + ")");
    }
  }
  return p.Result();
}

Status ValidateSchedule(const ScheduleConfig& schedule) {
  Problems p;
  p.Finite(schedule, "schedule");
  p.AtLeast("schedule.episodes", schedule.episodes(), 1);
  p.Closed("schedule.envs_per_actor", schedule.envs_per_actor(), 1, 65536);
  p.AtLeast("schedule.log_every_episodes", schedule.log_every_episodes(), 1);
  p.AtLeast("schedule.validate_every_episodes", schedule.validate_every_episodes(), 0);
  if (schedule.keep_best_policy() && schedule.validate_every_episodes() == 0) {
    p.Add(
        "schedule.keep_best_policy needs schedule.validate_every_episodes > 0 (set one, or "
        "schedule.keep_best_policy=false for the final policy)");
  }
  p.AtLeast("schedule.validate_episodes", schedule.validate_episodes(), 1);
  p.AtLeast("schedule.checkpoint_period_s", schedule.checkpoint_period_s(), 0.0);
  p.Closed("schedule.checkpoint_every_fraction", schedule.checkpoint_every_fraction(), 0.0, 1.0);
  return p.Result();
}

Status ValidateEval(const EvalConfig& eval) {
  Problems p;
  p.AtLeast("eval.episodes", eval.episodes(), 1);
  p.Closed("eval.action_repeat", eval.action_repeat(), 0, 1000);
  return p.Result();
}

Status Validate(const RunConfig& cfg) {
  std::vector<std::string> problems;
  if (cfg.task() == TASK_UNSPECIFIED) {
    problems.push_back("task must be " + TaskNames() + " (got " + TaskName(cfg.task()) + ")");
  }
  const airdrop::Task& task = TaskOf(cfg.task());
  for (const Status& section :
       {ValidateEnv(cfg.env()), ValidateReward(cfg.reward()),
        ValidateAgent(cfg.agent(), task.ObservationSize(EnvParams::FromConfig(cfg))),
        ValidateNoise(cfg.noise()), ValidateReplay(cfg.replay()), ValidateSchedule(cfg.schedule()),
        ValidateEval(cfg.eval())}) {
    if (!section.ok()) {
      problems.push_back(section.message());
    }
  }
  if (cfg.task() != TASK_UNSPECIFIED) {
    task.Validate(cfg, &problems);
  }
  // A block of held actions must not straddle the time-out, whose last
  // transition bootstraps with gamma^k.
  const int repeat = cfg.agent().action_repeat();
  if (repeat >= 1 && cfg.env().max_steps() >= 1 && cfg.env().max_steps() % repeat != 0) {
    problems.push_back("env.max_steps (" + std::to_string(cfg.env().max_steps()) +
                       ") must be a multiple of agent.action_repeat (" + std::to_string(repeat) +
                       ")");
  }
  return problems.empty() ? Status::Ok() : Status::Error(strings::Join(problems, "; "));
}

}  // namespace airdrop::config
