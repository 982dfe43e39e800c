#include "learner/learner_app.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <deque>

#include "common/config.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/process_summary.h"
#include "common/shutdown.h"
#include "learner/ddpg.h"
#include "learner/local_trainer.h"
#include "learner/training_log.h"

namespace airdrop {

namespace {
using Clock = std::chrono::steady_clock;

void FillWeights(const Mlp& actor, uint64_t version, uint8_t task, msg::ActorWeights* m) {
  m->version(version);
  m->task(task);
  m->layer_sizes(actor.LayerSizes());
  m->activations(actor.Activations());
  m->params(actor.FlatParams());
}
}  // namespace

int RunLearner(const config::RunConfig& cfg, const LearnerOptions& options) {
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const auto path = [&](const char* name) { return options.out_dir + "/" + name; };
  try {
    dds::Participant participant(options.domain, "learner", options.qos_file);
    dds::SampleRequestWriter requests(participant, dds::kSampleRequests);
    dds::SampleBatchReader batches(participant, dds::kSampleBatches);
    dds::PriorityUpdateWriter priorities(participant, dds::kPriorityUpdates);
    dds::WeightsWriter weights(participant, dds::kWeights);
    dds::EpisodeReader episodes(participant, dds::kEpisodes);
    dds::ControlWriter control(participant, dds::kControl);
    dds::StatusWriter status(participant, dds::kStatus);

    Ddpg ddpg(DdpgOptions::FromConfig(cfg));
    const uint8_t task = static_cast<uint8_t>(cfg.task());
    const int state_dim = ddpg.options().state_dim;
    const uint64_t budget = static_cast<uint64_t>(cfg.schedule().episodes());
    const uint32_t batch_size = static_cast<uint32_t>(cfg.replay().batch_size());
    auto log_or = EpisodeLog::Open(path("metrics.csv"));
    if (!log_or.ok()) {
      spdlog::error("learner: {}", log_or.status().message());
      return 1;
    }
    EpisodeLog log = std::move(log_or.value());
    BestPolicyKeeper keeper(cfg, path("validation.csv"));

    model::ProcessSummary summary;
    summary.set_process("learner");
    summary.set_role("learner");
    msg::ActorWeights weights_msg;
    FillWeights(ddpg.actor(), 0, task, &weights_msg);
    (void)weights.Write(weights_msg);  // version 0 (actors start with it anyway)

    // Wait for the replay service before asking it for anything; writer-side
    // matches matter (a reader may see a writer before the writer sees it).
    // A monitor also matches as a reader, so wait for the replay's status too.
    dds::StatusReader peers(participant, dds::kStatus.name, dds::kPeersProfile);
    msg::ProcessStatus peer;
    bool seen_replay = false;
    while (!seen_replay || requests.MatchedSubscriptions() == 0 || batches.MatchedPublications() == 0 ||
           priorities.MatchedSubscriptions() == 0) {
      while (peers.TakeNext(peer)) seen_replay = seen_replay || peer.role() == "replay";
      if (Shutdown::Requested()) return 130;
      requests.WaitForMatch(1, std::chrono::milliseconds(100));
    }

    msg::SampleRequest request;
    msg::SampleBatch batch;
    msg::PriorityUpdate update;
    msg::EpisodeResult episode;
    msg::ProcessStatus st;
    st.process("learner");
    st.role("learner");
    std::vector<float> abs_td;
    uint64_t next_request = 0, in_flight = 0, episodes_done = 0, env_steps = 0, rejected_batches = 0;
    double critic_loss = 0, beta = cfg.replay().beta0();
    auto next_progress = Clock::now() + std::chrono::duration<double>(options.progress_period_s);
    auto next_status = Clock::now();
    auto last_batch = Clock::now();
    // Long enough for the rate limiter to wait for actors, short enough to
    // recover quickly from a lost request.
    const auto kRequestTimeout = std::chrono::seconds(5);
    uint64_t updates_at_last_progress = 0, steps_at_last_progress = 0;
    double time_at_last_progress = 0;

    auto progress_line = [&](bool final_line) {
      const double now = elapsed();
      const double dt = std::max(1e-9, now - time_at_last_progress);
      const uint64_t updates = static_cast<uint64_t>(ddpg.updates());
      std::printf("%s episodes %6llu/%llu  win(100) %5.1f%%  updates %7llu (%6.0f/s)  transitions/s %8.0f  "
                  "loss %.3g  weights v%llu%s  %.1fs\n",
                  final_line ? "[done]" : "[train]", static_cast<unsigned long long>(episodes_done),
                  static_cast<unsigned long long>(budget), 100 * log.recent_win_rate(),
                  static_cast<unsigned long long>(updates), (updates - updates_at_last_progress) / dt,
                  (env_steps - steps_at_last_progress) / dt, critic_loss,
                  static_cast<unsigned long long>(weights_msg.version()),
                  keeper.last_win_rate() >= 0
                      ? ("  val " + std::to_string(keeper.last_win_rate() * 100).substr(0, 5) + "%").c_str()
                      : "",
                  now);
      std::fflush(stdout);
      updates_at_last_progress = updates;
      steps_at_last_progress = env_steps;
      time_at_last_progress = now;
    };

    while (episodes_done < budget && !Shutdown::Requested()) {
      while (episodes_done < budget && episodes.TakeNext(episode)) {
        env_steps += episode.steps();
        const Outcome outcome = episode.win() ? Outcome::kWin
                                : episode.out_of_bounds() ? Outcome::kOutOfBounds
                                                          : Outcome::kTimeout;
        log.Add({episodes_done, episode.actor_index(), static_cast<int>(episode.steps()), outcome,
                 episode.total_reward()},
                env_steps, static_cast<uint64_t>(ddpg.updates()), critic_loss, beta, elapsed());
        ++episodes_done;
        keeper.MaybeValidate(episodes_done, &ddpg.actor(), static_cast<uint64_t>(ddpg.updates()), elapsed());
      }
      if (episodes_done >= budget) break;
      while (in_flight < static_cast<uint64_t>(options.requests_in_flight)) {
        request.request_id(next_request);
        request.batch_size(batch_size);
        if (!requests.Write(request)) break;
        ++next_request;
        ++in_flight;
      }
      if (in_flight > 0 && Clock::now() - last_batch > kRequestTimeout) {
        // Nothing answered for a long time: the requests may have been lost
        // (e.g. a replay restarted). Ask again; late answers are still used.
        spdlog::warn("learner: no sample batch for {}s; re-sending requests",
                     std::chrono::duration<double>(kRequestTimeout).count());
        in_flight = 0;
        last_batch = Clock::now();
      }
      if (batches.Wait(std::chrono::milliseconds(5)) && batches.TakeNext(batch)) {
        last_batch = Clock::now();
        if (in_flight > 0) --in_flight;
        const size_t n = batch.count();
        const bool shape_ok = batch.state_dim() == static_cast<uint32_t>(state_dim) && n >= 1 &&
                              n <= batch_size && batch.states().size() == n * state_dim &&
                              batch.next_states().size() == n * state_dim && batch.actions().size() == n &&
                              batch.rewards().size() == n && batch.terminals().size() == n &&
                              batch.weights().size() == n && batch.keys().size() == n;
        Status s = shape_ok ? Status::Ok() : Status::Error("malformed sample batch");
        UpdateStats stats;
        if (s.ok()) {
          TrainingBatch tb{static_cast<int>(n), state_dim, batch.states().data(), batch.actions().data(),
                           batch.rewards().data(), batch.next_states().data(), batch.terminals().data(),
                           batch.weights().data()};
          s = ddpg.Update(tb, &abs_td, &stats);
        }
        if (!s.ok()) {
          ++rejected_batches;
          spdlog::warn("learner: batch {} not used: {}", batch.request_id(), s.message());
          if (!ddpg.actor().AllFinite() || !ddpg.critic().AllFinite()) {
            spdlog::error("learner: networks diverged; stopping");
            break;
          }
        } else {
          critic_loss = stats.critic_loss;
          beta = batch.beta();
          update.request_id(batch.request_id());
          update.keys(batch.keys());
          update.abs_td_errors(abs_td);
          while (!priorities.Write(update) && !Shutdown::Requested()) {
          }
          if (ddpg.updates() % options.weights_period == 0) {
            FillWeights(ddpg.actor(), static_cast<uint64_t>(ddpg.updates()), task, &weights_msg);
            (void)weights.Write(weights_msg);  // KEEP_LAST 1: the newest wins
          }
        }
      }
      if (Clock::now() >= next_progress) {
        progress_line(false);
        next_progress += std::chrono::duration<double>(options.progress_period_s);
      }
      if (Clock::now() >= next_status) {
        st.uptime_s(elapsed());
        st.steps(static_cast<uint64_t>(ddpg.updates()));
        st.episodes(episodes_done);
        st.wins(log.wins());
        st.weight_version(weights_msg.version());
        st.queue_depth(static_cast<uint32_t>(in_flight));
        st.batches_rejected(rejected_batches);
        st.rate(elapsed() > 0 ? ddpg.updates() / elapsed() : 0.0);
        (void)status.Write(st);
        next_status = Clock::now() + std::chrono::seconds(1);
      }
    }
    const bool completed = episodes_done >= budget;
    msg::Control stop;
    stop.command(1);
    stop.episodes_done(episodes_done);
    stop.reason(completed ? "episode budget reached" : "learner interrupted");
    (void)control.Write(stop);
    FillWeights(ddpg.actor(), static_cast<uint64_t>(ddpg.updates()), task, &weights_msg);
    (void)weights.Write(weights_msg);
    progress_line(true);
    log.Flush();

    std::string source;
    const Mlp policy = keeper.ChoosePolicy(ddpg.actor(), &source);
    model::CheckpointProto checkpoint = ddpg.ToCheckpoint();
    checkpoint.set_episodes(episodes_done);
    checkpoint.set_env_steps(env_steps);
    *checkpoint.mutable_policy() = MakePolicyProto(cfg, ddpg.actor(), static_cast<uint64_t>(ddpg.updates()), "last");
    summary.set_wall_seconds(elapsed());
    summary.set_episodes(episodes_done);
    summary.set_wins(log.wins());
    summary.set_env_steps(env_steps);
    summary.set_learner_updates(static_cast<uint64_t>(ddpg.updates()));
    summary.set_batches_rejected(rejected_batches);
    summary.set_train_win_rate(log.episodes() ? static_cast<double>(log.wins()) / log.episodes() : 0.0);
    summary.set_policy_source(source);
    for (const Status& s :
         {WriteBinaryProto(path("checkpoint.pb"), checkpoint),
          WriteBinaryProto(path("policy.pb"), MakePolicyProto(cfg, policy, static_cast<uint64_t>(ddpg.updates()), source)),
          WriteTextFile(path("config.txt"), config::ToText(cfg)), WriteSummaryJson(path("learner.json"), summary)}) {
      if (!s.ok()) {
        spdlog::error("learner: {}", s.message());
        return 1;
      }
    }
    // Give the stop and the last weights time to reach late readers.
    control.WaitForAcknowledgments(std::chrono::seconds(2));
    return completed ? 0 : 130;
  } catch (const std::exception& e) {
    spdlog::error("learner: {}", e.what());
    return 1;
  }
}

}  // namespace airdrop
