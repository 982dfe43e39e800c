#include "learner/local_trainer.h"

#include <algorithm>

#include "common/config/config.h"
#include "common/proto/replay_state.pb.h"
#include "replay/beta_schedule.h"
#include "replay/table_checkpoint.h"
#include "replay/table_config.h"

namespace airdrop {

namespace {
constexpr uint64_t kSampleStream = 0x5A3B1E;
}  // namespace

StatusOr<std::unique_ptr<LocalTrainer>> LocalTrainer::Create(const config::RunConfig& cfg,
                                                             const std::string& out_dir,
                                                             bool resume) {
  std::unique_ptr<LocalTrainer> t(new LocalTrainer());
  LearnerLoopOptions options;
  options.out_dir = out_dir;
  options.resume = resume;
  options.checkpoint_kind = "trainer";
  auto loop = LearnerLoop::Create(cfg, options);
  if (!loop.ok()) {
    return loop.status();
  }
  t->loop_ = std::move(loop.value());
  const config::RunConfig& run = t->loop_->config();
  auto table = replay::MakeReplayTable(run, t->loop_->ddpg().options().state_dim);
  if (!table.ok()) {
    return table.status();
  }
  t->table_ = std::move(table.value());
  t->sample_rng_ = Rng(run.seed(), kSampleStream);
  if (!t->loop_->restored_extra().empty()) {
    if (Status s = t->RestoreTrainerState(t->loop_->restored_extra()); !s.ok()) {
      return Status::Error("cannot resume " + out_dir + ": " + t->loop_->resumed_from() + ": " +
                           s.message());
    }
  }
  t->worker_ = std::make_unique<RolloutWorker>(
      EnvParams::FromConfig(run), run.schedule().envs_per_actor(), NoiseOptionsFromConfig(run),
      run.seed(), /*actor_index=*/t->loop_->resumes(), t->loop_->ddpg().actor());
  return t;
}

model::TrainerStateProto LocalTrainer::TrainerState() const {
  model::TrainerStateProto state;
  model::ReplayTableState table;
  replay::ToProto(table_->Snapshot(), &table);
  AIRDROP_CHECK(table.SerializeToString(state.mutable_replay_table()));
  *state.mutable_sample_rng() = RngToProto(sample_rng_);
  state.set_steps_since_update(steps_since_update_);
  return state;
}

Status LocalTrainer::RestoreTrainerState(const std::string& bytes) {
  model::TrainerStateProto state;
  if (!state.ParseFromString(bytes)) {
    return Status::Error("its trainer state does not parse");
  }
  if (state.has_replay_table()) {
    model::ReplayTableState table;
    if (!table.ParseFromString(state.replay_table())) {
      return Status::Error("its replay table does not parse");
    }
    auto snapshot = replay::FromProto(table);
    if (!snapshot.ok()) {
      return Status::Error("replay table: " + snapshot.status().message());
    }
    if (Status s = table_->Restore(*snapshot); !s.ok()) {
      return Status::Error("replay table: " + s.message());
    }
  }
  if (state.has_sample_rng()) {
    if (Status s = RngFromProto(state.sample_rng(), &sample_rng_); !s.ok()) {
      return Status::Error("sample " + s.message());
    }
  }
  steps_since_update_ = state.steps_since_update();
  return Status::Ok();
}

StatusOr<RunSummary> LocalTrainer::Run(const std::function<void(const Progress&)>& on_progress,
                                       const std::atomic<bool>* stop) {
  const config::RunConfig& cfg = loop_->config();
  const auto& rc = cfg.replay();
  const uint64_t learn_every = static_cast<uint64_t>(rc.learn_every());
  const size_t batch_size = static_cast<size_t>(rc.batch_size());
  const size_t min_size = static_cast<size_t>(rc.min_size());
  const uint64_t log_every = static_cast<uint64_t>(cfg.schedule().log_every_episodes());

  TransitionBuffer buffer;
  std::vector<EpisodeRecord> finished;
  replay::SampledBatch batch;
  std::vector<float> abs_td;

  while (!loop_->done() && !(stop && stop->load())) {
    buffer.clear();
    finished.clear();
    worker_->Step(&buffer, &finished);
    replay::TransitionBatchView view{buffer.size(),
                                     static_cast<size_t>(buffer.state_dim),
                                     1,
                                     buffer.states.data(),
                                     buffer.actions.data(),
                                     buffer.rewards.data(),
                                     buffer.next_states.data(),
                                     buffer.terminals.data()};
    if (Status s = table_->Insert(view, nullptr); !s.ok()) {
      return Status::Error("replay insert: " + s.message());
    }
    steps_since_update_ += buffer.size();
    // Algorithm 1, line 8: one update per K environment steps.
    while (steps_since_update_ >= learn_every && table_->size() >= std::max(min_size, batch_size)) {
      steps_since_update_ -= learn_every;
      const double beta = replay::BetaAt(rc.beta0(), rc.beta_increment(), loop_->updates());
      if (Status s = table_->Sample(batch_size, beta, sample_rng_, &batch); !s.ok()) {
        return Status::Error("replay sample: " + s.message());
      }
      TrainingBatch tb{static_cast<int>(batch.size), static_cast<int>(batch.state_dim),
                       batch.states.data(),          batch.actions.data(),
                       batch.rewards.data(),         batch.next_states.data(),
                       batch.terminals.data(),       batch.importance_weights.data()};
      if (Status s = loop_->Train(tb, beta, &abs_td, nullptr); !s.ok()) {
        return Status::Error("DDPG update " + std::to_string(loop_->updates()) + ": " +
                             s.message());
      }
      if (Status s = table_->UpdatePriorities(batch.keys, abs_td); !s.ok()) {
        return Status::Error("priority update: " + s.message());
      }
      worker_->policy().CopyParamsFrom(loop_->ddpg().actor());
    }
    if (steps_since_update_ >= learn_every) {
      steps_since_update_ = learn_every;  // still warming up
    }
    for (const EpisodeRecord& e : finished) {
      if (loop_->done()) {
        break;
      }
      if (Status s = loop_->AddEpisode(0, e.steps, e.outcome, e.total_reward); !s.ok()) {
        return s;
      }
      const uint64_t episodes = loop_->episodes();
      if (on_progress && (episodes % log_every == 0 || loop_->done())) {
        on_progress(loop_->progress());
      }
    }
    if (loop_->CheckpointDue() && !loop_->done()) {
      const model::TrainerStateProto state = TrainerState();
      if (Status s = loop_->WriteCheckpoint(&state); !s.ok()) {
        return s;
      }
    }
  }

  // The chosen policy: the best on validation if kept, else the last.
  const model::TrainerStateProto state = TrainerState();
  auto chosen = loop_->Finish(&state);
  if (!chosen.ok()) {
    return chosen.status();
  }
  RunSummary summary = loop_->MakeRunSummary();
  EvalOptions eval_options;
  eval_options.episodes = cfg.eval().episodes();
  eval_options.seed = cfg.eval().seed();
  summary.eval = Evaluate(EnvParams::ForEvaluation(cfg), eval_options, MlpPolicy(&chosen->policy));
  summary.policy_source = chosen->source;
  summary.transitions = {table_->inserts(), table_->inserts(), 0};
  if (Status s = loop_->artifacts().WriteReport(cfg, summary); !s.ok()) {
    return s;
  }
  return summary;
}

}  // namespace airdrop
