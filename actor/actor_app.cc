#include "actor/actor_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <initializer_list>
#include <stop_token>
#include <vector>

#include "actor/send_window.h"
#include "common/base/backoff.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
#include "common/rl/networks.h"
#include "common/rl/rollout.h"
#include "common/runtime/incarnation.h"
#include "common/runtime/process_summary.h"

namespace airdrop {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
// How often a paused actor looks at its peers again.
constexpr auto kPeerPollPeriod = std::chrono::milliseconds(20);
// A replay back from a pause drops, once its own lease timers fire, what it
// received from us just before: hold off this long.
constexpr auto kBackGrace = std::chrono::seconds(1);
// The DDS readers (control, acks, status, weights) are polled every
// kServiceSteps steps of the environments, not every step: each poll takes
// Fast DDS's locks, and per step they cost more than the step.
constexpr int kServiceSteps = 32;

// Transitions per published message (ActorOptions::publish_batch).
size_t PublishBatch(const config::RunConfig& cfg, const ActorOptions& options) {
  return static_cast<size_t>(options.publish_batch > 0
                                 ? options.publish_batch
                                 : std::min(kDefaultPublishBatches * cfg.replay().batch_size(),
                                            cfg.replay().max_batch_transitions()));
}

}  // namespace

// One run() of the actor: the DDS entities, the rollout worker and the
// flow-control state. Only run()'s thread touches it; stop() reaches it
// through the StopState (its waits end, and `wake_` wakes the acks reader).
class ActorApp::Session {
 public:
  Session(const config::RunConfig& cfg, const ActorOptions& options, StopState& stop);
  int Run();

 private:
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  // The actor must stop: the learner's stop, stop(), a peer timeout or a rejoin.
  bool Stopping() const {
    return control_stop_ || stop_.stopped() || peers_.gave_up() || peers_.rejoin_needed();
  }
  void PublishStatus();
  // Heartbeat, control, acks and peers: called from every loop, including
  // the waits, so a paused or back-pressured actor still answers and stops.
  void Service();
  void TakeControl();
  void TakeAcks();
  void PollPeers();
  void ApplyWeights();
  // Pauses while the replay or the learner is missing (a lost peer is
  // noticed within 1.5 s of its last heartbeat); false if the actor must
  // stop instead (stop, signal, or the peer timeout).
  bool WaitForPeers();
  // Retries a refused write (back-pressure) with backoff, pausing for a lost
  // peer; false only if the actor must stop first.
  template <typename Writer, typename Message>
  bool RetryWrite(Writer& writer, const Message& message);
  // Sends the window again (the replay ignores what it holds).
  bool ResendUnacked(const char* why);
  // As RetryWrite, but once a replay came back it first re-sends the recent
  // batches, before anything newer, so it sees the stream in order.
  template <typename Writer, typename Message>
  bool WriteReliably(Writer& writer, const Message& message);
  // The next batch: the first `how_many` transitions of the buffer.
  void FillBatch(size_t how_many);
  void PublishEpisodes();
  // The window: waits while it is full and a batch is ready.
  void WaitForWindow();
  void PublishBuffer();
  void Act();
  void SendRestAtStop();
  void AwaitAcknowledgments();
  int Finish();

  const config::RunConfig& cfg_;
  const ActorOptions& options_;
  StopState& stop_;
  const std::string name_;
  const uint64_t incarnation_;
  const Clock::time_point start_;

  dds::Participant participant_;
  dds::TransitionWriter transitions_;
  dds::EpisodeWriter episodes_;
  dds::StatusWriter status_;
  dds::WeightsReader weights_;
  dds::ControlReader control_;
  dds::AckReader acks_;
  // Weights and control only from the run's learner, acks only from its
  // replay (by the publication's identity).
  dds::SampleGate weights_gate_;
  dds::SampleGate control_gate_;
  dds::SampleGate acks_gate_;
  dds::SummaryPublisher summary_publisher_;
  // Data goes only to a live replay, and episodes only to a live learner:
  // without either the actor pauses (it never publishes into the void).
  dds::PeerWatch peers_;

  RolloutWorker worker_;
  const size_t publish_batch_;
  // Flow control (airdrop/acks): the batches the replay has not said it
  // holds. The writer never needs to block (KEEP_LAST 64 > the window), so
  // no reader outside the run can stall the actor.
  SendWindow<msg::TransitionBatch> window_;

