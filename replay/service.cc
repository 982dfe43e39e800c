#include "replay/service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stop_token>
#include <thread>

#include "common/base/backoff.h"
#include "common/base/mutex.h"
#include "common/base/random.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
#include "common/proto/replay_service.pb.h"
#include "common/runtime/checkpoint_file.h"
#include "common/runtime/incarnation.h"
#include "common/runtime/process_summary.h"
#include "common/sim/tasks.h"
#include "common/sim/uav_env.h"
#include "replay/batch_checks.h"
#include "replay/beta_schedule.h"
#include "replay/stream_ledger.h"
#include "replay/table_checkpoint.h"
#include "replay/table_config.h"

namespace airdrop {

namespace {
using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
// How often run() looks at the peers' heartbeats.
constexpr auto kPeerPollPeriod = std::chrono::milliseconds(50);
constexpr const char* kCheckpointKind = "replay";

// What the replay accepts: the run's task and batch size, the task's
// observation size and value bounds.
replay::BatchLimits LimitsOf(const config::RunConfig& cfg, const EnvParams& env) {
  const ValueBounds bounds = ValueBoundsOf(env);
  return replay::BatchLimits{static_cast<uint32_t>(static_cast<uint8_t>(cfg.task())),
                             static_cast<size_t>(cfg.replay().max_batch_transitions()),
                             static_cast<size_t>(ObservationSize(env)),
                             bounds.obs_lo,
                             bounds.obs_hi,
                             bounds.reward_lo,
                             bounds.reward_hi};
}
// A rejection of a batch in replay.json's rejected_by_reason.
std::string RejectionKey(const std::string& reason) {
  return std::string(dds::kTransitions.name) + ": " + reason;
}
replay::BatchContent ContentOf(const msg::TransitionBatch& b) {
  return replay::BatchContent{b.task(),        b.count(),      b.state_dim(),
                              b.states(),      b.actions(),    b.rewards(),
                              b.next_states(), b.priorities(), b.terminals()};
}
}  // namespace

// One run() of the service. The table and the accounting (summary, streams,
// counters; summary_mutex_) are shared by the threads; each thread owns the
// rest of what it uses. stop() reaches run() through the StopState: its
// wait ends at once, and it then stops the threads (their own stop tokens).
class ReplayService::Session {
 public:
  Session(const config::RunConfig& cfg, const ReplayServiceOptions& options, StopState& stop);
  int Run();

 private:
  // The DDS entities, created once the table is ready.
  struct Endpoints {
    Endpoints(const ReplayServiceOptions& options, uint64_t incarnation);

    dds::Participant participant;
    dds::TransitionReader transitions;
    dds::SampleRequestReader requests;
    dds::SampleBatchWriter batches;
    dds::PriorityUpdateReader priorities;
    dds::ControlReader control;
    dds::StatusWriter status;
    dds::AckWriter acks;
    // Who may write what: transitions come from the run's actors only;
    // requests, priorities and control from its learner only.
    dds::SampleGate transitions_gate;
    dds::SampleGate requests_gate;
    dds::SampleGate priorities_gate;
    dds::SampleGate control_gate;
    dds::SummaryPublisher summary_publisher;
    dds::PeerWatch peers;
  };

  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  Status Restore();  // --resume: the newest usable checkpoint
  // Writes the table and the service's counters; consistent enough: the
  // table snapshot is atomic, the counters are read under summary_mutex_.
  Status WriteCheckpoint();
  void CheckpointNow(const char* why);
  Clock::duration CheckpointPeriod() const;
  void PublishStatus();
  // The ingest thread; `drain` stopped = drain what the actors sent, then end.
  void Ingest(const std::stop_token& drain);
  void PublishAcks();
  void Serve(const std::stop_token& stop);
  void TakeControl(const std::stop_token& stop);
  // run()'s loop: commands, heartbeats, status, periodic checkpoints.
  void Supervise();
  int Finish();

  const config::RunConfig& cfg_;
  const ReplayServiceOptions& options_;
  StopState& stop_;
  const Clock::time_point start_;
  const uint64_t incarnation_;
  const EnvParams env_params_;
  const size_t state_dim_;
  const replay::BatchLimits limits_;
  const std::string checkpoint_path_;
  std::unique_ptr<replay::ReplayTable> table_;

