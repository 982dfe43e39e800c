#include "learner/local_trainer.h"

#include <chrono>
#include <filesystem>

#include "common/config.h"
#include "replay/beta_schedule.h"
#include "replay/table_config.h"

namespace airdrop {

model::PolicyProto MakePolicyProto(const config::RunConfig& cfg, const Mlp& actor,
                                   uint64_t version, const std::string& note) {
  model::PolicyProto p;
  p.set_task(cfg.task());
  p.set_version(version);
  *p.mutable_actor() = actor.ToProto();
  p.set_config_text(config::ToText(cfg));
  p.set_note(note);
  return p;
}

LocalTrainer::LocalTrainer(const config::RunConfig& cfg, std::string out_dir)
    : cfg_(cfg), out_dir_(std::move(out_dir)) {}

StatusOr<std::unique_ptr<LocalTrainer>> LocalTrainer::Create(const config::RunConfig& cfg,
                                                             const std::string& out_dir) {
  std::unique_ptr<LocalTrainer> t(new LocalTrainer(cfg, out_dir));
  const DdpgOptions options = DdpgOptions::FromConfig(cfg);
  t->ddpg_ = std::make_unique<Ddpg>(options);
  auto table = replay::MakeReplayTable(cfg, options.state_dim);
  if (!table.ok()) return table.status();
  t->table_ = std::move(table.value());
  const auto& n = cfg.noise();
  t->worker_ = std::make_unique<RolloutWorker>(
      EnvParams::FromConfig(cfg), cfg.schedule().envs_per_actor(),
      OuOptions{n.kappa(), n.mu(), n.sigma(), n.dt()}, cfg.seed(), /*actor_index=*/0,
      t->ddpg_->actor());
  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return Status::Error("cannot create output folder " + out_dir + ": " + ec.message());
  }
  return t;
}