  model::ProcessSummary summary_;
  msg::TransitionBatch batch_msg_;
  msg::EpisodeResult episode_msg_;
  msg::ActorWeights weights_msg_;
  msg::Control control_msg_;
  msg::StreamAck ack_msg_;
  msg::ProcessStatus status_msg_;
  ParticipantKey sender_{};

  Clock::time_point hold_until_ = Clock::now();
  TransitionBuffer buffer_;
  std::vector<EpisodeRecord> finished_;
  uint64_t sequence_ = 0, weight_version_ = 0, learner_incarnation_ = 0, episodes_done_ = 0,
           wins_ = 0, sent_ = 0;
  bool control_stop_ = false;  // the learner's Control stop
  std::string note_;
  Clock::time_point next_status_ = Clock::now();

  // Last: stop() wakes the acks wait in progress (WaitForWindow).
  std::stop_callback<std::function<void()>> wake_;
};

ActorApp::Session::Session(const config::RunConfig& cfg, const ActorOptions& options,
                           StopState& stop)
    : cfg_(cfg),
      options_(options),
      stop_(stop),
      name_("actor-" + std::to_string(options.index)),
      incarnation_(NewIncarnation()),
      start_(Clock::now()),
      participant_(options.process.domain, name_,
                   dds::MemberOptions(options.process, "actor", name_, incarnation_)),
      transitions_(participant_, dds::kTransitions),
      episodes_(participant_, dds::kEpisodes),
      status_(participant_, dds::kStatus),
      weights_(participant_, dds::kWeights),
      control_(participant_, dds::kControl.name, dds::kControlReaderProfile),
      acks_(participant_, dds::kAcks),
      weights_gate_(participant_, std::string(dds::kWeights.name), {"learner"}),
      control_gate_(participant_, std::string(dds::kControl.name), {"learner"}),
      acks_gate_(participant_, std::string(dds::kAcks.name), {"replay"}),
      summary_publisher_(participant_),
      peers_(participant_, name_, incarnation_, {"replay", "learner"},
             PeerTrackerOptions{1.5, options.process.peer_timeout_s}),
      // The initial policy equals the learner's initial actor (same init
      // seed), so weight version 0 needs no message. A restarted actor
      // explores new episodes, not those its earlier life already flew.
      worker_(EnvParams::FromConfig(cfg), cfg.schedule().envs_per_actor(),
              NoiseOptionsFromConfig(cfg, options.noise_scale),
              options.restart == 0 ? cfg.seed()
                                   : DeriveSeed(cfg.seed(), static_cast<uint64_t>(options.restart)),
              static_cast<uint64_t>(options.index), MakeInitialActor(cfg)),
      publish_batch_(PublishBatch(cfg, options)),
      window_(WindowCapacity(static_cast<size_t>(cfg.replay().batch_size()), publish_batch_),
              incarnation_, Clock::now()),
      wake_(stop.token(), [this] { acks_.Wake(); }) {
  summary_.set_process(name_);
  summary_.set_role("actor");
  summary_.set_incarnation(incarnation_);
  batch_msg_.actor_id(name_);
  batch_msg_.actor_index(static_cast<uint32_t>(options.index));
  batch_msg_.incarnation(incarnation_);
  batch_msg_.task(static_cast<uint8_t>(cfg.task()));
  episode_msg_.actor_id(name_);
  episode_msg_.actor_index(static_cast<uint32_t>(options.index));
  episode_msg_.incarnation(incarnation_);
  status_msg_.process(name_);
  status_msg_.role("actor");
  status_msg_.index(static_cast<uint32_t>(options.index));
  status_msg_.incarnation(incarnation_);
}

void ActorApp::Session::PublishStatus() {
  status_msg_.uptime_s(Elapsed());
  status_msg_.steps(worker_.env_steps());
  status_msg_.episodes(episodes_done_);
  status_msg_.wins(wins_);
  status_msg_.transitions_sent(sent_);
  status_msg_.transitions_dropped(summary_.transitions_dropped());
  status_msg_.weight_version(weight_version_);
  status_msg_.queue_depth(static_cast<uint32_t>(buffer_.size()));
  status_msg_.rate(Elapsed() > 0 ? static_cast<double>(worker_.env_steps()) / Elapsed() : 0.0);
  status_msg_.note(note_);
  (void)status_.Write(status_msg_);  // KEEP_LAST: never blocks
}

void ActorApp::Session::Service() {
  if (Clock::now() >= next_status_) {
    PublishStatus();
    next_status_ = Clock::now() + kStatusPeriod;
  }
  TakeControl();
  TakeAcks();
  PollPeers();
}