  Mutex summary_mutex_;
  model::ProcessSummary summary_ GUARDED_BY(summary_mutex_);
  // Per actor incarnation ("actor-1/<hex>").
  replay::StreamLedger ledger_ GUARDED_BY(summary_mutex_);
  std::string last_note_ GUARDED_BY(summary_mutex_);
  std::atomic<uint64_t> received_{0}, served_{0}, last_receive_ns_{0};
  uint64_t resumes_ = 0;

  // Ingest thread only.
  msg::StreamAck ack_;
  Clock::time_point last_ack_ = Clock::now();
  bool ack_dirty_ = false;

  // The control thread's commands for run() (set under the StopState's lock).
  std::atomic<bool> learner_stop_{false}, checkpoint_requested_{false};
  // run()'s thread only.
  bool failed_ = false;
  Clock::time_point next_checkpoint_;
  msg::ProcessStatus st_;

  std::optional<Endpoints> dds_;
  // Last, so that they are joined before anything they use goes.
  std::jthread ingest_, serve_, control_;
};

ReplayService::Session::Endpoints::Endpoints(const ReplayServiceOptions& options,
                                             uint64_t incarnation)
    : participant(options.process.domain, "replay",
                  dds::MemberOptions(options.process, "replay", "replay", incarnation)),
      transitions(participant, dds::kTransitions),
      requests(participant, dds::kSampleRequests),
      batches(participant, dds::kSampleBatches),
      priorities(participant, dds::kPriorityUpdates),
      control(participant, dds::kControl.name, dds::kControlReaderProfile),
      status(participant, dds::kStatus),
      acks(participant, dds::kAcks),
      transitions_gate(participant, std::string(dds::kTransitions.name), {"actor"}),
      requests_gate(participant, std::string(dds::kSampleRequests.name), {"learner"}),
      priorities_gate(participant, std::string(dds::kPriorityUpdates.name), {"learner"}),
      control_gate(participant, std::string(dds::kControl.name), {"learner"}),
      summary_publisher(participant),
      peers(participant, "replay", incarnation, {"learner", "actor"},
            PeerTrackerOptions{1.5, options.process.peer_timeout_s}) {}

ReplayService::Session::Session(const config::RunConfig& cfg, const ReplayServiceOptions& options,
                                StopState& stop)
    : cfg_(cfg),
      options_(options),
      stop_(stop),
      start_(Clock::now()),
      incarnation_(NewIncarnation()),
      env_params_(EnvParams::FromConfig(cfg)),
      state_dim_(static_cast<size_t>(ObservationSize(env_params_))),
      limits_(LimitsOf(cfg, env_params_)),
      checkpoint_path_(options.process.out_dir.empty()
                           ? std::string()
                           : options.process.out_dir + "/replay-checkpoint.pb"),
      ledger_(replay::StreamLedgerOptions{cfg.replay().max_stream_gap()}) {}

Status ReplayService::Session::Restore() {
  if (checkpoint_path_.empty()) return Status::Error("--resume needs --out DIR");
  model::ReplayServiceCheckpoint checkpoint;
  auto used = ReadNewestCheckpoint(checkpoint_path_, kCheckpointKind, &checkpoint);
  if (!used.ok()) return Status::Error("cannot resume: " + used.status().message());
  auto snapshot = replay::FromProto(checkpoint.table());
  Status restored = snapshot.ok() ? table_->Restore(*snapshot) : snapshot.status();
  if (!restored.ok()) {
    return Status::Error("cannot resume from " + *used + ": " + restored.message());
  }
  replay::StreamLedger::State streams;
  for (const auto& [key, stream] : checkpoint.streams()) {
    streams[key] = {stream.next_sequence(), stream.next_transition(), stream.received()};
  }
  {
    MutexLock lock(summary_mutex_);
    summary_ = checkpoint.summary();
    ledger_.Restore(streams);
  }
  received_ = checkpoint.summary().transitions_received();
  served_ = checkpoint.served();
  resumes_ = checkpoint.resumes() + 1;
  spdlog::info("replay: resumed from {}: {} items, {} stored, {} batches served", *used,
               table_->size(), received_.load(), served_.load());
  return Status::Ok();
}

Status ReplayService::Session::WriteCheckpoint() {
  if (checkpoint_path_.empty()) return Status::Ok();
  model::ReplayServiceCheckpoint checkpoint;
  replay::ToProto(table_->Snapshot(), checkpoint.mutable_table());
  {
    MutexLock lock(summary_mutex_);
    *checkpoint.mutable_summary() = summary_;
    checkpoint.mutable_summary()->set_transitions_received(received_);
    for (const auto& [key, position] : ledger_.state()) {
      model::ActorStreamState& stream = (*checkpoint.mutable_streams())[key];
      stream.set_next_sequence(position.next_sequence);
      stream.set_next_transition(position.next_transition);
      stream.set_received(position.received);
    }
  }
  checkpoint.set_served(served_);
  checkpoint.set_resumes(resumes_);
  return airdrop::WriteCheckpoint(checkpoint_path_, kCheckpointKind, checkpoint);
}

void ReplayService::Session::CheckpointNow(const char* why) {
  const auto t0 = Clock::now();
  if (Status s = WriteCheckpoint(); !s.ok()) {
    spdlog::error("replay: checkpoint ({}) failed: {}", why, s.message());
    failed_ = true;
    return;
  }
  spdlog::debug("replay: checkpoint ({}) in {:.1f} ms", why,
                std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  next_checkpoint_ = Clock::now() + CheckpointPeriod();
}

Clock::duration ReplayService::Session::CheckpointPeriod() const {
  // At most once per look at the peers (as often as a period of 0 gives).
  return std::max<Clock::duration>(
      std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(cfg_.schedule().checkpoint_period_s())),
      kPeerPollPeriod);
}

void ReplayService::Session::PublishStatus() {
  MutexLock lock(summary_mutex_);
  st_.uptime_s(Elapsed());
  st_.transitions_received(received_);
  st_.transitions_dropped(summary_.transitions_dropped());
  st_.batches_rejected(summary_.batches_rejected());
  st_.table_size(table_->size());
  st_.samples_served(served_);
  st_.queue_depth(0);
  st_.rate(Elapsed() > 0 ? static_cast<double>(received_) / Elapsed() : 0.0);
  st_.note(last_note_);
  (void)dds_->status.Write(st_);
}

// The stream positions of every stream seen by this incarnation, newest
// MAX_STREAMS, to the actors (flow control: they keep at most a window of
// unacknowledged batches and re-send those).
void ReplayService::Session::PublishAcks() {
  std::vector<uint64_t> producers, next;
  {
    MutexLock lock(summary_mutex_);
    for (const replay::StreamAck& ack : ledger_.Acks(msg::MAX_STREAMS)) {
      producers.push_back(ack.producer_incarnation);
      next.push_back(ack.next_transition);
    }
  }
  ack_.producer_incarnations(std::move(producers));
  ack_.next(std::move(next));
  (void)dds_->acks.Write(ack_);  // KEEP_LAST: never blocks
  last_ack_ = Clock::now();
  ack_dirty_ = false;
}

void ReplayService::Session::Ingest(const std::stop_token& drain) {
  dds::TransitionReader& transitions = dds_->transitions;
  // The drain starts at once, not at the end of the wait in progress.
  std::stop_callback wake(drain, [&transitions] { transitions.Wake(); });
  replay::ReplayTable& table = *table_;
  msg::TransitionBatch b;
  ParticipantKey sender;
  // Batches taken from DDS but not stored yet. The DDS reader's queue is
  // short (payloads preallocated at the IDL bound); while the rate limiter
  // holds a batch back, the others wait here instead, so a full reader
  // never makes Fast DDS refuse and re-send them (with 8 actors, that repair
  // traffic cost more CPU than the training). Unacknowledged, they
  // stay in their actors' windows.
  std::deque<std::pair<msg::TransitionBatch, ParticipantKey>> pending;
  size_t pending_transitions = 0;
  constexpr size_t kMaxPendingTransitions = size_t{1} << 18;
  auto pull = [&] {
    while (pending_transitions < kMaxPendingTransitions) {
      pending.emplace_back();
      if (!transitions.TakeNext(pending.back().first, &pending.back().second)) {
        pending.pop_back();
        break;
      }
      pending_transitions += pending.back().first.rewards().size();
    }
  };
  auto last_data = Clock::now(), drain_deadline = Clock::now();
  bool drain_started = false;
  while (true) {
    const bool draining = drain.stop_requested();
    if (draining && !drain_started) {
      drain_started = true;
      last_data = Clock::now();  // the drain's quiet time counts from its start
      drain_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(options_.drain_max_s));
    }
    if (draining) {
      // Quiet means no data from the run's actors (others may go on writing
      // forever); and the drain never outlasts drain_max_s.
      const double idle = std::chrono::duration<double>(Clock::now() - last_data).count();
      if (pending.empty() && (idle > options_.drain_idle_s || Clock::now() > drain_deadline)) break;
    }
    // Acks: at once when the queue is empty, else at least every 2 ms; and
    // every 100 ms anyway (a lost one is repaired soon).
    if ((ack_dirty_ || Clock::now() - last_ack_ > std::chrono::milliseconds(100)) &&
        ((pending.empty() && !transitions.Wait(std::chrono::nanoseconds(0))) ||
         Clock::now() - last_ack_ > std::chrono::milliseconds(2))) {
      PublishAcks();
    }
    if (pending.empty()) {
      if (!transitions.Wait(std::chrono::milliseconds(20))) continue;
      pull();
      if (pending.empty()) continue;
    }
    b = std::move(pending.front().first);
    sender = pending.front().second;
    pending_transitions -= b.rewards().size();
    pending.pop_front();
    // The publication's identity first: only the run's actors, each writing
    // under its own name and incarnation.
    const RunClaims* claims = dds_->transitions_gate.Admit(sender);
    if (claims == nullptr) continue;
    if (b.actor_id() != claims->process || b.incarnation() != claims->incarnation) {
      dds_->transitions_gate.Ignore(sender,
                                    "batch names another actor or incarnation than its sender");
      continue;
    }
    last_data = Clock::now();
    const replay::BatchContent content = ContentOf(b);
    const replay::BatchCheck shape = replay::CheckBatchShape(content, limits_);
    const replay::BatchHeader header{b.actor_id(), b.incarnation(), b.sequence_number(),
                                     b.first_transition(),
                                     replay::TransitionsClaimed(content, shape)};
    const size_t n = header.count;
    const std::string stream_key = replay::StreamLedger::StreamKey(b.actor_id(), b.incarnation());
    replay::StreamVerdict verdict;
    {
      MutexLock lock(summary_mutex_);
      verdict = ledger_.Admit(header);
      if (verdict.code == replay::StreamVerdict::Code::kDuplicate) {
        ack_dirty_ = true;  // acknowledged again
        continue;
      }
      if (verdict.rejected()) {
        // Not counted as a drop: the stream does not move.
        const std::string reason = replay::VerdictText(verdict.code);
        (*summary_.mutable_rejected_by_reason())[RejectionKey(reason)] += 1;
        summary_.set_batches_rejected(summary_.batches_rejected() + 1);
        last_note_ = b.actor_id() + ": batch " + reason;
        spdlog::warn(
            "replay: rejected batch {} of {}: starts at transition {}, the stream expects {} "
            "({})",
            b.sequence_number(), stream_key, b.first_transition(), verdict.expected, reason);
        continue;
      }
    }
    const replay::TransitionBatchView view{n,
                                           state_dim_,
                                           1,
                                           b.states().data(),
                                           b.actions().data(),
                                           b.rewards().data(),
                                           b.next_states().data(),
                                           b.terminals().data()};
    const replay::BatchCheck checked =
        shape.ok() ? replay::CheckBatchContent(content, limits_) : shape;
    bool stored = checked.ok();
    // If rejected for its content: the report key and the message.
    std::string reject_key = checked.key, reject_message = checked.message();
    if (stored) {
      const float* prio = b.priorities().empty() ? nullptr : b.priorities().data();
      // Insert in chunks of at most one learner batch, so a message of any
      // size fits the limiter's window. The limiter holds each chunk (and so
      // the stream) back until the learner has consumed enough; once the
      // drain starts nothing consumes, and accepted data is stored anyway.
      const size_t chunk = static_cast<size_t>(cfg_.replay().batch_size());
      Status inserted = Status::Ok();
      for (size_t off = 0; inserted.ok() && off < n; off += chunk) {
        const size_t c = std::min(chunk, n - off);
        const replay::TransitionBatchView part{c,
                                               state_dim_,
                                               1,
                                               view.states + off * state_dim_,
                                               view.actions + off,
                                               view.rewards + off,
                                               view.next_states + off * state_dim_,
                                               view.terminals + off};
        while (!drain.stop_requested() &&
               !table.WaitUntilCanInsert(c, std::chrono::milliseconds(2))) {
          pull();
        }
        inserted = table.Insert(part, prio ? prio + off : nullptr);
      }
      if (!inserted.ok()) {
        // The table validates what the checks above already did.
        stored = false;
        reject_key = "refused by the table";
        reject_message = inserted.message();
      }
    }
    MutexLock lock(summary_mutex_);
    if (verdict.lost > 0) {
      // What the actor sent to the earlier replay incarnation after its last
      // checkpoint.
      spdlog::warn(
          "replay: {} transitions of {} lost with a replay restart (batch {} starts at {}, the "
          "checkpoint holds {})",
          verdict.lost, stream_key, b.sequence_number(), b.first_transition(), verdict.expected);
      CountDropped(&summary_, replay::kLostWithRestart, verdict.lost);
    }
    // A batch rejected for its content arrived, so it advances the stream
    // too (and is acknowledged: re-sending it would not help).
    ledger_.Record(
        header, stored ? replay::BatchOutcome::kStored : replay::BatchOutcome::kRejectedForContent);
    ack_dirty_ = true;
    if (stored) {
      received_ += n;
    } else {
      summary_.set_batches_rejected(summary_.batches_rejected() + 1);
      CountDropped(&summary_, "rejected: " + reject_key, n);
      (*summary_.mutable_rejected_by_reason())[RejectionKey(reject_key)] += 1;
      last_note_ = b.actor_id() + ": " + reject_message;
      spdlog::warn("replay: rejected batch {} from {}: {}", b.sequence_number(), b.actor_id(),
                   reject_message);
    }
    last_receive_ns_ = static_cast<uint64_t>(Elapsed() * 1e9);
  }
  PublishAcks();
}

