#include "learner/learner_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "common/backoff.h"
#include "common/config.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
#include "common/incarnation.h"
#include "common/process_summary.h"
#include "common/shutdown.h"
#include "learner/learner_loop.h"

namespace airdrop {

namespace {
using Clock = std::chrono::steady_clock;
constexpr uint32_t kStopCommand = 1;
constexpr uint32_t kCheckpointCommand = 2;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);

void FillWeights(const Mlp& actor, uint64_t incarnation, uint64_t version, uint8_t task,
                 msg::ActorWeights* m) {
  m->learner_incarnation(incarnation);
  m->version(version);
  m->task(task);
  m->layer_sizes(actor.LayerSizes());
  m->activations(actor.Activations());
  m->params(actor.FlatParams());
}

Outcome EpisodeOutcome(const msg::EpisodeResult& e) {
  return e.win() ? Outcome::kWin : e.out_of_bounds() ? Outcome::kOutOfBounds : Outcome::kTimeout;
}

// Shape of a sample batch from the wire against what this learner asked for.
// A well-formed answer to a request for up to `max_minibatches` minibatches
// of `batch_size`: minibatches in [1, max], count = minibatches * batch_size.
Status CheckSampleBatch(const msg::SampleBatch& batch, int state_dim, uint32_t batch_size,
                        uint32_t max_minibatches) {
  const size_t n = batch.count();
  const size_t dim = static_cast<size_t>(state_dim);
  const bool ok = batch.state_dim() == static_cast<uint32_t>(state_dim) &&
                  batch.minibatches() >= 1 && batch.minibatches() <= max_minibatches &&
                  n == static_cast<size_t>(batch.minibatches()) * batch_size &&
                  batch.states().size() == n * dim && batch.next_states().size() == n * dim &&
                  batch.actions().size() == n && batch.rewards().size() == n &&
                  batch.terminals().size() == n && batch.weights().size() == n &&
                  batch.keys().size() == n;
  return ok ? Status::Ok() : Status::Error("malformed sample batch");
}
}  // namespace

