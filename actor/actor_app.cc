#include "actor/actor_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <thread>

#include "actor/rollout.h"
#include "common/backoff.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/incarnation.h"
#include "common/process_summary.h"
#include "common/shutdown.h"
#include "learner/ddpg.h"

namespace airdrop {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
constexpr uint32_t kStopCommand = 1;

}  // namespace

int RunActor(const config::RunConfig& cfg, const ActorOptions& options) {
  const std::string name = "actor-" + std::to_string(options.index);
  const uint64_t incarnation = NewIncarnation();
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  try {
    dds::Participant participant(options.domain, name, options.qos_file);
    dds::TransitionWriter transitions(participant, dds::kTransitions);
    dds::EpisodeWriter episodes(participant, dds::kEpisodes);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::WeightsReader weights(participant, dds::kWeights);
    dds::ControlReader control(participant, dds::kControl);
    // Data goes only to a live replay, and episodes only to a live learner:
    // without either the actor pauses (it never publishes into the void).
    dds::PeerWatch peers(participant, name, incarnation, {"replay", "learner"},
                         PeerTrackerOptions{1.5, options.peer_timeout_s});

    const EnvParams params = EnvParams::FromConfig(cfg);
    // The initial policy equals the learner's initial actor (same init seed),
    // so weight version 0 needs no message.
    Ddpg initial(DdpgOptions::FromConfig(cfg));
    Mlp policy = initial.actor();
    const auto& n = cfg.noise();
    // A restarted actor explores new episodes, not those its earlier life
    // already flew.
    const uint64_t stream_seed =
        options.restart == 0 ? cfg.seed() : DeriveSeed(cfg.seed(), static_cast<uint64_t>(options.restart));
    RolloutWorker worker(params, cfg.schedule().envs_per_actor(),
                         OuOptions{n.kappa(), n.mu(), n.sigma() * options.noise_scale, n.dt()},
                         stream_seed,
                         static_cast<uint64_t>(options.index), std::move(policy));
    const size_t publish_batch = static_cast<size_t>(
        options.publish_batch > 0 ? options.publish_batch : cfg.replay().batch_size());

    model::ProcessSummary summary;
    summary.set_process(name);
    summary.set_role("actor");
    summary.set_incarnation(incarnation);

    msg::TransitionBatch batch_msg;
    batch_msg.actor_id(name);
    batch_msg.actor_index(static_cast<uint32_t>(options.index));
    batch_msg.incarnation(incarnation);
    batch_msg.task(static_cast<uint8_t>(cfg.task()));
    msg::EpisodeResult episode_msg;
    episode_msg.actor_id(name);
    episode_msg.actor_index(static_cast<uint32_t>(options.index));
    episode_msg.incarnation(incarnation);
    msg::ActorWeights weights_msg;
    msg::Control control_msg;
    msg::ProcessStatus status_msg;
    status_msg.process(name);
    status_msg.role("actor");
    status_msg.index(static_cast<uint32_t>(options.index));
    status_msg.incarnation(incarnation);

    // The last batches written, for a replay that comes back: what its
    // reader had not acknowledged when its lease ran out was dropped by the
    // writer, so they are sent again (the replay ignores those it holds).
    // The writer history (8) plus the replay reader's queue (16): a replay that
    // wakes from a pause drops what its reader held from writers it then
    // takes as lost (their lease ran out while it slept), acknowledged or not.
    constexpr size_t kResendDepth = 32;
    std::deque<msg::TransitionBatch> recent;
    bool resend = false;
    constexpr auto kBackGrace = std::chrono::seconds(1);
    auto hold_until = Clock::now();
    TransitionBuffer buffer;
    std::vector<EpisodeRecord> finished;
    uint64_t sequence = 0, weight_version = 0, learner_incarnation = 0, episodes_done = 0, wins = 0,
             sent = 0;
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
      (void)status.Write(status_msg);  // KEEP_LAST: never blocks
    };
    // Heartbeat, control and peers: called from every loop, including the
    // waits, so a paused or back-pressured actor still answers and stops.
    auto service = [&] {
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + kStatusPeriod;
      }
      while (control.TakeNext(control_msg)) {
        if (control_msg.command() == kStopCommand) stop = true;
      }
      for (const PeerTracker::Event& e : peers.Poll()) {
        const bool self_paused = e.kind == PeerTracker::Event::Kind::kSelfPaused;
        if (self_paused || (e.role == "replay" && (e.kind == PeerTracker::Event::Kind::kBack ||
                                                   e.kind == PeerTracker::Event::Kind::kRestarted))) {
          resend = self_paused || !e.never_seen;
          // A replay back from a pause drops, once its own lease timers
          // fire, what it received from us just before: hold off a moment.
          if (resend) hold_until = Clock::now() + kBackGrace;
        }
      }
    };
    auto apply_weights = [&] {
      bool got = false;
      while (weights.TakeNext(weights_msg)) got = true;  // newest only
      // A restarted or resumed learner's weights are taken at once, even if
      // its version count is behind the old learner's.
      const bool new_learner = weights_msg.learner_incarnation() != learner_incarnation;
      if (!got || !(new_learner || weights_msg.version() > weight_version)) return;
      // Task first: weights of the other task must not touch the policy.
      Status s = weights_msg.task() == static_cast<uint8_t>(cfg.task())
                     ? worker.policy().SetFlatParams(weights_msg.layer_sizes(), weights_msg.activations(),
                                                     weights_msg.params().data(),
                                                     weights_msg.params().size())
                     : Status::Error("task " + std::to_string(weights_msg.task()) + " is not this actor's");
      if (s.ok()) {
        if (summary.weight_updates_applied() == 0) summary.set_weight_version_first(weights_msg.version());
        weight_version = weights_msg.version();
        learner_incarnation = weights_msg.learner_incarnation();
        summary.set_weight_version_last(weight_version);
        summary.set_weight_updates_applied(summary.weight_updates_applied() + 1);
      } else {
        summary.set_weights_rejected(summary.weights_rejected() + 1);
        note = "rejected weights v" + std::to_string(weights_msg.version()) + ": " + s.message();
        spdlog::warn("{}: {}", name, note);
      }
    };
    // Pauses while the replay or the learner is missing (a lost peer is
    // noticed within 1.5 s of its last heartbeat); false if the actor must
    // stop instead (stop, signal, or the peer timeout).
    auto wait_for_peers = [&] {
      while (!peers.AllAlive() || !transitions.MatchedSubscriptions() ||
             !episodes.MatchedSubscriptions() || Clock::now() < hold_until) {
        if (stop || Shutdown::Requested() || peers.gave_up() || peers.rejoin_needed()) return false;
        Shutdown::SleepFor(std::chrono::milliseconds(20));
        service();
      }
      return !(stop || Shutdown::Requested() || peers.rejoin_needed());
    };
    // Retries a refused write (back-pressure) with backoff, pausing for a
    // lost peer; false only if the actor must stop first.
    auto retry_write = [&](auto& writer, const auto& msg) {
      Backoff backoff;
      while (true) {
        if (!wait_for_peers()) return false;
        if (writer.Write(msg)) return true;
        service();
        backoff.Wait();
      }
    };
    // As retry_write, but once a replay came back it first re-sends the
    // recent batches, before anything newer, so it sees the stream in order.
    auto write_reliably = [&](auto& writer, const auto& msg) {
      Backoff backoff;
      while (true) {
        if (!wait_for_peers()) return false;
        if (resend) {
          resend = false;
          spdlog::info("{}: replay is back; re-sending the last {} batches", name, recent.size());
          for (const msg::TransitionBatch& old : recent) {
            if (!retry_write(transitions, old)) return false;
          }
          continue;
        }
        if (writer.Write(msg)) return true;
        service();
        backoff.Wait();
      }
    };

    service();
    if (!wait_for_peers()) {
      if (peers.gave_up()) {
        spdlog::error("{}: {}", name, peers.give_up_message());
        return 4;
      }
      return 130;
    }
    spdlog::info("{}: matched replay and learner on domain {} (incarnation {})", name, options.domain,
                 IncarnationHex(incarnation));

    while (!stop && !Shutdown::Requested() && !peers.gave_up() && !peers.rejoin_needed()) {
      service();
      if (stop || !wait_for_peers()) break;
      apply_weights();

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
        if (!write_reliably(episodes, episode_msg)) break;
      }
      if (buffer.size() >= publish_batch) {
        batch_msg.sequence_number(sequence);
        batch_msg.first_transition(sent);
        batch_msg.state_dim(static_cast<uint32_t>(buffer.state_dim));
        batch_msg.count(static_cast<uint32_t>(buffer.size()));
        batch_msg.weight_version(weight_version);
        batch_msg.states(buffer.states);
        batch_msg.actions(buffer.actions);
        batch_msg.rewards(buffer.rewards);
        batch_msg.next_states(buffer.next_states);
        batch_msg.terminals(buffer.terminals);
        if (write_reliably(transitions, batch_msg)) {
          sent += buffer.size();
          ++sequence;
          buffer.clear();
          recent.push_back(batch_msg);
          if (recent.size() > kResendDepth) recent.pop_front();
        }
      }

    }
    summary.set_transitions_unsent(summary.transitions_unsent() + buffer.size());
    // Let the reliable streams deliver what was accepted before leaving
    // (bounded: a dead replay never acknowledges).
    transitions.WaitForAcknowledgments(std::chrono::seconds(5));
    episodes.WaitForAcknowledgments(std::chrono::seconds(2));
    summary.set_wall_seconds(elapsed());
    summary.set_env_steps(worker.env_steps());
    summary.set_episodes(episodes_done);
    summary.set_wins(wins);
    summary.set_transitions_sent(sent);
    if (peers.rejoin_needed() && !stop) summary.set_exit_reason("rejoin");
    note = "stopped";
    publish_status();
    if (!options.out_dir.empty()) {
      // One file per incarnation: a restarted actor never overwrites the
      // accounting of its earlier life.
      const std::string path = options.out_dir + "/" + name + "." + IncarnationHex(incarnation) + ".json";
      if (Status s = WriteSummaryJson(path, summary); !s.ok()) {
        spdlog::error("{}: {}", name, s.message());
        return 1;
      }
    }
    spdlog::info("{}: stopped after {} env steps, {} episodes, {} transitions sent, weights v{}", name,
                 worker.env_steps(), episodes_done, sent, weight_version);
    if (peers.gave_up()) {
      spdlog::error("{}: {}", name, peers.give_up_message());
      return 4;
    }
    if (peers.rejoin_needed() && !stop) return dds::kRejoinExitCode;
    return Shutdown::Requested() && !stop ? 130 : 0;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", name, e.what());
    return 1;
  }
}

}  // namespace airdrop