void ActorApp::Session::TakeControl() {
  while (control_.TakeNext(control_msg_, &sender_)) {
    if (control_gate_.Admit(sender_) == nullptr) continue;  // not the run's learner
    if (control_msg_.command() == msg::CONTROL_STOP) control_stop_ = true;
  }
}

void ActorApp::Session::TakeAcks() {
  while (acks_.TakeNext(ack_msg_, &sender_)) {
    if (acks_gate_.Admit(sender_) == nullptr || ack_msg_.stream() != 1) continue;
    window_.TakeAck(AckPositions{ack_msg_.consumer_incarnation(), ack_msg_.producer_incarnations(),
                                 ack_msg_.next()},
                    Clock::now());
  }
}

void ActorApp::Session::PollPeers() {
  for (const PeerTracker::Event& e : peers_.Poll()) {
    const bool self_paused = e.kind == PeerTracker::Event::Kind::kSelfPaused;
    if (self_paused || (e.role == "replay" && (e.kind == PeerTracker::Event::Kind::kBack ||
                                               e.kind == PeerTracker::Event::Kind::kRestarted))) {
      // A replay heard of for the first time has nothing of ours to lose.
      const bool resend = self_paused || !e.never_seen;
      window_.set_resend_requested(resend);
      if (resend) hold_until_ = Clock::now() + kBackGrace;
    }
  }
}

void ActorApp::Session::ApplyWeights() {
  bool got = false;
  msg::ActorWeights incoming;
  while (weights_.TakeNext(incoming, &sender_)) {  // newest only, from the run's learner only
    if (weights_gate_.Admit(sender_) == nullptr) continue;
    weights_msg_ = std::move(incoming);
    got = true;
  }
  // A restarted or resumed learner's weights are taken at once, even if its
  // version count is behind the old learner's.
  const bool new_learner = weights_msg_.learner_incarnation() != learner_incarnation_;
  if (!got || !(new_learner || weights_msg_.version() > weight_version_)) return;
  // Task first: weights of the other task must not touch the policy.
  Status s =
      weights_msg_.task() == static_cast<uint8_t>(cfg_.task())
          ? worker_.policy().SetFlatParams(weights_msg_.layer_sizes(), weights_msg_.activations(),
                                           weights_msg_.params().data(),
                                           weights_msg_.params().size())
          : Status::Error("task " + std::to_string(weights_msg_.task()) + " is not this actor's");
  if (s.ok()) {
    if (summary_.weight_updates_applied() == 0) {
      summary_.set_weight_version_first(weights_msg_.version());
    }
    weight_version_ = weights_msg_.version();
    learner_incarnation_ = weights_msg_.learner_incarnation();
    summary_.set_weight_version_last(weight_version_);
    summary_.set_weight_updates_applied(summary_.weight_updates_applied() + 1);
  } else {
    summary_.set_weights_rejected(summary_.weights_rejected() + 1);
    note_ = "rejected weights v" + std::to_string(weights_msg_.version()) + ": " + s.message();
    spdlog::warn("{}: {}", name_, note_);
  }
}

bool ActorApp::Session::WaitForPeers() {
  while (!peers_.AllAlive() || !transitions_.MatchedSubscriptions() ||
         !episodes_.MatchedSubscriptions() || Clock::now() < hold_until_) {
    if (Stopping()) return false;
    stop_.WaitFor(kPeerPollPeriod);  // ends at once on stop()
    Service();
  }
  return !(control_stop_ || stop_.stopped() || peers_.rejoin_needed());
}

template <typename Writer, typename Message>
bool ActorApp::Session::RetryWrite(Writer& writer, const Message& message) {
  return WaitForPeers() && RetryWithBackoff([&] { return writer.Write(message); },
                                            [&] {
                                              Service();
                                              return WaitForPeers();
                                            },
                                            stop_.token());
}

bool ActorApp::Session::ResendUnacked(const char* why) {
  const std::vector<msg::TransitionBatch> again = window_.Resend(Clock::now());
  if (again.empty()) return true;
  spdlog::info("{}: {}; re-sending the {} batches it has not acknowledged", name_, why,
               again.size());
  for (const msg::TransitionBatch& old : again) {
    if (!RetryWrite(transitions_, old)) return false;
  }
  return true;
}

template <typename Writer, typename Message>
bool ActorApp::Session::WriteReliably(Writer& writer, const Message& message) {
  Backoff backoff;
  while (WaitForPeers()) {
    if (window_.resend_requested()) {
      if (!ResendUnacked("replay is back")) return false;
      continue;
    }
    if (writer.Write(message)) return true;
    Service();
    if (!backoff.Wait(stop_.token())) return false;
  }
  return false;
}