int RunLearner(const config::RunConfig& run_cfg, const LearnerOptions& options) {
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const uint64_t incarnation = NewIncarnation();
  LearnerLoopOptions loop_options;
  loop_options.out_dir = options.out_dir;
  loop_options.resume = options.resume;
  loop_options.checkpoint_kind = "learner";
  loop_options.async_validation = true;  // off the update loop's critical path
  auto loop_or = LearnerLoop::Create(run_cfg, loop_options);
  if (!loop_or.ok()) {
    spdlog::error("learner: {}", loop_or.status().message());
    return 2;
  }
  LearnerLoop& loop = *loop_or.value();
  const config::RunConfig& cfg = loop.config();
  if (options.resume) {
    spdlog::info("learner: resumed from {} at episode {}/{}, update {} (resume {})",
                 loop.resumed_from(), loop.episodes(), loop.budget(), loop.updates(),
                 loop.resumes());
  }
  try {
    dds::Participant participant(
        options.domain, "learner",
        dds::MemberOptions(options.qos_file, options.run_id, "learner", "learner", incarnation,
                           options.secure, options.security_dir, options.network));
    dds::SampleRequestWriter requests(participant, dds::kSampleRequests);
    dds::SampleBatchReader batches(participant, dds::kSampleBatches);
    dds::PriorityUpdateWriter priorities(participant, dds::kPriorityUpdates);
    dds::WeightsWriter weights(participant, dds::kWeights);
    dds::EpisodeReader episodes(participant, dds::kEpisodes);
    dds::ControlWriter control(participant, dds::kControl);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::SummaryCollector summaries(participant);
    dds::PeerWatch peers(participant, "learner", incarnation, {"replay", "actor"},
                         PeerTrackerOptions{1.5, options.peer_timeout_s});
    // Sample batches only from the run's replay, episodes only from its actors.
    dds::SampleGate batches_gate(participant, std::string(dds::kSampleBatches.name), {"replay"});
    dds::SampleGate episodes_gate(participant, std::string(dds::kEpisodes.name), {"actor"});
    ParticipantKey sender;
    const ValueBounds bounds = ValueBoundsOf(EnvParams::FromConfig(cfg));
    const int max_steps = EnvParams::FromConfig(cfg).max_steps;
    // Per actor incarnation: the newest actor_episode seen.
    std::map<uint64_t, uint64_t> next_episode;
    uint64_t episodes_rejected = 0;
    spdlog::info("learner: run {} (DDS partition {}){}", options.run_id,
                 dds::RunPartition(options.run_id),
                 participant.secure() ? ", DDS Security on" : "");

    Ddpg& ddpg = loop.ddpg();
    const uint8_t task = static_cast<uint8_t>(cfg.task());
    const int state_dim = ddpg.options().state_dim;
    const uint32_t batch_size = static_cast<uint32_t>(cfg.replay().batch_size());

    model::ProcessSummary summary;
    summary.set_process("learner");
    summary.set_role("learner");
    summary.set_incarnation(incarnation);
    msg::ActorWeights weights_msg;
    // The current weights at once: actors take a new incarnation's weights
    // whatever their version, so a resumed learner's policy applies now.
    FillWeights(ddpg.actor(), incarnation, loop.updates(), task, &weights_msg);
    (void)weights.Write(weights_msg);

    msg::SampleRequest request;
    msg::SampleBatch batch;
    msg::PriorityUpdate update;
    msg::EpisodeResult episode;
    msg::ProcessStatus st;
    st.process("learner");
    st.role("learner");
    st.incarnation(incarnation);
    std::vector<float> abs_td, all_td;
    const uint32_t minibatches_per_request = static_cast<uint32_t>(
        std::clamp<int>(options.minibatches_per_request, 1,
                        static_cast<int>(msg::MAX_BATCH / std::max<uint32_t>(1, batch_size))));
    uint64_t last_weights_update = loop.updates();
    auto last_weights_time = Clock::now();
    const auto weights_min_interval = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(options.weights_min_interval_s));
    double update_seconds = 0;  // in DDPG updates: the learner's utilisation
    uint64_t next_request = 0, in_flight = 0, rejected_batches = 0;
    const uint64_t first_update = loop.updates();
    auto next_progress = Clock::now() + std::chrono::duration<double>(options.progress_period_s);
    auto next_status = Clock::now();
    auto last_batch = Clock::now();
    auto hold_requests_until = Clock::now();
    // Long enough for the rate limiter to wait for actors, short enough to
    // recover quickly from a lost request.
    const auto kRequestTimeout = std::chrono::seconds(5);
    uint64_t updates_at_last_progress = loop.updates(), steps_at_last_progress = loop.env_steps();
    double time_at_last_progress = 0;
    bool failed = false;

    auto progress_line = [&](bool final_line) {
      const double now = elapsed();
      const double dt = std::max(1e-9, now - time_at_last_progress);
      const uint64_t updates = loop.updates();
      const double val = loop.validation_win_rate();
      std::printf(
          "%s episodes %6llu/%llu  win(100) %5.1f%%  updates %7llu (%6.0f/s)  transitions/s %8.0f  "
          "loss %.3g  weights v%llu%s  %.1fs\n",
          final_line ? "[done]" : "[train]", static_cast<unsigned long long>(loop.episodes()),
          static_cast<unsigned long long>(loop.budget()), 100 * loop.recent_win_rate(),
          static_cast<unsigned long long>(updates), (updates - updates_at_last_progress) / dt,
          (loop.env_steps() - steps_at_last_progress) / dt, loop.critic_loss(),
          static_cast<unsigned long long>(weights_msg.version()),
          val >= 0 ? ("  val " + std::to_string(val * 100).substr(0, 5) + "%").c_str() : "",
          loop.wall_seconds());
      std::fflush(stdout);
      updates_at_last_progress = updates;
      steps_at_last_progress = loop.env_steps();
      time_at_last_progress = now;
    };
    auto publish_status = [&] {
      st.uptime_s(elapsed());
      st.steps(loop.updates());
      st.episodes(loop.episodes());
      st.wins(loop.wins());
      st.weight_version(weights_msg.version());
      st.queue_depth(static_cast<uint32_t>(in_flight));
      st.batches_rejected(rejected_batches);
      st.rate(elapsed() > 0 ? static_cast<double>(loop.updates() - first_update) / elapsed() : 0.0);
      (void)status.Write(st);
    };
    // Heartbeat and peers, from every loop including waits.
    auto service = [&] {
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + kStatusPeriod;
      }
      for (const PeerTracker::Event& e : peers.Poll()) {
        // A replay that came back or restarted lost the requests in flight.
        if (e.kind == PeerTracker::Event::Kind::kSelfPaused ||
            (e.role == "replay" && (e.kind == PeerTracker::Event::Kind::kBack ||
                                    e.kind == PeerTracker::Event::Kind::kRestarted))) {
          in_flight = 0;
          // A replay back from a pause drops, once its own lease timers
          // fire, what it received just before: ask again after a moment.
          hold_requests_until = Clock::now() + std::chrono::seconds(1);
          last_batch = hold_requests_until;
        }
      }
    };
    auto checkpoint = [&] {
      if (Status s = loop.WriteCheckpoint(); !s.ok()) {
        spdlog::error("learner: checkpoint failed: {}", s.message());
        failed = true;
        return;
      }
      msg::Control c;
      c.command(kCheckpointCommand);
      c.episodes_done(loop.episodes());
      c.reason("learner checkpoint");
      (void)control.Write(c);
    };

    // Wait for the replay service before asking it for anything; writer-side
    // matches matter (a reader may see a writer before the writer sees it).
    while (!peers.Alive("replay") || requests.MatchedSubscriptions() == 0 ||
           batches.MatchedPublications() == 0 || priorities.MatchedSubscriptions() == 0) {
      service();
      if (Shutdown::Requested()) return 130;
      if (peers.gave_up()) return 4;
      requests.WaitForMatch(1, std::chrono::milliseconds(20));
    }

    while (!loop.done() && !Shutdown::Requested() && !failed && !peers.gave_up() &&
           !peers.rejoin_needed()) {
      service();
      while (!loop.done() && episodes.TakeNext(episode, &sender)) {
        const RunClaims* claims = episodes_gate.Admit(sender);
        if (claims == nullptr) continue;  // not one of the run's actors
        if (episode.actor_id() != claims->process || episode.incarnation() != claims->incarnation ||
            episode.actor_id() != "actor-" + std::to_string(episode.actor_index())) {
          episodes_gate.Ignore(sender,
                               "episode names another actor or incarnation than its sender");
          continue;
        }
        // Bounds: what an episode of this task can be.
        const char* bad = nullptr;
        if (episode.steps() < 1 || episode.steps() > static_cast<uint32_t>(max_steps)) {
          bad = "steps outside [1, env.max_steps]";
        } else if (episode.win() && episode.out_of_bounds()) {
          bad = "both won and out of bounds";
        } else if (!std::isfinite(episode.total_reward()) ||
                   episode.total_reward() < episode.steps() * std::min(0.0, bounds.reward_lo) ||
                   episode.total_reward() > episode.steps() * std::max(0.0, bounds.reward_hi)) {
          bad = "total reward outside the bound of the reward configuration";
        }
        // Episodes of a vectorised actor finish out of order, so only a
        // number far beyond the newest seen is impossible.
        uint64_t& newest = next_episode[episode.incarnation()];
        if (bad == nullptr &&
            episode.actor_episode() >
                newest + 4096 + static_cast<uint64_t>(cfg.schedule().envs_per_actor())) {
          bad = "episode number far from the newest one";
        }
        if (bad != nullptr) {
          ++episodes_rejected;
          (*summary.mutable_rejected_by_reason())[std::string(dds::kEpisodes.name) + ": " + bad] +=
              1;
          spdlog::warn("learner: rejected episode {} of {}: {}", episode.actor_episode(),
                       episode.actor_id(), bad);
          continue;
        }
        newest = std::max(newest, episode.actor_episode());
        if (Status s = loop.AddEpisode(episode.actor_index(), static_cast<int>(episode.steps()),
                                       EpisodeOutcome(episode), episode.total_reward());
            !s.ok()) {
          spdlog::error("learner: {}", s.message());
          failed = true;
          break;
        }
      }
      if (loop.done() || failed) break;
      if (loop.CheckpointDue()) checkpoint();
      if (!peers.Alive("replay") || Clock::now() < hold_requests_until) {
        // Nothing to ask; episodes still in flight are counted above.
        episodes.Wait(std::chrono::milliseconds(20));
        continue;
      }
      while (in_flight < static_cast<uint64_t>(options.requests_in_flight)) {
        request.request_id(next_request);
        request.batch_size(batch_size);
        request.minibatches(minibatches_per_request);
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
      if (batches.Wait(std::chrono::milliseconds(5)) && batches.TakeNext(batch, &sender) &&
          batches_gate.Admit(sender) != nullptr) {
        last_batch = Clock::now();
        if (in_flight > 0) --in_flight;
        Status s = CheckSampleBatch(batch, state_dim, batch_size, minibatches_per_request);
        all_td.clear();
        UpdateStats stats;
        for (uint32_t m = 0; s.ok() && m < batch.minibatches(); ++m) {
          const size_t first = static_cast<size_t>(m) * batch_size;
          TrainingBatch tb{static_cast<int>(batch_size),
                           state_dim,
                           batch.states().data() + first * state_dim,
                           batch.actions().data() + first,
                           batch.rewards().data() + first,
                           batch.next_states().data() + first * state_dim,
                           batch.terminals().data() + first,
                           batch.weights().data() + first};
          const auto t0 = Clock::now();
          s = loop.Train(tb, batch.beta(), &abs_td, &stats);
          update_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
          if (s.ok()) all_td.insert(all_td.end(), abs_td.begin(), abs_td.end());
        }
        if (!s.ok()) {
          ++rejected_batches;
          spdlog::warn("learner: batch {} not used: {}", batch.request_id(), s.message());
          if (!ddpg.actor().AllFinite() || !ddpg.critic().AllFinite()) {
            spdlog::error("learner: networks diverged; stopping");
            failed = true;
            break;
          }
          // The minibatches trained before the bad one keep their updates;
          // their priorities are still sent.
          if (all_td.empty()) continue;
        }
        update.request_id(batch.request_id());
        update.keys().assign(batch.keys().begin(), batch.keys().begin() + all_td.size());
        update.abs_td_errors(all_td);
        Backoff backoff;
        while (!priorities.Write(update) && !Shutdown::Requested() && peers.Alive("replay")) {
          service();
          backoff.Wait();
        }
        // At most every weights_min_interval_s: each broadcast is a copy of
        // the actor network to every actor, and with many actors a copy per
        // sample batch cost more than the updates (Step 6).
        if (loop.updates() >= last_weights_update + static_cast<uint64_t>(options.weights_period) &&
            Clock::now() - last_weights_time >= weights_min_interval) {
          FillWeights(ddpg.actor(), incarnation, loop.updates(), task, &weights_msg);
          (void)weights.Write(weights_msg);  // KEEP_LAST 1: the newest wins
          last_weights_update = loop.updates();
          last_weights_time = Clock::now();
        }
      }
      if (Clock::now() >= next_progress) {
        progress_line(false);
        next_progress += std::chrono::duration<double>(options.progress_period_s);
      }
    }
    if (peers.rejoin_needed() && !loop.done()) {
      // Saved now, the next incarnation resumes exactly from here.
      if (Status s = loop.WriteCheckpoint(); !s.ok()) {
        spdlog::error("learner: {}", s.message());
        return 1;
      }
      return dds::kRejoinExitCode;
    }
    if (peers.gave_up()) {
      // Keep the checkpoint: a later --resume continues from here.
      if (Status s = loop.WriteCheckpoint(); !s.ok()) spdlog::error("learner: {}", s.message());
      spdlog::error("learner: {}", peers.give_up_message());
      return 4;
    }
    if (failed) return 1;
    const bool completed = loop.done();
    if (completed) {
      msg::Control stop;
      stop.command(kStopCommand);
      stop.episodes_done(loop.episodes());
      stop.reason("episode budget reached");
      (void)control.Write(stop);
    }
    FillWeights(ddpg.actor(), incarnation, loop.updates(), task, &weights_msg);
    (void)weights.Write(weights_msg);
    progress_line(true);

    auto chosen = loop.Finish();
    if (!chosen.ok()) {
      spdlog::error("learner: {}", chosen.status().message());
      return 1;
    }
    loop.FillProcessSummary(&summary);
    summary.set_batches_rejected(rejected_batches);
    summary.set_episodes_rejected(episodes_rejected);
    for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
             &batches_gate, &episodes_gate, &peers.gate(), &summaries.gate()}) {
      dds::AddIgnored(*gate, summary.mutable_ignored_by_reason());
    }
    summary.set_policy_source(chosen->source);
    summary.set_update_seconds(update_seconds);
    FillCpuTimes(&summary);
    if (Status s = loop.artifacts().WriteProcessSummary("learner.json", summary); !s.ok()) {
      spdlog::error("learner: {}", s.message());
      return 1;
    }
    // Give the stop and the last weights time to reach late readers.
    control.WaitForAcknowledgments(std::chrono::seconds(2));
    // The other processes' exit summaries, wherever they run, for report.json.
    if (completed && !options.out_dir.empty()) {
      const int n = summaries.Collect(options.out_dir, std::chrono::seconds(30));
      spdlog::info("learner: {} exit summaries collected into {}", n, options.out_dir);
    }
    // Interrupted (signal): the final checkpoint is written; not finished.
    return completed ? 0 : 130;
  } catch (const std::exception& e) {
    spdlog::error("learner: {}", e.what());
    return 1;
  }
}

}  // namespace airdrop
