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
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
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
    dds::Participant participant(
        options.domain, name,
        dds::MemberOptions(options.qos_file, options.run_id, "actor", name, incarnation,
                           options.secure, options.security_dir, options.network));
    dds::TransitionWriter transitions(participant, dds::kTransitions);
    dds::EpisodeWriter episodes(participant, dds::kEpisodes);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::WeightsReader weights(participant, dds::kWeights);
    dds::ControlReader control(participant, dds::kControl.name, dds::kControlReaderProfile);
    dds::AckReader acks(participant, dds::kAcks);
    // Weights and control only from the run's learner, acks only from its
    // replay (by the publication's identity).
    dds::SampleGate weights_gate(participant, std::string(dds::kWeights.name), {"learner"});
    dds::SampleGate control_gate(participant, std::string(dds::kControl.name), {"learner"});
    dds::SampleGate acks_gate(participant, std::string(dds::kAcks.name), {"replay"});
    // Data goes only to a live replay, and episodes only to a live learner:
    // without either the actor pauses (it never publishes into the void).
    dds::SummaryPublisher summary_publisher(participant);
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
        options.restart == 0 ? cfg.seed()
                             : DeriveSeed(cfg.seed(), static_cast<uint64_t>(options.restart));
    RolloutWorker worker(params, cfg.schedule().envs_per_actor(),
                         OuOptions{n.kappa(), n.mu(), n.sigma() * options.noise_scale, n.dt()},
                         stream_seed, static_cast<uint64_t>(options.index), std::move(policy));
    const size_t publish_batch = static_cast<size_t>(
        options.publish_batch > 0 ? options.publish_batch
                                  : std::min(kDefaultPublishBatches * cfg.replay().batch_size(),
                                             cfg.replay().max_batch_transitions()));
    if (publish_batch > static_cast<size_t>(cfg.replay().max_batch_transitions())) {
      spdlog::error(
          "{}: --publish-batch {} is larger than replay.max_batch_transitions {}: the replay would "
          "reject every batch",
          name, publish_batch, cfg.replay().max_batch_transitions());
      return 2;
    }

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
    msg::StreamAck ack_msg;
    ParticipantKey sender;
    msg::ProcessStatus status_msg;
    status_msg.process(name);
    status_msg.role("actor");
    status_msg.index(static_cast<uint32_t>(options.index));
    status_msg.incarnation(incarnation);

    // Flow control (airdrop/acks): the batches the replay has not said it
    // holds, at most kWindow. A replay that comes back or restarts gets them
    // again (it ignores those it holds), so nothing the actor sent is lost
    // in transit; and the writer never needs to block (KEEP_LAST 64 >
    // kWindow), so no reader outside the run can stall the actor. The
    // window holds about 32 learner batches of transitions (8 messages of
    // the default size): what is in flight at the stop is stored without
    // being trained on, so a larger window would bend the run's sample to
    // insert ratio.
    const size_t kWindow = std::clamp<size_t>(
        32 * static_cast<size_t>(cfg.replay().batch_size()) / publish_batch, 2, 32);
    std::deque<msg::TransitionBatch> unacked;
    uint64_t acked = 0, replay_incarnation = 0;
    auto last_ack_progress = Clock::now();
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
      while (control.TakeNext(control_msg, &sender)) {
        if (control_gate.Admit(sender) == nullptr) continue;  // not the run's learner
        if (control_msg.command() == kStopCommand) stop = true;
      }
      while (acks.TakeNext(ack_msg, &sender)) {
        if (acks_gate.Admit(sender) == nullptr || ack_msg.stream() != 1) continue;
        if (ack_msg.consumer_incarnation() != replay_incarnation) {
          // A new replay (restarted): it holds what its checkpoint had, so
          // re-send every batch not acknowledged yet.
          if (replay_incarnation != 0) resend = true;
          replay_incarnation = ack_msg.consumer_incarnation();
        }
        const auto& producers = ack_msg.producer_incarnations();
        for (size_t i = 0; i < producers.size() && i < ack_msg.next().size(); ++i) {
          if (producers[i] != incarnation) continue;
          if (ack_msg.next()[i] > acked) last_ack_progress = Clock::now();
          acked = std::max(acked, ack_msg.next()[i]);
        }
      }
      while (!unacked.empty() &&
             unacked.front().first_transition() + unacked.front().count() <= acked) {
        unacked.pop_front();
      }
      for (const PeerTracker::Event& e : peers.Poll()) {
        const bool self_paused = e.kind == PeerTracker::Event::Kind::kSelfPaused;
        if (self_paused ||
            (e.role == "replay" && (e.kind == PeerTracker::Event::Kind::kBack ||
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
      msg::ActorWeights incoming;
      while (weights.TakeNext(incoming, &sender)) {  // newest only, from the run's learner only
        if (weights_gate.Admit(sender) == nullptr) continue;
        weights_msg = std::move(incoming);
        got = true;
      }
      // A restarted or resumed learner's weights are taken at once, even if
      // its version count is behind the old learner's.
      const bool new_learner = weights_msg.learner_incarnation() != learner_incarnation;
      if (!got || !(new_learner || weights_msg.version() > weight_version)) return;
      // Task first: weights of the other task must not touch the policy.
      Status s = weights_msg.task() == static_cast<uint8_t>(cfg.task())
                     ? worker.policy().SetFlatParams(
                           weights_msg.layer_sizes(), weights_msg.activations(),
                           weights_msg.params().data(), weights_msg.params().size())
                     : Status::Error("task " + std::to_string(weights_msg.task()) +
                                     " is not this actor's");
      if (s.ok()) {
        if (summary.weight_updates_applied() == 0)
          summary.set_weight_version_first(weights_msg.version());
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
    // Sends the window again (the replay ignores what it holds).
    auto resend_unacked = [&](const char* why) {
      resend = false;
      last_ack_progress = Clock::now();
      if (unacked.empty()) return true;
      spdlog::info("{}: {}; re-sending the {} batches it has not acknowledged", name, why,
                   unacked.size());
      // A copy: acks taken while re-sending pop the window.
      const std::vector<msg::TransitionBatch> again(unacked.begin(), unacked.end());
      for (const msg::TransitionBatch& old : again) {
        if (!retry_write(transitions, old)) return false;
      }
      return true;
    };
    // As retry_write, but once a replay came back it first re-sends the
    // recent batches, before anything newer, so it sees the stream in order.
    auto write_reliably = [&](auto& writer, const auto& msg) {
      Backoff backoff;
      while (true) {
        if (!wait_for_peers()) return false;
        if (resend) {
          if (!resend_unacked("replay is back")) return false;
          continue;
        }
        if (writer.Write(msg)) return true;
        service();
        backoff.Wait();
      }
    };

    // The next batch: the first n transitions of the buffer.
    auto fill_batch = [&](size_t how_many) {
      const auto dim = static_cast<ptrdiff_t>(buffer.state_dim);
      const auto count = static_cast<ptrdiff_t>(how_many);
      batch_msg.sequence_number(sequence);
      batch_msg.first_transition(sent);
      batch_msg.state_dim(static_cast<uint32_t>(buffer.state_dim));
      batch_msg.count(static_cast<uint32_t>(how_many));
      batch_msg.weight_version(weight_version);
      batch_msg.states().assign(buffer.states.begin(), buffer.states.begin() + count * dim);
      batch_msg.actions().assign(buffer.actions.begin(), buffer.actions.begin() + count);
      batch_msg.rewards().assign(buffer.rewards.begin(), buffer.rewards.begin() + count);
      batch_msg.next_states().assign(buffer.next_states.begin(),
                                     buffer.next_states.begin() + count * dim);
      batch_msg.terminals().assign(buffer.terminals.begin(), buffer.terminals.begin() + count);
    };
    service();
    if (!wait_for_peers()) {
      if (peers.gave_up()) {
        spdlog::error("{}: {}", name, peers.give_up_message());
        return 4;
      }
      // Stopped before it began (started as the run ended): no steps, but
      // an exit summary like any incarnation's, and exit 0.
      if (!stop) return 130;
    }
    spdlog::info("{}: matched replay and learner on domain {} (incarnation {})", name,
                 options.domain, IncarnationHex(incarnation));

    // The DDS readers (control, acks, status, weights) are polled every
    // kServiceSteps steps of the environments, not every step: each poll
    // takes Fast DDS's locks, and per step they cost more than the step.
    constexpr int kServiceSteps = 32;
    int steps_since_service = kServiceSteps;
    while (!stop && !Shutdown::Requested() && !peers.gave_up() && !peers.rejoin_needed()) {
      if (++steps_since_service >= kServiceSteps) {
        steps_since_service = 0;
        service();
        if (stop || !wait_for_peers()) break;
        apply_weights();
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
        if (!write_reliably(episodes, episode_msg)) break;
      }
      // The window: wait for the replay to acknowledge (its rate limiter
      // holds acks back, so this is also the learner's back-pressure).
      while (buffer.size() >= publish_batch && unacked.size() >= kWindow) {
        if (!wait_for_peers()) break;
        // A replay that came back, or nothing acknowledged for long (the
        // limiter may hold acks back that long; re-sent batches are ignored).
        if (resend && !resend_unacked("replay is back")) break;
        if (Clock::now() - last_ack_progress > std::chrono::seconds(3) &&
            !resend_unacked("no acknowledgement from the replay for 3 s")) {
          break;
        }
        acks.Wait(std::chrono::milliseconds(5));
        service();
        apply_weights();  // held back, still act with the newest policy next
      }
      if (stop || Shutdown::Requested() || peers.gave_up() || peers.rejoin_needed()) break;
      if (buffer.size() >= publish_batch) {
        fill_batch(buffer.size());
        if (write_reliably(transitions, batch_msg)) {
          sent += buffer.size();
          ++sequence;
          buffer.clear();
          if (unacked.empty()) last_ack_progress = Clock::now();
          unacked.push_back(batch_msg);
        }
      }
    }
    // At the learner's stop the replay drains (it stores without the rate
    // limiter): send what the environments produced since the last batch,
    // so every step of every reported episode reaches the replay.
    if (stop && peers.Alive("replay")) {
      while (buffer.size() > 0 && unacked.size() < 2 * kWindow) {
        const size_t n_left = std::min(buffer.size(), publish_batch);
        fill_batch(n_left);
        Backoff backoff;
        bool written = false;
        for (int attempt = 0; attempt < 20 && !(written = transitions.Write(batch_msg)); ++attempt)
          backoff.Wait();
        if (!written) break;
        sent += n_left;
        ++sequence;
        unacked.push_back(batch_msg);
        buffer.EraseFront(n_left);
      }
    }
    summary.set_transitions_unsent(summary.transitions_unsent() + buffer.size());
    // Let the replay acknowledge what was sent before leaving (bounded: a
    // dead replay never does); it drains after the learner's stop.
    // Batches the replay did not take (e.g. sent by a restarted actor while
    // the replay still took it for an impostor of its dead predecessor) are
    // sent again every 500 ms without progress; the replay ignores those it
    // holds.
    const auto ack_deadline = Clock::now() + std::chrono::seconds(5);
    auto last_resend = Clock::now();
    while (!unacked.empty() && Clock::now() < ack_deadline && !peers.gave_up()) {
      acks.Wait(std::chrono::milliseconds(20));
      service();
      if (!unacked.empty() && Clock::now() - std::max(last_ack_progress, last_resend) >
                                  std::chrono::milliseconds(500)) {
        const std::vector<msg::TransitionBatch> again(unacked.begin(), unacked.end());
        for (const msg::TransitionBatch& old : again)
          (void)transitions.Write(old);  // KEEP_LAST: never blocks
        last_resend = Clock::now();
      }
    }
    if (!unacked.empty()) {
      spdlog::warn("{}: leaving with {} batches the replay has not acknowledged", name,
                   unacked.size());
    }
    episodes.WaitForAcknowledgments(std::chrono::seconds(2));
    summary.set_wall_seconds(elapsed());
    summary.set_env_steps(worker.env_steps());
    summary.set_episodes(episodes_done);
    summary.set_wins(wins);
    summary.set_transitions_sent(sent);
    for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
             &weights_gate, &control_gate, &acks_gate, &peers.gate()}) {
      dds::AddIgnored(*gate, summary.mutable_ignored_by_reason());
    }
    if (peers.rejoin_needed() && !stop) summary.set_exit_reason("rejoin");
    FillCpuTimes(&summary);
    note = "stopped";
    publish_status();
    if (!options.out_dir.empty()) {
      // One file per incarnation: a restarted actor never overwrites the
      // accounting of its earlier life.
      const std::string path = options.out_dir + "/" + SummaryFileName(summary);
      if (Status s = WriteSummaryJson(path, summary); !s.ok()) {
        spdlog::error("{}: {}", name, s.message());
        return 1;
      }
    }
    // For the learner's host, which writes report.json (common/dds/summaries.h).
    (void)summary_publisher.Publish(summary, std::chrono::seconds(2));
    spdlog::info("{}: stopped after {} env steps, {} episodes, {} transitions sent, weights v{}",
                 name, worker.env_steps(), episodes_done, sent, weight_version);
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
