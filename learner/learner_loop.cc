#include "learner/learner_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "common/config/config.h"

namespace airdrop {

LearnerLoop::LearnerLoop(const config::RunConfig& cfg, const LearnerLoopOptions& options)
    : cfg_(cfg),
      options_(options),
      artifacts_(options.out_dir),
      ddpg_(std::make_unique<Ddpg>(DdpgOptions::FromConfig(cfg))),
      keeper_(cfg, ""),
      budget_(static_cast<uint64_t>(cfg.schedule().episodes())),
      beta_(cfg.replay().beta0()),
      start_(Clock::now()),
      last_checkpoint_(start_) {
  const double fraction = cfg.schedule().checkpoint_every_fraction();
  if (fraction > 0) {
    const double step = std::round(fraction * static_cast<double>(budget_));
    checkpoint_episode_step_ = std::max<uint64_t>(1, static_cast<uint64_t>(step));
  }
  const double period = cfg.schedule().checkpoint_period_s();
  if (period > 0) {
    checkpoint_period_ =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
  }
}

StatusOr<std::unique_ptr<LearnerLoop>> LearnerLoop::Create(const config::RunConfig& cfg,
                                                           const LearnerLoopOptions& options) {
  if (!options.resume) {
    std::unique_ptr<LearnerLoop> loop(new LearnerLoop(cfg, options));
    if (Status s = loop->StartFresh(); !s.ok()) {
      return s;
    }
    return loop;
  }
  if (options.out_dir.empty()) {
    return Status::Error("cannot resume: no run folder given");
  }
  auto saved = RunArtifacts::ReadConfig(options.out_dir);
  if (!saved.ok()) {
    return Status::Error("cannot resume " + options.out_dir + ": " + saved.status().message());
  }
  if (config::ToText(*saved) != config::ToText(cfg)) {
    spdlog::info("resuming {} with the configuration saved there", options.out_dir);
  }
  std::unique_ptr<LearnerLoop> loop(new LearnerLoop(*saved, options));
  if (Status s = loop->Resume(); !s.ok()) {
    return Status::Error("cannot resume " + options.out_dir + ": " + s.message());
  }
  return loop;
}

Status LearnerLoop::StartFresh() {
  for (const Status& s :
       {artifacts_.CreateFolder(), artifacts_.RemoveCheckpoints(), artifacts_.WriteConfig(cfg_)}) {
    if (!s.ok()) {
      return s;
    }
  }
  auto log = EpisodeLog::Open(artifacts_.Path(kMetricsFile), options_.window);
  if (!log.ok()) {
    return log.status();
  }
  log_ = std::move(log.value());
  keeper_ = BestPolicyKeeper(cfg_, artifacts_.Path(kValidationFile));
  keeper_.set_async(options_.async_validation);
  if (!keeper_.status().ok()) {
    return keeper_.status();
  }
  ScheduleNextCheckpoint();
  return Status::Ok();
}

Status LearnerLoop::Resume() {
  model::CheckpointProto checkpoint;
  auto used = artifacts_.ReadCheckpoint(options_.checkpoint_kind, &checkpoint);
  if (!used.ok()) {
    return used.status();
  }
  if (checkpoint.policy().task() != cfg_.task()) {
    return Status::Error(
        *used + " is a " + config::TaskName(static_cast<config::Task>(checkpoint.policy().task())) +
        " checkpoint, the saved configuration is for " + config::TaskName(cfg_.task()));
  }
  if (checkpoint.episodes() > budget_) {
    return Status::Error(*used + " has " + std::to_string(checkpoint.episodes()) +
                         " episodes, more than the budget of " + std::to_string(budget_));
  }
  if (Status s = ddpg_->LoadCheckpoint(checkpoint); !s.ok()) {
    return Status::Error(*used + ": " + s.message());
  }
  auto log =
      EpisodeLog::Resume(artifacts_.Path(kMetricsFile), checkpoint.episodes(), options_.window);
  if (!log.ok()) {
    return log.status();
  }
  if (log->wins() != checkpoint.wins()) {
    return Status::Error(artifacts_.Path(kMetricsFile) + " counts " + std::to_string(log->wins()) +
                         " wins in its first " + std::to_string(checkpoint.episodes()) +
                         " episodes, " + *used + " " + std::to_string(checkpoint.wins()));
  }
  auto keeper =
      BestPolicyKeeper::Resume(cfg_, artifacts_.Path(kValidationFile), checkpoint.keeper(),
                               checkpoint.episodes(), ddpg_->actor());
  if (!keeper.ok()) {
    return keeper.status();
  }
  log_ = std::move(log.value());
  keeper_ = std::move(keeper.value());
  keeper_.set_async(options_.async_validation);
  episodes_ = checkpoint.episodes();
  env_steps_ = checkpoint.env_steps();
  resumes_ = checkpoint.resumes() + 1;
  wall_before_ = checkpoint.wall_seconds();
  beta_ = checkpoint.beta();
  critic_loss_ = checkpoint.critic_loss();
  resumed_from_ = *used;
  restored_extra_ = checkpoint.extra();
  ScheduleNextCheckpoint();
  spdlog::info("resumed {} from {}: {} episodes, {} updates, resume {}", artifacts_.dir(),
               resumed_from_, episodes_, updates(), resumes_);
  return Status::Ok();
}

Status LearnerLoop::AddEpisode(uint32_t actor_index, int steps, Outcome outcome,
                               double total_reward) {
  if (done()) {
    return Status::Error("the episode budget of " + std::to_string(budget_) +
                         " is already reached");
  }
  env_steps_ += static_cast<uint64_t>(std::max(steps, 0));
  log_.Add({episodes_, actor_index, steps, outcome, total_reward}, env_steps_, updates(),
           critic_loss_, beta_, wall_seconds());
  ++episodes_;
  keeper_.MaybeValidate(episodes_, &ddpg_->actor(), updates(), wall_seconds());
  if (!log_.status().ok()) {
    return log_.status();
  }
  return keeper_.status();
}

Status LearnerLoop::Train(const TrainingBatch& batch, double beta, std::vector<float>* abs_td,
                          UpdateStats* stats) {
  UpdateStats local;
  if (Status s = ddpg_->Update(batch, abs_td, &local); !s.ok()) {
    return s;
  }
  critic_loss_ = local.critic_loss;
  beta_ = beta;
  if (stats) {
    *stats = local;
  }
  return Status::Ok();
}

double LearnerLoop::train_win_rate() const {
  return episodes_ ? static_cast<double>(log_.wins()) / static_cast<double>(episodes_) : 0.0;
}

double LearnerLoop::wall_seconds() const {
  return wall_before_ + std::chrono::duration<double>(Clock::now() - start_).count();
}

Progress LearnerLoop::progress() const {
  return {episodes_,      env_steps_,           updates(), recent_win_rate(), critic_loss_,
          wall_seconds(), validation_win_rate()};
}

void LearnerLoop::ScheduleNextCheckpoint() {
  if (checkpoint_episode_step_ > 0) {
    const uint64_t step = checkpoint_episode_step_;
    next_checkpoint_episode_ = (episodes_ / step + 1) * step;
  }
  last_checkpoint_ = Clock::now();
}

bool LearnerLoop::CheckpointDue() const {
  if (!artifacts_.enabled()) {
    return false;
  }
  if (checkpoint_episode_step_ > 0 && episodes_ >= next_checkpoint_episode_) {
    return true;
  }
  return checkpoint_period_ > Clock::duration::zero() &&
         Clock::now() - last_checkpoint_ >= checkpoint_period_;
}

model::CheckpointProto LearnerLoop::MakeCheckpoint(const google::protobuf::Message* extra) const {
  model::CheckpointProto c = ddpg_->ToCheckpoint();
  *c.mutable_policy() = MakePolicyProto(cfg_, ddpg_->actor(), updates(), "last");
  c.set_episodes(episodes_);
  c.set_env_steps(env_steps_);
  c.set_wins(log_.wins());
  *c.mutable_keeper() = keeper_.ToProto();
  c.set_resumes(resumes_);
  c.set_wall_seconds(wall_seconds());
  c.set_beta(beta_);
  c.set_critic_loss(critic_loss_);
  if (extra) {
    AIRDROP_CHECK(extra->SerializeToString(c.mutable_extra()));
    c.set_extra_type(extra->GetTypeName());
  }
  return c;
}

Status LearnerLoop::WriteCheckpoint(const google::protobuf::Message* extra) {
  if (!artifacts_.enabled()) {
    return Status::Ok();
  }
  // A validation in progress belongs to the state being saved.
  keeper_.Settle();
  // The CSVs first: the checkpoint must never count rows that are not on disk.
  for (const Status& s : {log_.Sync(), keeper_.Sync()}) {
    if (!s.ok()) {
      return s;
    }
  }
  if (Status s = artifacts_.WriteCheckpoint(options_.checkpoint_kind, MakeCheckpoint(extra));
      !s.ok()) {
    return s;
  }
  std::string source;
  const Mlp policy = keeper_.ChoosePolicy(ddpg_->actor(), &source);
  if (Status s = artifacts_.WritePolicy(MakePolicyProto(cfg_, policy, updates(), source));
      !s.ok()) {
    return s;
  }
  ScheduleNextCheckpoint();
  return Status::Ok();
}

StatusOr<ChosenPolicy> LearnerLoop::Finish(const google::protobuf::Message* extra) {
  if (Status s = WriteCheckpoint(extra); !s.ok()) {
    return s;
  }
  if (Status s = artifacts_.WriteConfig(cfg_); !s.ok()) {
    return s;
  }
  keeper_.Settle();
  ChosenPolicy chosen;
  chosen.policy = keeper_.ChoosePolicy(ddpg_->actor(), &chosen.source);
  return chosen;
}

void LearnerLoop::FillProcessSummary(model::ProcessSummary* summary) const {
  summary->set_wall_seconds(wall_seconds());
  summary->set_episodes(episodes_);
  summary->set_wins(log_.wins());
  summary->set_env_steps(env_steps_);
  summary->set_learner_updates(updates());
  summary->set_train_win_rate(train_win_rate());
  summary->set_resumes(resumes_);
}

RunSummary LearnerLoop::MakeRunSummary() const {
  RunSummary s;
  s.replay = cfg_.replay().prioritized() ? "per" : "uniform";
  s.actors = 1;
  s.episodes = episodes_;
  s.env_steps = env_steps_;
  s.learner_updates = updates();
  s.wall_seconds = wall_seconds();
  s.train_win_rate = train_win_rate();
  s.resumes = resumes_;
  return s;
}

}  // namespace airdrop