void ActorApp::Session::FillBatch(size_t how_many) {
  const auto dim = static_cast<ptrdiff_t>(buffer_.state_dim);
  const auto count = static_cast<ptrdiff_t>(how_many);
  batch_msg_.sequence_number(sequence_);
  batch_msg_.first_transition(sent_);
  batch_msg_.state_dim(static_cast<uint32_t>(buffer_.state_dim));
  batch_msg_.count(static_cast<uint32_t>(how_many));
  batch_msg_.weight_version(weight_version_);
  batch_msg_.states().assign(buffer_.states.begin(), buffer_.states.begin() + count * dim);
  batch_msg_.actions().assign(buffer_.actions.begin(), buffer_.actions.begin() + count);
  batch_msg_.rewards().assign(buffer_.rewards.begin(), buffer_.rewards.begin() + count);
  batch_msg_.next_states().assign(buffer_.next_states.begin(),
                                  buffer_.next_states.begin() + count * dim);
  batch_msg_.terminals().assign(buffer_.terminals.begin(), buffer_.terminals.begin() + count);
}

void ActorApp::Session::PublishEpisodes() {
  for (const EpisodeRecord& e : finished_) {
    episode_msg_.actor_episode(e.actor_episode);
    episode_msg_.steps(static_cast<uint32_t>(e.steps));
    episode_msg_.win(e.outcome == Outcome::kWin);
    episode_msg_.out_of_bounds(e.outcome == Outcome::kOutOfBounds);
    episode_msg_.total_reward(static_cast<float>(e.total_reward));
    episode_msg_.weight_version(weight_version_);
    ++episodes_done_;
    wins_ += e.outcome == Outcome::kWin ? 1 : 0;
    if (!WriteReliably(episodes_, episode_msg_)) break;
  }
}

void ActorApp::Session::WaitForWindow() {
  // The replay's rate limiter holds acks back, so this is also the
  // learner's back-pressure.
  while (buffer_.size() >= publish_batch_ && window_.full()) {
    if (!WaitForPeers()) break;
    // A replay that came back, or nothing acknowledged for long (the limiter
    // may hold acks back that long; re-sent batches are ignored).
    if (window_.resend_requested() && !ResendUnacked("replay is back")) break;
    if (window_.Overdue(Clock::now()) &&
        !ResendUnacked("no acknowledgement from the replay for 3 s")) {
      break;
    }
    acks_.Wait(std::chrono::milliseconds(5));  // woken by an ack or stop()
    Service();
    ApplyWeights();  // held back, still act with the newest policy next
  }
}

void ActorApp::Session::PublishBuffer() {
  if (buffer_.size() < publish_batch_) return;
  FillBatch(buffer_.size());
  if (WriteReliably(transitions_, batch_msg_)) {
    sent_ += buffer_.size();
    ++sequence_;
    buffer_.clear();
    window_.Push(batch_msg_.first_transition(), batch_msg_.count(), batch_msg_, Clock::now());
  }
}

void ActorApp::Session::Act() {
  int steps_since_service = kServiceSteps;
  while (!Stopping()) {
    if (++steps_since_service >= kServiceSteps) {
      steps_since_service = 0;
      Service();
      if (control_stop_ || !WaitForPeers()) break;
      ApplyWeights();
    }
    finished_.clear();
    worker_.Step(&buffer_, &finished_);
    PublishEpisodes();
    WaitForWindow();
    if (Stopping()) break;
    PublishBuffer();
  }
}

void ActorApp::Session::SendRestAtStop() {
  // At the learner's stop the replay drains (it stores without the rate
  // limiter): send what the environments produced since the last batch, so
  // every step of every reported episode reaches the replay. A refused write
  // is retried 20 times at most (about 0.3 s); a signal ends it at once.
  if (!control_stop_ || !peers_.Alive("replay")) return;
  while (buffer_.size() > 0 && !window_.full_at_stop()) {
    const size_t n_left = std::min(buffer_.size(), publish_batch_);
    FillBatch(n_left);
    int attempts = 0;
    if (!RetryWithBackoff([&] { return transitions_.Write(batch_msg_); },
                          [&] { return ++attempts < 20; }, stop_.token())) {
      break;
    }
    sent_ += n_left;
    ++sequence_;
    window_.Push(batch_msg_.first_transition(), batch_msg_.count(), batch_msg_, Clock::now());
    buffer_.EraseFront(n_left);
  }
}