StatusOr<RunSummary> LocalTrainer::Run(const std::function<void(const Progress&)>& on_progress,
                                       const std::atomic<bool>* stop) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto path = [&](const char* name) { return out_dir_.empty() ? std::string() : out_dir_ + "/" + name; };
  auto log_or = EpisodeLog::Open(path("metrics.csv"));
  if (!log_or.ok()) return log_or.status();
  EpisodeLog log = std::move(log_or.value());
  BestPolicyKeeper keeper(cfg_, path("validation.csv"));

  const auto& rc = cfg_.replay();
  const uint64_t budget = static_cast<uint64_t>(cfg_.schedule().episodes());
  const uint64_t learn_every = static_cast<uint64_t>(rc.learn_every());
  const size_t batch_size = static_cast<size_t>(rc.batch_size());
  const size_t min_size = static_cast<size_t>(rc.min_size());
  const uint64_t log_every = static_cast<uint64_t>(cfg_.schedule().log_every_episodes());
  Rng sample_rng(cfg_.seed(), 0x5A3B1E);

  TransitionBuffer buffer;
  std::vector<EpisodeRecord> finished;
  replay::SampledBatch batch;
  std::vector<float> abs_td;
  uint64_t steps_since_update = 0;
  double critic_loss = 0.0;
  Progress progress;
  uint64_t episodes = 0;

  while (episodes < budget && !(stop && stop->load())) {
    buffer.clear();
    finished.clear();
    worker_->Step(&buffer, &finished);
    replay::TransitionBatchView view{buffer.size(), static_cast<size_t>(buffer.state_dim), 1,
                                     buffer.states.data(), buffer.actions.data(),
                                     buffer.rewards.data(), buffer.next_states.data(),
                                     buffer.terminals.data()};
    if (Status s = table_->Insert(view, nullptr); !s.ok()) {
      return Status::Error("replay insert: " + s.message());
    }
    steps_since_update += buffer.size();
    // Algorithm 1, line 8: one update per K environment steps.
    while (steps_since_update >= learn_every && table_->size() >= std::max(min_size, batch_size)) {
      steps_since_update -= learn_every;
      const double beta = replay::BetaAt(rc.beta0(), rc.beta_increment(), static_cast<uint64_t>(ddpg_->updates()));
      if (Status s = table_->Sample(batch_size, beta, sample_rng, &batch); !s.ok()) {
        return Status::Error("replay sample: " + s.message());
      }
      TrainingBatch tb{static_cast<int>(batch.size), static_cast<int>(batch.state_dim),
                       batch.states.data(), batch.actions.data(), batch.rewards.data(),
                       batch.next_states.data(), batch.terminals.data(),
                       batch.importance_weights.data()};
      UpdateStats stats;
      if (Status s = ddpg_->Update(tb, &abs_td, &stats); !s.ok()) {
        return Status::Error("DDPG update " + std::to_string(ddpg_->updates()) + ": " + s.message());
      }
      critic_loss = stats.critic_loss;
      if (Status s = table_->UpdatePriorities(batch.keys, abs_td); !s.ok()) {
        return Status::Error("priority update: " + s.message());
      }
      worker_->policy().CopyParamsFrom(ddpg_->actor());
    }
    if (steps_since_update >= learn_every) steps_since_update = learn_every;  // still warming up
    for (const EpisodeRecord& e : finished) {
      if (episodes >= budget) break;
      const double beta = replay::BetaAt(rc.beta0(), rc.beta_increment(), static_cast<uint64_t>(ddpg_->updates()));
      log.Add({episodes, 0, e.steps, e.outcome, e.total_reward}, worker_->env_steps(),
              static_cast<uint64_t>(ddpg_->updates()), critic_loss, beta, elapsed());
      ++episodes;
      keeper.MaybeValidate(episodes, &ddpg_->actor(), static_cast<uint64_t>(ddpg_->updates()), elapsed());
      if (on_progress && (episodes % log_every == 0 || episodes == budget)) {
        progress = {episodes, worker_->env_steps(), static_cast<uint64_t>(ddpg_->updates()),
                    log.recent_win_rate(), critic_loss, elapsed(), keeper.last_win_rate()};
        on_progress(progress);
      }
    }
  }
  log.Flush();

  // The chosen policy: the best on validation if kept, else the last.
  std::string source;
  Mlp policy = keeper.ChoosePolicy(ddpg_->actor(), &source);
  const double train_seconds = elapsed();
  EvalOptions eval_options;
  eval_options.episodes = cfg_.eval().episodes();
  eval_options.seed = cfg_.eval().seed();
  RunSummary summary;
  summary.replay = rc.prioritized() ? "per" : "uniform";
  summary.actors = 1;
  summary.episodes = episodes;
  summary.env_steps = worker_->env_steps();
  summary.learner_updates = static_cast<uint64_t>(ddpg_->updates());
  summary.wall_seconds = train_seconds;
  summary.train_win_rate = log.episodes() ? static_cast<double>(log.wins()) / static_cast<double>(log.episodes()) : 0.0;
  summary.eval = Evaluate(EnvParams::FromConfig(cfg_), eval_options, MlpPolicy(&policy));
  summary.policy_source = source;
  summary.transitions = {table_->inserts(), table_->inserts(), 0};

  if (!out_dir_.empty()) {
    model::CheckpointProto checkpoint = ddpg_->ToCheckpoint();
    checkpoint.set_episodes(episodes);
    checkpoint.set_env_steps(worker_->env_steps());
    *checkpoint.mutable_policy() = MakePolicyProto(cfg_, ddpg_->actor(), static_cast<uint64_t>(ddpg_->updates()), "last");
    for (const Status& s :
         {WriteBinaryProto(path("checkpoint.pb"), checkpoint),
          WriteBinaryProto(path("policy.pb"), MakePolicyProto(cfg_, policy, static_cast<uint64_t>(ddpg_->updates()), source)),
          WriteTextFile(path("config.txt"), config::ToText(cfg_)),
          WriteTextFile(path("report.json"), ReportJson(cfg_, summary))}) {
      if (!s.ok()) return s;
    }
  }
  return summary;
}

}  // namespace airdrop