void ReplayService::Session::Serve(const std::stop_token& stop) {
  dds::SampleRequestReader& requests = dds_->requests;
  dds::SampleBatchWriter& batches = dds_->batches;
  replay::ReplayTable& table = *table_;
  std::stop_callback wake(stop, [&requests] { requests.Wake(); });
  msg::SampleRequest request;
  msg::PriorityUpdate update;
  msg::SampleBatch out;
  replay::SampledBatch sampled;
  ParticipantKey sender;
  Rng rng(cfg_.seed(), 0x5EB7E);
  bool have_request = false;
  while (!stop.stop_requested()) {
    while (dds_->priorities.TakeNext(update, &sender)) {
      if (dds_->priorities_gate.Admit(sender) == nullptr) continue;
      Status s = update.keys().size() == update.abs_td_errors().size()
                     ? table.UpdatePriorities(update.keys(), update.abs_td_errors())
                     : Status::Error("keys and errors differ in length");
      if (!s.ok()) {
        MutexLock lock(summary_mutex_);
        summary_.set_priority_updates_rejected(summary_.priority_updates_rejected() + 1);
        last_note_ = "priority update: " + s.message();
        spdlog::warn("replay: rejected priority update {}: {}", update.request_id(), s.message());
      }
    }
    if (!have_request) {
      if (requests.Wait(std::chrono::milliseconds(20))) {  // woken by a request or the stop
        have_request = requests.TakeNext(request, &sender);
      }
      if (!have_request) continue;
      if (dds_->requests_gate.Admit(sender) == nullptr) {
        have_request = false;
        continue;
      }
      if (request.batch_size() == 0 ||
          request.batch_size() > static_cast<uint32_t>(table.capacity())) {
        spdlog::warn("replay: ignoring sample request {} with batch size {}", request.request_id(),
                     request.batch_size());
        have_request = false;
        continue;
      }
    }
    if (!table.WaitUntilCanSample(request.batch_size(), std::chrono::milliseconds(5))) continue;
    // As many minibatches as asked for and the rate limiter allows now (at
    // least this first one): fewer, larger messages. Each is its own sample
    // call, so the schedule (samples per insert) stays exact.
    const uint32_t wanted = std::clamp<uint32_t>(
        request.minibatches(), 1, std::max<uint32_t>(1, msg::MAX_BATCH / request.batch_size()));
    const double beta =
        replay::BetaAt(cfg_.replay().beta0(), cfg_.replay().beta_increment(), served_.load());
    uint32_t minibatches = 0;
    for (auto* v :
         {&out.states(), &out.actions(), &out.rewards(), &out.next_states(), &out.weights()}) {
      v->clear();
    }
    out.keys().clear();
    out.terminals().clear();
    while (minibatches < wanted &&
           (minibatches == 0 ||
            table.WaitUntilCanSample(request.batch_size(), std::chrono::nanoseconds(0)))) {
      const double minibatch_beta =
          replay::BetaAt(cfg_.replay().beta0(), cfg_.replay().beta_increment(), served_.load());
      if (Status s = table.Sample(request.batch_size(), minibatch_beta, rng, &sampled); !s.ok()) {
        break;
      }
      out.keys().insert(out.keys().end(), sampled.keys.begin(), sampled.keys.end());
      out.states().insert(out.states().end(), sampled.states.begin(), sampled.states.end());
      out.actions().insert(out.actions().end(), sampled.actions.begin(), sampled.actions.end());
      out.rewards().insert(out.rewards().end(), sampled.rewards.begin(), sampled.rewards.end());
      out.next_states().insert(out.next_states().end(), sampled.next_states.begin(),
                               sampled.next_states.end());
      out.terminals().insert(out.terminals().end(), sampled.terminals.begin(),
                             sampled.terminals.end());
      out.weights().insert(out.weights().end(), sampled.importance_weights.begin(),
                           sampled.importance_weights.end());
      ++minibatches;
      ++served_;
    }
    if (minibatches == 0) continue;
    out.request_id(request.request_id());
    out.state_dim(static_cast<uint32_t>(state_dim_));
    out.minibatches(minibatches);
    out.count(static_cast<uint32_t>(out.rewards().size()));
    out.beta(beta);
    // A learner's reader can match this writer before this writer has
    // matched it (discovery is not symmetric); a sample written then would
    // reach no one, so wait for the writer-side match.
    while (batches.MatchedSubscriptions() == 0 && !stop.stop_requested()) {
      batches.WaitForMatch(1, std::chrono::milliseconds(20));
    }
    // Lossless: a refused write (the learner's reader is full) is retried
    // with backoff until it is taken or the service stops.
    (void)RetryWithBackoff([&] { return batches.Write(out); }, [] { return true; }, stop);
    have_request = false;
  }
}

