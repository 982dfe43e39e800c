#include "replay/service.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "common/dds/messages.h"
#include "common/backoff.h"
#include "common/checkpoint_file.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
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
Status CheckBatchShape(const msg::TransitionBatch& b, const config::RunConfig& cfg, size_t state_dim) {
  if (b.task() != static_cast<uint8_t>(cfg.task())) {
    return Status::Error("unknown or wrong task " + std::to_string(b.task()));
  }
  if (b.state_dim() != state_dim) {
    return Status::Error("state_dim " + std::to_string(b.state_dim()) + " != " + std::to_string(state_dim));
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
        return Status::Error(std::string(name) + "[" + std::to_string(i) + "] is " + (std::isnan(v[i]) ? "nan" : "inf"));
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
      return Status::Error("priorities[" + std::to_string(i) + "] is not a finite non-negative value");
    }
  }
  return Status::Ok();
}
}  // namespace

int RunReplayService(const config::RunConfig& cfg, const ReplayServiceOptions& options) {
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const uint64_t incarnation = NewIncarnation();
  const size_t state_dim = static_cast<size_t>(EnvParams::FromConfig(cfg).obs_dim());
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
    spdlog::info("replay: resumed from {}: {} items, {} stored, {} batches served", *used, table.size(),
                 received.load(), served.load());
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
    dds::Participant participant(options.domain, "replay", options.qos_file);
    dds::TransitionReader transitions(participant, dds::kTransitions);
    dds::SampleRequestReader requests(participant, dds::kSampleRequests);
    dds::SampleBatchWriter batches(participant, dds::kSampleBatches);
    dds::PriorityUpdateReader priorities(participant, dds::kPriorityUpdates);
    dds::ControlReader control(participant, dds::kControl);
    dds::StatusWriter status(participant, dds::kStatus);
    dds::PeerWatch peers(participant, "replay", incarnation, {"learner", "actor"},
                         PeerTrackerOptions{1.5, options.peer_timeout_s});

    std::atomic<bool> stop_serving{false}, draining{false}, ingest_done{false};
    std::string last_note;                                // GUARDED_BY(summary_mutex)

    std::thread ingest([&] {
      msg::TransitionBatch b;
      auto last_data = Clock::now();
      bool drain_started = false;
      while (true) {
        if (draining && !drain_started) {
          drain_started = true;
          last_data = Clock::now();  // the drain's quiet time counts from its start
        }
        if (draining) {
          const double idle = std::chrono::duration<double>(Clock::now() - last_data).count();
          if (idle > options.drain_idle_s) break;
        }
        if (!transitions.Wait(std::chrono::milliseconds(50))) continue;
        if (!transitions.TakeNext(b)) continue;
        last_data = Clock::now();
        const size_t n = b.count();
        const std::string stream_key = b.actor_id() + "/" + IncarnationHex(b.incarnation());
        {
          // An actor re-sends its last batches when this replay comes back
          // after a pause (they may have been lost in transit); those it
          // already holds are ignored.
          std::lock_guard<std::mutex> lock(summary_mutex);
          const auto it = streams.find(stream_key);
          if (it != streams.end() && b.first_transition() + n <= it->second.next_transition()) {
            ++duplicates;
            continue;
          }
        }
        Status shape = CheckBatchShape(b, cfg, state_dim);
        const replay::TransitionBatchView view{n, state_dim, 1, b.states().data(), b.actions().data(),
                                               b.rewards().data(), b.next_states().data(),
                                               b.terminals().data()};
        Status stored = shape.ok() ? CheckBatchValues(b) : shape;
        if (stored.ok()) {
          const float* prio = b.priorities().empty() ? nullptr : b.priorities().data();
          // Insert in chunks of at most one learner batch, so a message of
          // any size fits the limiter's window. The limiter holds each chunk
          // (and so the stream) back until the learner has consumed enough;
          // after stop nothing consumes, and accepted data is stored anyway.
          const size_t chunk = static_cast<size_t>(cfg.replay().batch_size());
          for (size_t off = 0; stored.ok() && off < n; off += chunk) {
            const size_t c = std::min(chunk, n - off);
            const replay::TransitionBatchView part{
                c, state_dim, 1, view.states + off * state_dim, view.actions + off, view.rewards + off,
                view.next_states + off * state_dim, view.terminals + off};
            while (!draining && !Shutdown::Requested() &&
                   !table.WaitUntilCanInsert(c, std::chrono::milliseconds(50))) {
            }
            stored = table.Insert(part, prio ? prio + off : nullptr);
          }
        }
        std::lock_guard<std::mutex> lock(summary_mutex);
        // Per actor incarnation, batches have no gaps: a gap is data lost in
        // transit or with an earlier replay incarnation (sent after its last
        // checkpoint). A rejected batch arrived, so it advances the stream too.
        model::ActorStreamState& stream = streams[stream_key];
        if (b.first_transition() > stream.next_transition()) {
          spdlog::warn("replay: {} transitions missing from {} (batch {} starts at {}, expected {})",
                       b.first_transition() - stream.next_transition(), stream_key, b.sequence_number(),
                       b.first_transition(), stream.next_transition());
          CountDropped(&summary,
                       stream.next_sequence() == 0 && resumes > 0
                           ? "lost with a replay restart"
                           : "gap in an actor's stream (lost in transit or with a replay restart)",
                       b.first_transition() - stream.next_transition());
        }
        stream.set_next_sequence(std::max(stream.next_sequence(), b.sequence_number() + 1));
        stream.set_next_transition(std::max<uint64_t>(stream.next_transition(), b.first_transition() + n));
        if (stored.ok()) {
          received += n;
          stream.set_received(stream.received() + n);
        } else {
          const size_t claimed = shape.ok() ? n : std::min<size_t>(b.rewards().size(), n);
          summary.set_batches_rejected(summary.batches_rejected() + 1);
          CountDropped(&summary, "rejected: " + stored.message().substr(0, 60), claimed);
          last_note = b.actor_id() + ": " + stored.message();
          spdlog::warn("replay: rejected batch {} from {}: {}", b.sequence_number(), b.actor_id(), stored.message());
        }
        last_receive_ns = static_cast<uint64_t>(elapsed() * 1e9);
      }
      ingest_done = true;
    });

    std::thread serve([&] {
      msg::SampleRequest request;
      msg::PriorityUpdate update;
      msg::SampleBatch out;
      replay::SampledBatch sampled;
      Rng rng(cfg.seed(), 0x5EB7E);
      bool have_request = false;
      while (!stop_serving) {
        while (priorities.TakeNext(update)) {
          Status s = update.keys().size() == update.abs_td_errors().size()
                         ? table.UpdatePriorities(update.keys(), update.abs_td_errors())
                         : Status::Error("keys and errors differ in length");
          if (!s.ok()) {
            std::lock_guard<std::mutex> lock(summary_mutex);
            summary.set_priority_updates_rejected(summary.priority_updates_rejected() + 1);
            last_note = "priority update: " + s.message();
            spdlog::warn("replay: rejected priority update {}: {}", update.request_id(), s.message());
          }
        }
        if (!have_request) {
          if (requests.Wait(std::chrono::milliseconds(20))) have_request = requests.TakeNext(request);
          if (!have_request) continue;
          if (request.batch_size() == 0 || request.batch_size() > static_cast<uint32_t>(table.capacity())) {
            spdlog::warn("replay: ignoring sample request {} with batch size {}", request.request_id(),
                         request.batch_size());
            have_request = false;
            continue;
          }
        }
        if (!table.WaitUntilCanSample(request.batch_size(), std::chrono::milliseconds(5))) continue;
        const double beta = replay::BetaAt(cfg.replay().beta0(), cfg.replay().beta_increment(), served.load());
        if (Status s = table.Sample(request.batch_size(), beta, rng, &sampled); !s.ok()) continue;
        out.request_id(request.request_id());
        out.state_dim(static_cast<uint32_t>(state_dim));
        out.count(static_cast<uint32_t>(sampled.size));
        out.beta(beta);
        out.keys(std::vector<uint64_t>(sampled.keys.begin(), sampled.keys.end()));
        out.states(sampled.states);
        out.actions(sampled.actions);
        out.rewards(sampled.rewards);
        out.next_states(sampled.next_states);
        out.terminals(sampled.terminals);
        out.weights(sampled.importance_weights);
        // A learner's reader can match this writer before this writer has
        // matched it (discovery is not symmetric); a sample written then
        // would reach no one, so wait for the writer-side match.
        while (batches.MatchedSubscriptions() == 0 && !stop_serving) {
          batches.WaitForMatch(1, std::chrono::milliseconds(100));
        }
        Backoff backoff;
        while (!batches.Write(out) && !stop_serving) backoff.Wait();
        ++served;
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
    while (!stop && !failed && !Shutdown::Requested() && !peers.gave_up() && !peers.rejoin_needed()) {
      Shutdown::SleepFor(std::chrono::milliseconds(50));
      while (control.TakeNext(control_msg)) {
        if (control_msg.command() == kStopCommand) stop = true;
        // The learner checkpoints at its own schedule and asks the replay to
        // do the same, so that both halves of a resumed run are close in time.
        if (control_msg.command() == kCheckpointCommand && !stop) checkpoint_now("learner's request");
      }
      peers.Poll();
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + kStatusPeriod;
      }
      if (!stop && Clock::now() >= next_checkpoint) checkpoint_now("periodic");
    }
    spdlog::info("replay: stopping ({}); draining transitions in flight",
                 stop ? "learner stop" : failed ? "checkpoint failed" : peers.gave_up() ? "peer timeout"
                 : peers.rejoin_needed() ? "paused longer than the lease: rejoining" : "signal");
    stop_serving = true;
    draining = true;
    serve.join();
    const auto drain_deadline = Clock::now() + std::chrono::duration<double>(options.drain_max_s);
    while (!ingest_done && Clock::now() < drain_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!ingest_done) transitions.Wake();
    ingest.join();
    table.Close();
    {
      std::lock_guard<std::mutex> lock(summary_mutex);
      summary.set_wall_seconds(elapsed());
      summary.set_transitions_received(received);
      summary.set_samples_served(served);
      summary.set_stale_priority_updates(table.stale_updates());
    }
    publish_status();
    {
      std::lock_guard<std::mutex> lock(summary_mutex);
      for (const auto& [key, stream] : streams) {
        (*summary.mutable_received_by_incarnation())[key] = stream.received();
        (*summary.mutable_seen_by_incarnation())[key] = stream.next_transition();
      }
    }
    if (!failed) checkpoint_now("stop");
    if (!options.out_dir.empty()) {
      if (Status s = WriteSummaryJson(options.out_dir + "/replay.json", summary); !s.ok()) {
        spdlog::error("replay: {}", s.message());
        return 1;
      }
    }
    spdlog::info("replay: stored {} transitions, dropped {}, served {} batches, ignored {} re-sent batches",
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
