#include "actor/actor_app.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "actor/rollout.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/process_summary.h"
#include "common/shutdown.h"
#include "learner/ddpg.h"

namespace airdrop {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::seconds(1);

// Writes until accepted; false only if shutdown came first.
template <typename WriterT, typename Msg>
bool WriteReliably(WriterT& writer, const Msg& msg, bool* stop_requested) {
  while (!writer.Write(msg)) {
    if (Shutdown::Requested() || *stop_requested) return false;
  }
  return true;
}

}  // namespace

int RunActor(const config::RunConfig& cfg, const ActorOptions& options) {
  const std::string name = "actor-" + std::to_string(options.index);
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  try {
    dds::Participant participant(options.domain, name, options.qos_file);
    dds::TransitionWriter transitions(participant, dds::kTransitions);
    dds::EpisodeWriter episodes(participant, dds::kEpisodes);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::WeightsReader weights(participant, dds::kWeights);
    dds::ControlReader control(participant, dds::kControl);

    const EnvParams params = EnvParams::FromConfig(cfg);
    // The initial policy equals the learner's initial actor (same init seed),
    // so weight version 0 needs no message.
    Ddpg initial(DdpgOptions::FromConfig(cfg));
    Mlp policy = initial.actor();
    const auto& n = cfg.noise();
    RolloutWorker worker(params, cfg.schedule().envs_per_actor(),
                         OuOptions{n.kappa(), n.mu(), n.sigma() * options.noise_scale, n.dt()},
                         cfg.seed(), static_cast<uint64_t>(options.index), std::move(policy));
    const size_t publish_batch = static_cast<size_t>(
        options.publish_batch > 0 ? options.publish_batch : cfg.replay().batch_size());

    model::ProcessSummary summary;
    summary.set_process(name);
    summary.set_role("actor");

    // Publishing before the replay and the learner listen would lose data.
    // A monitor (airdrop-spy) also matches as a reader, so matching alone
    // does not prove they are there: wait for their status messages too.
    dds::StatusReader peers(participant, dds::kStatus.name, dds::kPeersProfile);
    msg::ProcessStatus peer;
    bool seen_replay = false, seen_learner = false;
    const auto match_deadline = Clock::now() + std::chrono::duration<double>(options.match_timeout_s);
    while (!(seen_replay && seen_learner && transitions.MatchedSubscriptions() > 0 &&
             episodes.MatchedSubscriptions() > 0)) {
      while (peers.TakeNext(peer)) {
        seen_replay = seen_replay || peer.role() == "replay";
        seen_learner = seen_learner || peer.role() == "learner";
      }
      if (Shutdown::Requested()) return 130;
      if (Clock::now() > match_deadline) {
        spdlog::error("{}: no replay service / learner matched within {}s on domain {}", name,
                      options.match_timeout_s, options.domain);
        return 3;
      }
      transitions.WaitForMatch(1, std::chrono::milliseconds(100));
    }
    spdlog::info("{}: matched replay and learner on domain {}", name, options.domain);

    msg::TransitionBatch batch_msg;
    batch_msg.actor_id(name);
    batch_msg.actor_index(static_cast<uint32_t>(options.index));
    batch_msg.task(static_cast<uint8_t>(cfg.task()));
    msg::EpisodeResult episode_msg;
    episode_msg.actor_id(name);
    episode_msg.actor_index(static_cast<uint32_t>(options.index));
    msg::ActorWeights weights_msg;
    msg::Control control_msg;
    msg::ProcessStatus status_msg;
    status_msg.process(name);
    status_msg.role("actor");
    status_msg.index(static_cast<uint32_t>(options.index));

    TransitionBuffer buffer;
    std::vector<EpisodeRecord> finished;
    uint64_t sequence = 0, weight_version = 0, episodes_done = 0, wins = 0, sent = 0;
    bool stop = false;
    std::string note;
    auto next_status = Clock::now();

    auto publish_status = [&] {
      status_msg.uptime_s(elapsed());
      status_msg.steps(worker.env_steps());
      status_msg.episodes(episodes_done);
      status_msg.wins(wins);
      status_msg.transitions_sent(sent);
      status_msg.transitions_dropped(summary.transitions_dropped());
      status_msg.weight_version(weight_version);
      status_msg.queue_depth(static_cast<uint32_t>(buffer.size()));
      status_msg.rate(elapsed() > 0 ? static_cast<double>(worker.env_steps()) / elapsed() : 0.0);
      status_msg.note(note);
      (void)status.Write(status_msg);  // best effort by design
    };

    while (!stop && !Shutdown::Requested()) {
      while (control.TakeNext(control_msg)) {
        if (control_msg.command() == 1) stop = true;
      }
      if (stop) break;
      // Newest weights only; a mismatched message is rejected, weights kept.
      bool got = false;
      while (weights.TakeNext(weights_msg)) got = true;
      if (got && weights_msg.version() > weight_version) {
        // Task first: weights of the other task must not touch the policy.
        Status s = weights_msg.task() == static_cast<uint8_t>(cfg.task())
                       ? worker.policy().SetFlatParams(weights_msg.layer_sizes(), weights_msg.activations(),
                                                       weights_msg.params().data(), weights_msg.params().size())
                       : Status::Error("task " + std::to_string(weights_msg.task()) + " is not this actor's");
        if (s.ok()) {
          if (summary.weight_updates_applied() == 0) summary.set_weight_version_first(weights_msg.version());
          weight_version = weights_msg.version();
          summary.set_weight_version_last(weight_version);
          summary.set_weight_updates_applied(summary.weight_updates_applied() + 1);
        } else {
          summary.set_weights_rejected(summary.weights_rejected() + 1);
          note = "rejected weights v" + std::to_string(weights_msg.version()) + ": " + s.message();
          spdlog::warn("{}: {}", name, note);
        }
      }

      finished.clear();
      worker.Step(&buffer, &finished);
      for (const EpisodeRecord& e : finished) {
        episode_msg.actor_episode(e.actor_episode);
        episode_msg.steps(static_cast<uint32_t>(e.steps));
        episode_msg.win(e.outcome == Outcome::kWin);
        episode_msg.out_of_bounds(e.outcome == Outcome::kOutOfBounds);
        episode_msg.total_reward(static_cast<float>(e.total_reward));
        episode_msg.weight_version(weight_version);
        ++episodes_done;
        wins += e.outcome == Outcome::kWin ? 1 : 0;
        if (!WriteReliably(episodes, episode_msg, &stop)) break;
      }
      if (buffer.size() >= publish_batch) {
        batch_msg.sequence_number(sequence);
        batch_msg.state_dim(static_cast<uint32_t>(buffer.state_dim));
        batch_msg.count(static_cast<uint32_t>(buffer.size()));
        batch_msg.weight_version(weight_version);
        batch_msg.states(buffer.states);
        batch_msg.actions(buffer.actions);
        batch_msg.rewards(buffer.rewards);
        batch_msg.next_states(buffer.next_states);
        batch_msg.terminals(buffer.terminals);
        // Refused writes are back-pressure from the replay's rate limiter.
        bool accepted = transitions.Write(batch_msg);
        while (!accepted && !Shutdown::Requested()) {
          while (control.TakeNext(control_msg)) {
            if (control_msg.command() == 1) stop = true;
          }
          if (stop) break;
          accepted = transitions.Write(batch_msg);
        }
        if (accepted) {
          sent += buffer.size();
          ++sequence;
        } else {
          summary.set_transitions_unsent(summary.transitions_unsent() + buffer.size());
        }
        buffer.clear();
      }
      if (Clock::now() >= next_status) {
        publish_status();
        next_status += kStatusPeriod;
      }
    }
    summary.set_transitions_unsent(summary.transitions_unsent() + buffer.size());
    // Let the reliable streams deliver what was accepted before leaving.
    transitions.WaitForAcknowledgments(std::chrono::seconds(10));
    episodes.WaitForAcknowledgments(std::chrono::seconds(10));
    summary.set_wall_seconds(elapsed());
    summary.set_env_steps(worker.env_steps());
    summary.set_episodes(episodes_done);
    summary.set_wins(wins);
    summary.set_transitions_sent(sent);
    note = "stopped";
    publish_status();
    if (!options.out_dir.empty()) {
      if (Status s = WriteSummaryJson(options.out_dir + "/" + name + ".json", summary); !s.ok()) {
        spdlog::error("{}: {}", name, s.message());
        return 1;
      }
    }
    spdlog::info("{}: stopped after {} env steps, {} episodes, {} transitions sent, weights v{}", name,
                 worker.env_steps(), episodes_done, sent, weight_version);
    return Shutdown::Requested() && !stop ? 130 : 0;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", name, e.what());
    return 1;
  }
}

}  // namespace airdrop