void ReplayService::Session::TakeControl(const std::stop_token& stop) {
  dds::ControlReader& control = dds_->control;
  std::stop_callback wake(stop, [&control] { control.Wake(); });
  msg::Control message;
  ParticipantKey sender;
  while (!stop.stop_requested()) {
    // Woken by a command or the stop; the timeout is only a backstop.
    if (!control.Wait(std::chrono::seconds(1))) continue;
    while (control.TakeNext(message, &sender)) {
      if (dds_->control_gate.Admit(sender) == nullptr) continue;  // only the run's learner
      if (message.command() == msg::CONTROL_STOP) {
        stop_.Notify([&] { learner_stop_ = true; });
      } else if (message.command() == msg::CONTROL_CHECKPOINT) {
        // The learner checkpoints at its own schedule and asks the replay to
        // do the same, so that both halves of a resumed run are close in
        // time.
        stop_.Notify([&] { checkpoint_requested_ = true; });
      }
    }
  }
}

void ReplayService::Session::Supervise() {
  dds::PeerWatch& peers = dds_->peers;
  auto next_status = Clock::now();
  next_checkpoint_ = Clock::now() + CheckpointPeriod();
  while (!learner_stop_ && !failed_ && !stop_.stopped() && !peers.gave_up() &&
         !peers.rejoin_needed()) {
    // Until a command, stop() or the next duty.
    const auto wake_at = std::min({Clock::now() + kPeerPollPeriod, next_status, next_checkpoint_});
    stop_.WaitUntil(wake_at, [&] { return learner_stop_ || checkpoint_requested_; });
    if (learner_stop_) break;
    if (checkpoint_requested_.exchange(false)) CheckpointNow("learner's request");
    peers.Poll();
    if (Clock::now() >= next_status) {
      PublishStatus();
      next_status = Clock::now() + kStatusPeriod;
    }
    if (Clock::now() >= next_checkpoint_) CheckpointNow("periodic");
  }
  spdlog::info("replay: stopping ({}); draining transitions in flight",
               learner_stop_           ? "learner stop"
               : failed_               ? "checkpoint failed"
               : peers.gave_up()       ? "peer timeout"
               : peers.rejoin_needed() ? "paused longer than the lease: rejoining"
                                       : "signal");
}