void ActorApp::Session::AwaitAcknowledgments() {
  // Let the replay acknowledge what was sent before leaving (bounded: a dead
  // replay never does); it drains after the learner's stop. Batches the
  // replay did not take (e.g. sent by a restarted actor while the replay
  // still took it for an impostor of its dead predecessor) are sent again
  // every 500 ms without progress; the replay ignores those it holds. After
  // stop() too: what was sent is stored, not lost, if the replay is there.
  const auto ack_deadline = Clock::now() + std::chrono::seconds(5);
  window_.BeginStop(Clock::now());
  while (!window_.empty() && Clock::now() < ack_deadline && !peers_.gave_up()) {
    acks_.Wait(std::chrono::milliseconds(20));
    Service();
    if (!window_.empty() && window_.DueAtStop(Clock::now())) {
      for (const msg::TransitionBatch& old : window_.Resend(Clock::now())) {
        (void)transitions_.Write(old);  // KEEP_LAST: never blocks
      }
    }
  }
  if (!window_.empty()) {
    spdlog::warn("{}: leaving with {} batches the replay has not acknowledged", name_,
                 window_.size());
  }
  episodes_.WaitForAcknowledgments(std::chrono::seconds(2));
}

int ActorApp::Session::Finish() {
  summary_.set_wall_seconds(Elapsed());
  summary_.set_env_steps(worker_.env_steps());
  summary_.set_episodes(episodes_done_);
  summary_.set_wins(wins_);
  summary_.set_transitions_sent(sent_);
  for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
           &weights_gate_, &control_gate_, &acks_gate_, &peers_.gate()}) {
    dds::AddIgnored(*gate, summary_.mutable_ignored_by_reason());
  }
  if (peers_.rejoin_needed() && !control_stop_) summary_.set_exit_reason("rejoin");
  FillCpuTimes(&summary_);
  note_ = "stopped";
  PublishStatus();
  if (!options_.process.out_dir.empty()) {
    // One file per incarnation: a restarted actor never overwrites the
    // accounting of its earlier life.
    const std::string path = options_.process.out_dir + "/" + SummaryFileName(summary_);
    if (Status s = WriteSummaryJson(path, summary_); !s.ok()) {
      spdlog::error("{}: {}", name_, s.message());
      return 1;
    }
  }
  // For the learner's host, which writes report.json (common/dds/summaries.h).
  (void)summary_publisher_.Publish(summary_, std::chrono::seconds(2));
  spdlog::info("{}: stopped after {} env steps, {} episodes, {} transitions sent, weights v{}",
               name_, worker_.env_steps(), episodes_done_, sent_, weight_version_);
  if (peers_.gave_up()) {
    spdlog::error("{}: {}", name_, peers_.give_up_message());
    return 4;
  }
  if (peers_.rejoin_needed() && !control_stop_) return dds::kRejoinExitCode;
  return stop_.stopped() && !control_stop_ ? 130 : 0;
}

int ActorApp::Session::Run() {
  Service();
  if (!WaitForPeers()) {
    if (peers_.gave_up()) {
      spdlog::error("{}: {}", name_, peers_.give_up_message());
      return 4;
    }
    // Stopped before it began (started as the run ended): no steps, but an
    // exit summary like any incarnation's, and exit 0.
    if (!control_stop_) return 130;
  }
  spdlog::info("{}: matched replay and learner on domain {} (incarnation {})", name_,
               options_.process.domain, IncarnationHex(incarnation_));
  Act();
  SendRestAtStop();
  summary_.set_transitions_unsent(summary_.transitions_unsent() + buffer_.size());
  AwaitAcknowledgments();
  return Finish();
}

ActorApp::ActorApp(const config::RunConfig& cfg, const ActorOptions& options)
    : cfg_(cfg), options_(options) {}

ActorApp::~ActorApp() = default;

int ActorApp::run() {
  const std::string name = "actor-" + std::to_string(options_.index);
  if (PublishBatch(cfg_, options_) > static_cast<size_t>(cfg_.replay().max_batch_transitions())) {
    spdlog::error(
        "{}: --publish-batch {} is larger than replay.max_batch_transitions {}: the replay would "
        "reject every batch",
        name, PublishBatch(cfg_, options_), cfg_.replay().max_batch_transitions());
    return 2;
  }
  try {
    Session session(cfg_, options_, stop_);
    return session.Run();
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", name, e.what());
    return 1;
  }
}

}  // namespace airdrop
