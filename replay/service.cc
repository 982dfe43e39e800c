#include "replay/service.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "common/backoff.h"
#include "common/checkpoint_file.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
#include "common/incarnation.h"
#include "common/process_summary.h"
#include "common/proto/replay_service.pb.h"
#include "common/random.h"
#include "common/shutdown.h"
#include "common/uav_env.h"
#include "replay/beta_schedule.h"
#include "replay/table_checkpoint.h"
#include "replay/table_config.h"

namespace airdrop {

namespace {
using Clock = std::chrono::steady_clock;
constexpr uint32_t kStopCommand = 1;
constexpr uint32_t kCheckpointCommand = 2;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
constexpr const char* kCheckpointKind = "replay";

// Checks the shape of a batch from the wire; values are checked by the table.
Status CheckBatchShape(const msg::TransitionBatch& b, const config::RunConfig& cfg,
                       size_t state_dim) {
  if (b.task() != static_cast<uint8_t>(cfg.task())) {
    return Status::Error("unknown or wrong task " + std::to_string(b.task()));
  }
  const size_t max_batch = static_cast<size_t>(cfg.replay().max_batch_transitions());
  if (b.count() > max_batch || b.rewards().size() > max_batch) {
    return Status::Error("batch larger than replay.max_batch_transitions: " +
                         std::to_string(std::max<size_t>(b.count(), b.rewards().size())) + " > " +
                         std::to_string(max_batch) + " transitions");
  }
  if (b.state_dim() != state_dim) {
    return Status::Error("state_dim " + std::to_string(b.state_dim()) +
                         " != " + std::to_string(state_dim));
  }
  const size_t n = b.count();
  if (n == 0) return Status::Error("empty batch");
  if (b.states().size() != n * state_dim || b.next_states().size() != n * state_dim ||
      b.actions().size() != n || b.rewards().size() != n || b.terminals().size() != n) {
    return Status::Error("array lengths do not match count " + std::to_string(n));
  }
  if (!b.priorities().empty() && b.priorities().size() != n) {
    return Status::Error("priorities length does not match count");
  }
  for (uint8_t t : b.terminals()) {
    if (t > 1) return Status::Error("terminal flag not 0/1");
  }
  return Status::Ok();
}
// Rejects the whole batch if any value is not finite, before any part of
// it is stored (inserts are chunked below).
Status CheckBatchValues(const msg::TransitionBatch& b) {
  auto check = [](const std::vector<float>& v, const char* name) -> Status {
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        return Status::Error(std::string(name) + "[" + std::to_string(i) + "] is " +
                             (std::isnan(v[i]) ? "nan" : "inf"));
      }
    }
    return Status::Ok();
  };
  for (const Status& s : {check(b.states(), "states"), check(b.next_states(), "next_states"),
                          check(b.actions(), "actions"), check(b.rewards(), "rewards")}) {
    if (!s.ok()) return s;
  }
  for (size_t i = 0; i < b.priorities().size(); ++i) {
    if (!std::isfinite(b.priorities()[i]) || b.priorities()[i] < 0) {
      return Status::Error("priorities[" + std::to_string(i) +
                           "] is not a finite non-negative value");
    }
  }
  return Status::Ok();
}
// Rejects the whole batch if any value is outside what the task can produce
// (common/uav_env.h ValueBounds): observations, actions in [-1, 1], rewards
// within the bound implied by the reward configuration.
Status CheckBatchBounds(const msg::TransitionBatch& b, const ValueBounds& bounds) {
  const size_t dim = bounds.obs_lo.size();
  auto check_states = [&](const std::vector<float>& v, const char* name) -> Status {
    for (size_t i = 0; i < v.size(); ++i) {
      const size_t c = i % dim;
      if (v[i] < bounds.obs_lo[c] || v[i] > bounds.obs_hi[c]) {
        return Status::Error("state outside the observation bounds: " + std::string(name) +
                             " component " + std::to_string(c) + " = " + std::to_string(v[i]) +
                             " not in [" + std::to_string(bounds.obs_lo[c]) + ", " +
                             std::to_string(bounds.obs_hi[c]) + "]");
      }
    }
    return Status::Ok();
  };
  if (Status s = check_states(b.states(), "states"); !s.ok()) return s;
  if (Status s = check_states(b.next_states(), "next_states"); !s.ok()) return s;
  for (float a : b.actions()) {
    if (a < -1.0f || a > 1.0f) return Status::Error("action outside [-1, 1]: " + std::to_string(a));
  }
  for (float r : b.rewards()) {
    if (r < bounds.reward_lo || r > bounds.reward_hi) {
      return Status::Error("reward outside the bound of the reward configuration: " +
                           std::to_string(r) + " not in [" + std::to_string(bounds.reward_lo) +
                           ", " + std::to_string(bounds.reward_hi) + "]");
    }
  }
  return Status::Ok();
}
// A rejection's reason as a report key: the message up to its first ':'
// (the bounds' messages put the varying numbers after it), at most 60
// characters, so that reasons group.
std::string ReasonKey(const std::string& message) {
  return message.substr(0, std::min<size_t>(message.find(':'), 60));
}
uint64_t IncarnationOfKey(const std::string& key) {
  const size_t slash = key.rfind('/');
  return slash == std::string::npos ? 0 : std::strtoull(key.c_str() + slash + 1, nullptr, 16);
}
}  // namespace

int RunReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options) {
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const uint64_t incarnation = NewIncarnation();
  const EnvParams env_params = EnvParams::FromConfig(cfg);
  const size_t state_dim = static_cast<size_t>(env_params.obs_dim());
  const ValueBounds bounds = ValueBoundsOf(env_params);
  auto table_or = replay::MakeReplayTable(cfg, static_cast<int>(state_dim));
  if (!table_or.ok()) {
    spdlog::error("replay: {}", table_or.status().message());
    return 2;
  }
  replay::ReplayTable& table = *table_or.value();
  const std::string checkpoint_path =
      options.out_dir.empty() ? std::string() : options.out_dir + "/replay-checkpoint.pb";

  std::mutex summary_mutex;
  model::ProcessSummary summary;  // GUARDED_BY(summary_mutex)
  // Per actor incarnation ("actor-1/<hex>"); GUARDED_BY(summary_mutex).
  std::map<std::string, model::ActorStreamState> streams;
  std::atomic<uint64_t> received{0}, served{0}, last_receive_ns{0}, duplicates{0};
  uint64_t resumes = 0;
  if (options.resume) {
    if (checkpoint_path.empty()) {
      spdlog::error("replay: --resume needs --out DIR");
      return 2;
    }
    model::ReplayServiceCheckpoint checkpoint;
    auto used = ReadNewestCheckpoint(checkpoint_path, kCheckpointKind, &checkpoint);
    if (!used.ok()) {
      spdlog::error("replay: cannot resume: {}", used.status().message());
      return 2;
    }
    auto snapshot = replay::FromProto(checkpoint.table());
    Status restored = snapshot.ok() ? table.Restore(*snapshot) : snapshot.status();
    if (!restored.ok()) {
      spdlog::error("replay: cannot resume from {}: {}", *used, restored.message());
      return 2;
    }
    summary = checkpoint.summary();
    for (const auto& [key, stream] : checkpoint.streams()) streams[key] = stream;
    received = summary.transitions_received();
    served = checkpoint.served();
    resumes = checkpoint.resumes() + 1;
    spdlog::info("replay: resumed from {}: {} items, {} stored, {} batches served", *used,
                 table.size(), received.load(), served.load());
  }
  summary.set_process("replay");
  summary.set_role("replay");
  summary.set_incarnation(incarnation);
  summary.set_resumes(resumes);
  // Writes the table and the service's counters; consistent enough: the
  // table snapshot is atomic, the counters are read under summary_mutex.
  auto write_checkpoint = [&]() -> Status {
    if (checkpoint_path.empty()) return Status::Ok();
    model::ReplayServiceCheckpoint checkpoint;
    replay::ToProto(table.Snapshot(), checkpoint.mutable_table());
    {
      std::lock_guard<std::mutex> lock(summary_mutex);
      *checkpoint.mutable_summary() = summary;
      checkpoint.mutable_summary()->set_transitions_received(received);
      for (const auto& [key, stream] : streams) (*checkpoint.mutable_streams())[key] = stream;
    }
    checkpoint.set_served(served);
    checkpoint.set_resumes(resumes);
    return WriteCheckpoint(checkpoint_path, kCheckpointKind, checkpoint);
  };
  try {
    dds::Participant participant(
        options.domain, "replay",
        dds::MemberOptions(options.qos_file, options.run_id, "replay", "replay", incarnation,
                           options.secure, options.security_dir, options.network));
    dds::TransitionReader transitions(participant, dds::kTransitions);
    dds::SampleRequestReader requests(participant, dds::kSampleRequests);
    dds::SampleBatchWriter batches(participant, dds::kSampleBatches);
    dds::PriorityUpdateReader priorities(participant, dds::kPriorityUpdates);
    dds::ControlReader control(participant, dds::kControl.name, dds::kControlReaderProfile);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::AckWriter acks(participant, dds::kAcks);
    // Who may write what: transitions come from the run's actors only;
    // requests, priorities and control from its learner only.
    dds::SampleGate transitions_gate(participant, std::string(dds::kTransitions.name), {"actor"});
    dds::SampleGate requests_gate(participant, std::string(dds::kSampleRequests.name), {"learner"});
    dds::SampleGate priorities_gate(participant, std::string(dds::kPriorityUpdates.name),
                                    {"learner"});
    dds::SampleGate control_gate(participant, std::string(dds::kControl.name), {"learner"});
    spdlog::info("replay: run {} (DDS partition {}){}", options.run_id,
                 dds::RunPartition(options.run_id),
                 participant.secure() ? ", DDS Security on" : "");
    dds::SummaryPublisher summary_publisher(participant);
    dds::PeerWatch peers(participant, "replay", incarnation, {"learner", "actor"},
                         PeerTrackerOptions{1.5, options.peer_timeout_s});

    std::atomic<bool> stop_serving{false}, draining{false}, ingest_done{false};
    std::string last_note;  // GUARDED_BY(summary_mutex)

    // Streams this replay incarnation has taken a batch of: the first batch
    // of a stream after a restart may skip ahead (data lost with the
    // restart); after that, batches come in order (an actor re-sends what
    // the acks do not cover, so a gap is never legitimate).
    std::set<std::string> synced;  // ingest thread only
    msg::StreamAck ack;
    ack.stream(1);
    ack.consumer_incarnation(incarnation);
    auto last_ack = Clock::now();
    bool ack_dirty = false;
    // The stream positions of every stream seen by this incarnation, newest
    // MAX_STREAMS, to the actors (flow control: they keep at most a window
    // of unacknowledged batches and re-send those).
    auto publish_acks = [&] {
      std::vector<uint64_t> producers, next;
      {
        std::lock_guard<std::mutex> lock(summary_mutex);
        for (const std::string& key : synced) {
          const auto it = streams.find(key);
          if (it == streams.end()) continue;
          producers.push_back(IncarnationOfKey(key));
          next.push_back(it->second.next_transition());
          if (producers.size() >= msg::MAX_STREAMS) break;
        }
      }
      ack.producer_incarnations(std::move(producers));
      ack.next(std::move(next));
      (void)acks.Write(ack);  // KEEP_LAST: never blocks
      last_ack = Clock::now();
      ack_dirty = false;
    };
    std::thread ingest([&] {
      msg::TransitionBatch b;
      ParticipantKey sender;
      // Batches taken from DDS but not stored yet. The DDS reader's queue is
      // short (payloads preallocated at the IDL bound); while the rate
      // limiter holds a batch back, the others wait here instead, so a
      // full reader never makes Fast DDS refuse and re-send them (with 8
      // actors, that repair traffic cost more CPU than the training, Step
      // 6). Unacknowledged, they stay in their actors' windows.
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
        if (draining && !drain_started) {
          drain_started = true;
          last_data = Clock::now();  // the drain's quiet time counts from its start
          drain_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(options.drain_max_s));
        }
        if (draining) {
          // Quiet means no data from the run's actors (others may go on
          // writing forever); and the drain never outlasts drain_max_s.
          const double idle = std::chrono::duration<double>(Clock::now() - last_data).count();
          if (pending.empty() && (idle > options.drain_idle_s || Clock::now() > drain_deadline))
            break;
        }
        // Acks: at once when the queue is empty, else at least every 2 ms;
        // and every 100 ms anyway (a lost one is repaired soon).
        if ((ack_dirty || Clock::now() - last_ack > std::chrono::milliseconds(100)) &&
            ((pending.empty() && !transitions.Wait(std::chrono::nanoseconds(0))) ||
             Clock::now() - last_ack > std::chrono::milliseconds(2))) {
          publish_acks();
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
        // The publication's identity first: only the run's actors, each
        // writing under its own name and incarnation.
        const RunClaims* claims = transitions_gate.Admit(sender);
        if (claims == nullptr) continue;
        if (b.actor_id() != claims->process || b.incarnation() != claims->incarnation) {
          transitions_gate.Ignore(sender,
                                  "batch names another actor or incarnation than its sender");
          continue;
        }
        last_data = Clock::now();
        // A malformed batch claims no more transitions than it carries.
        Status shape = CheckBatchShape(b, cfg, state_dim);
        const size_t n = shape.ok() ? b.count() : std::min<size_t>(b.count(), b.rewards().size());
        const std::string stream_key = b.actor_id() + "/" + IncarnationHex(b.incarnation());
        {
          std::lock_guard<std::mutex> lock(summary_mutex);
          const auto it = streams.find(stream_key);
          const uint64_t next = it == streams.end() ? 0 : it->second.next_transition();
          std::string out_of_sequence;
          if (b.first_transition() + n <= next && it != streams.end()) {
            // An actor re-sends the batches not acknowledged yet when this
            // replay comes back or restarts; those it already holds are
            // ignored (and acknowledged again).
            ++duplicates;
            synced.insert(stream_key);
            ack_dirty = true;
            continue;
          }
          if (b.first_transition() < next) {
            out_of_sequence = "overlaps what the stream holds";
          } else if (b.first_transition() > next) {
            const bool first_after_restart = synced.count(stream_key) == 0 && resumes > 0;
            if (!first_after_restart) {
              out_of_sequence = "far from the stream's expected next transition";
            } else if (static_cast<double>(b.first_transition() - next) >
                       cfg.replay().max_stream_gap()) {
              out_of_sequence = "farther than replay.max_stream_gap from the stream's checkpoint";
            }
          }
          if (!out_of_sequence.empty()) {
            // Not data of the stream: rejected, not counted as a drop, and
            // the stream does not move.
            (*summary.mutable_rejected_by_reason())[std::string(dds::kTransitions.name) + ": " +
                                                    out_of_sequence] += 1;
            summary.set_batches_rejected(summary.batches_rejected() + 1);
            last_note = b.actor_id() + ": batch " + out_of_sequence;
            spdlog::warn(
                "replay: rejected batch {} of {}: starts at transition {}, the stream expects {} "
                "({})",
                b.sequence_number(), stream_key, b.first_transition(), next, out_of_sequence);
            continue;
          }
        }
        const replay::TransitionBatchView view{n,
                                               state_dim,
                                               1,
                                               b.states().data(),
                                               b.actions().data(),
                                               b.rewards().data(),
                                               b.next_states().data(),
                                               b.terminals().data()};
        Status stored = shape.ok() ? CheckBatchValues(b) : shape;
        if (stored.ok()) stored = CheckBatchBounds(b, bounds);
        if (stored.ok()) {
          const float* prio = b.priorities().empty() ? nullptr : b.priorities().data();
          // Insert in chunks of at most one learner batch, so a message of
          // any size fits the limiter's window. The limiter holds each chunk
          // (and so the stream) back until the learner has consumed enough;
          // after stop nothing consumes, and accepted data is stored anyway.
          const size_t chunk = static_cast<size_t>(cfg.replay().batch_size());
          for (size_t off = 0; stored.ok() && off < n; off += chunk) {
            const size_t c = std::min(chunk, n - off);
            const replay::TransitionBatchView part{c,
                                                   state_dim,
                                                   1,
                                                   view.states + off * state_dim,
                                                   view.actions + off,
                                                   view.rewards + off,
                                                   view.next_states + off * state_dim,
                                                   view.terminals + off};
            while (!draining && !Shutdown::Requested() &&
                   !table.WaitUntilCanInsert(c, std::chrono::milliseconds(2))) {
              pull();
            }
            stored = table.Insert(part, prio ? prio + off : nullptr);
          }
        }
        std::lock_guard<std::mutex> lock(summary_mutex);
        model::ActorStreamState& stream = streams[stream_key];
        if (b.first_transition() > stream.next_transition()) {
          // Only the first batch of a stream after a restart gets here: what
          // the actor sent to the earlier replay incarnation after its last
          // checkpoint.
          spdlog::warn(
              "replay: {} transitions of {} lost with a replay restart (batch {} starts at {}, the "
              "checkpoint holds {})",
              b.first_transition() - stream.next_transition(), stream_key, b.sequence_number(),
              b.first_transition(), stream.next_transition());
          CountDropped(&summary, "lost with a replay restart",
                       b.first_transition() - stream.next_transition());
        }
        synced.insert(stream_key);
        ack_dirty = true;
        // A rejected batch of a member arrived, so it advances the stream
        // too (and is acknowledged: re-sending it would not help).
        stream.set_next_sequence(std::max(stream.next_sequence(), b.sequence_number() + 1));
        stream.set_next_transition(
            std::max<uint64_t>(stream.next_transition(), b.first_transition() + n));
        if (stored.ok()) {
          received += n;
          stream.set_received(stream.received() + n);
        } else {
          summary.set_batches_rejected(summary.batches_rejected() + 1);
          CountDropped(&summary, "rejected: " + ReasonKey(stored.message()), n);
          (*summary.mutable_rejected_by_reason())[std::string(dds::kTransitions.name) + ": " +
                                                  ReasonKey(stored.message())] += 1;
          last_note = b.actor_id() + ": " + stored.message();
          spdlog::warn("replay: rejected batch {} from {}: {}", b.sequence_number(), b.actor_id(),
                       stored.message());
        }
        last_receive_ns = static_cast<uint64_t>(elapsed() * 1e9);
      }
      publish_acks();
      ingest_done = true;
    });

    std::thread serve([&] {
      msg::SampleRequest request;
      msg::PriorityUpdate update;
      msg::SampleBatch out;
      replay::SampledBatch sampled;
      ParticipantKey sender;
      Rng rng(cfg.seed(), 0x5EB7E);
      bool have_request = false;
      while (!stop_serving) {
        while (priorities.TakeNext(update, &sender)) {
          if (priorities_gate.Admit(sender) == nullptr) continue;
          Status s = update.keys().size() == update.abs_td_errors().size()
                         ? table.UpdatePriorities(update.keys(), update.abs_td_errors())
                         : Status::Error("keys and errors differ in length");
          if (!s.ok()) {
            std::lock_guard<std::mutex> lock(summary_mutex);
            summary.set_priority_updates_rejected(summary.priority_updates_rejected() + 1);
            last_note = "priority update: " + s.message();
            spdlog::warn("replay: rejected priority update {}: {}", update.request_id(),
                         s.message());
          }
        }
        if (!have_request) {
          if (requests.Wait(std::chrono::milliseconds(20)))
            have_request = requests.TakeNext(request, &sender);
          if (!have_request) continue;
          if (requests_gate.Admit(sender) == nullptr) {
            have_request = false;
            continue;
          }
          if (request.batch_size() == 0 ||
              request.batch_size() > static_cast<uint32_t>(table.capacity())) {
            spdlog::warn("replay: ignoring sample request {} with batch size {}",
                         request.request_id(), request.batch_size());
            have_request = false;
            continue;
          }
        }
        if (!table.WaitUntilCanSample(request.batch_size(), std::chrono::milliseconds(5))) continue;
        // As many minibatches as asked for and the rate limiter allows now
        // (at least this first one): fewer, larger messages. Each is its own
        // sample call, so the schedule (samples per insert) stays exact.
        const uint32_t wanted = std::clamp<uint32_t>(
            request.minibatches(), 1, std::max<uint32_t>(1, msg::MAX_BATCH / request.batch_size()));
        const double beta =
            replay::BetaAt(cfg.replay().beta0(), cfg.replay().beta_increment(), served.load());
        uint32_t minibatches = 0;
        for (auto* v :
             {&out.states(), &out.actions(), &out.rewards(), &out.next_states(), &out.weights()})
          v->clear();
        out.keys().clear();
        out.terminals().clear();
        while (minibatches < wanted &&
               (minibatches == 0 ||
                table.WaitUntilCanSample(request.batch_size(), std::chrono::nanoseconds(0)))) {
          const double minibatch_beta =
              replay::BetaAt(cfg.replay().beta0(), cfg.replay().beta_increment(), served.load());
          if (Status s = table.Sample(request.batch_size(), minibatch_beta, rng, &sampled); !s.ok())
            break;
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
          ++served;
        }
        if (minibatches == 0) continue;
        out.request_id(request.request_id());
        out.state_dim(static_cast<uint32_t>(state_dim));
        out.minibatches(minibatches);
        out.count(static_cast<uint32_t>(out.rewards().size()));
        out.beta(beta);
        // A learner's reader can match this writer before this writer has
        // matched it (discovery is not symmetric); a sample written then
        // would reach no one, so wait for the writer-side match.
        while (batches.MatchedSubscriptions() == 0 && !stop_serving) {
          batches.WaitForMatch(1, std::chrono::milliseconds(100));
        }
        Backoff backoff;
        while (!batches.Write(out) && !stop_serving) backoff.Wait();
        have_request = false;
      }
    });

    msg::ProcessStatus st;
    st.process("replay");
    st.role("replay");
    st.incarnation(incarnation);
    msg::Control control_msg;
    auto publish_status = [&] {
      std::lock_guard<std::mutex> lock(summary_mutex);
      st.uptime_s(elapsed());
      st.transitions_received(received);
      st.transitions_dropped(summary.transitions_dropped());
      st.batches_rejected(summary.batches_rejected());
      st.table_size(table.size());
      st.samples_served(served);
      st.queue_depth(0);
      st.rate(elapsed() > 0 ? static_cast<double>(received) / elapsed() : 0.0);
      st.note(last_note);
      (void)status.Write(st);
    };
    bool stop = false, failed = false;
    auto next_status = Clock::now();
    const double checkpoint_period_s = cfg.schedule().checkpoint_period_s();
    auto next_checkpoint = Clock::now() + std::chrono::duration<double>(checkpoint_period_s);
    auto checkpoint_now = [&](const char* why) {
      const auto t0 = Clock::now();
      if (Status s = write_checkpoint(); !s.ok()) {
        spdlog::error("replay: checkpoint ({}) failed: {}", why, s.message());
        failed = true;
        return;
      }
      spdlog::debug("replay: checkpoint ({}) in {:.1f} ms", why,
                    std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      next_checkpoint = Clock::now() + std::chrono::duration<double>(checkpoint_period_s);
    };
    while (!stop && !failed && !Shutdown::Requested() && !peers.gave_up() &&
           !peers.rejoin_needed()) {
      Shutdown::SleepFor(std::chrono::milliseconds(50));
      ParticipantKey control_sender;
      while (control.TakeNext(control_msg, &control_sender)) {
        if (control_gate.Admit(control_sender) == nullptr) continue;  // only the run's learner
        if (control_msg.command() == kStopCommand) stop = true;
        // The learner checkpoints at its own schedule and asks the replay to
        // do the same, so that both halves of a resumed run are close in time.
        if (control_msg.command() == kCheckpointCommand && !stop)
          checkpoint_now("learner's request");
      }
      peers.Poll();
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + kStatusPeriod;
      }
      if (!stop && Clock::now() >= next_checkpoint) checkpoint_now("periodic");
    }
    spdlog::info("replay: stopping ({}); draining transitions in flight",
                 stop                    ? "learner stop"
                 : failed                ? "checkpoint failed"
                 : peers.gave_up()       ? "peer timeout"
                 : peers.rejoin_needed() ? "paused longer than the lease: rejoining"
                                         : "signal");
    stop_serving = true;
    draining = true;
    serve.join();
    const auto drain_deadline = Clock::now() + std::chrono::duration<double>(options.drain_max_s);
    while (!ingest_done && Clock::now() < drain_deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!ingest_done) transitions.Wake();
    ingest.join();
    table.Close();
    {
      std::lock_guard<std::mutex> lock(summary_mutex);
      summary.set_wall_seconds(elapsed());
      summary.set_transitions_received(received);
      summary.set_samples_served(served);
      summary.set_stale_priority_updates(table.stale_updates());
      FillCpuTimes(&summary);
    }
    publish_status();
    {
      std::lock_guard<std::mutex> lock(summary_mutex);
      for (const auto& [key, stream] : streams) {
        (*summary.mutable_received_by_incarnation())[key] = stream.received();
        (*summary.mutable_seen_by_incarnation())[key] = stream.next_transition();
      }
      for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
               &transitions_gate, &requests_gate, &priorities_gate, &control_gate, &peers.gate()}) {
        dds::AddIgnored(*gate, summary.mutable_ignored_by_reason());
      }
    }
    if (!failed) checkpoint_now("stop");
    if (!options.out_dir.empty()) {
      if (Status s = WriteSummaryJson(options.out_dir + "/replay.json", summary); !s.ok()) {
        spdlog::error("replay: {}", s.message());
        return 1;
      }
    }
    // For the learner's host, which writes report.json (common/dds/summaries.h).
    (void)summary_publisher.Publish(summary, std::chrono::seconds(2));
    spdlog::info(
        "replay: stored {} transitions, dropped {}, served {} batches, ignored {} re-sent batches",
        received.load(), summary.transitions_dropped(), served.load(), duplicates.load());
    if (failed) return 1;
    if (peers.rejoin_needed() && !stop) return dds::kRejoinExitCode;
    if (peers.gave_up()) {
      spdlog::error("replay: {}", peers.give_up_message());
      return 4;
    }
    return stop ? 0 : 130;
  } catch (const std::exception& e) {
    spdlog::error("replay: {}", e.what());
    return 1;
  }
}

}  // namespace airdrop