int ReplayService::Session::Finish() {
  dds::PeerWatch& peers = dds_->peers;
  table_->Close();
  {
    MutexLock lock(summary_mutex_);
    summary_.set_wall_seconds(Elapsed());
    summary_.set_transitions_received(received_);
    summary_.set_samples_served(served_);
    summary_.set_stale_priority_updates(table_->stale_updates());
    FillCpuTimes(&summary_);
  }
  PublishStatus();
  uint64_t duplicates = 0;
  {
    MutexLock lock(summary_mutex_);
    for (const auto& [key, stream] : ledger_.state()) {
      (*summary_.mutable_received_by_incarnation())[key] = stream.received;
      (*summary_.mutable_seen_by_incarnation())[key] = stream.next_transition;
    }
    duplicates = ledger_.count(replay::StreamVerdict::Code::kDuplicate);
    for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
             &dds_->transitions_gate, &dds_->requests_gate, &dds_->priorities_gate,
             &dds_->control_gate, &peers.gate()}) {
      dds::AddIgnored(*gate, summary_.mutable_ignored_by_reason());
    }
  }
  if (!failed_) CheckpointNow("stop");
  model::ProcessSummary summary;
  {
    MutexLock lock(summary_mutex_);
    summary = summary_;
  }
  if (!options_.process.out_dir.empty()) {
    if (Status s = WriteSummaryJson(options_.process.out_dir + "/replay.json", summary); !s.ok()) {
      spdlog::error("replay: {}", s.message());
      return 1;
    }
  }
  // For the learner's host, which writes report.json (common/dds/summaries.h).
  (void)dds_->summary_publisher.Publish(summary, std::chrono::seconds(2));
  spdlog::info(
      "replay: stored {} transitions, dropped {}, served {} batches, ignored {} re-sent batches",
      received_.load(), summary.transitions_dropped(), served_.load(), duplicates);
  if (failed_) return 1;
  if (peers.rejoin_needed() && !learner_stop_) return dds::kRejoinExitCode;
  if (peers.gave_up()) {
    spdlog::error("replay: {}", peers.give_up_message());
    return 4;
  }
  return learner_stop_ ? 0 : 130;
}

int ReplayService::Session::Run() {
  auto table = replay::MakeReplayTable(cfg_, static_cast<int>(state_dim_));
  if (!table.ok()) {
    spdlog::error("replay: {}", table.status().message());
    return 2;
  }
  table_ = std::move(table.value());
  if (options_.process.resume) {
    if (Status s = Restore(); !s.ok()) {
      spdlog::error("replay: {}", s.message());
      return 2;
    }
  }
  {
    MutexLock lock(summary_mutex_);
    summary_.set_process("replay");
    summary_.set_role("replay");
    summary_.set_incarnation(incarnation_);
    summary_.set_resumes(resumes_);
  }
  ack_.stream(1);
  ack_.consumer_incarnation(incarnation_);
  st_.process("replay");
  st_.role("replay");
  st_.incarnation(incarnation_);

  dds_.emplace(options_, incarnation_);
  spdlog::info("replay: run {} (DDS partition {}){}", options_.process.run_id,
               dds::RunPartition(options_.process.run_id),
               dds_->participant.secure() ? ", DDS Security on" : "");
  ingest_ = std::jthread([this](const std::stop_token& drain) { Ingest(drain); });
  serve_ = std::jthread([this](const std::stop_token& stop) { Serve(stop); });
  control_ = std::jthread([this](const std::stop_token& stop) { TakeControl(stop); });
  Supervise();
  // Serving stops and the drain starts at once; the drain ends by itself
  // (quiet for drain_idle_s, or drain_max_s).
  serve_.request_stop();
  ingest_.request_stop();
  control_.request_stop();
  serve_.join();
  control_.join();
  ingest_.join();
  return Finish();
}

ReplayService::ReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options)
    : cfg_(cfg), options_(options) {}

ReplayService::~ReplayService() = default;

int ReplayService::run() {
  try {
    Session session(cfg_, options_, stop_);
    return session.Run();
  } catch (const std::exception& e) {
    spdlog::error("replay: {}", e.what());
    return 1;
  }
}

}  // namespace airdrop
