#include "learner/learner_app.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <stop_token>

#include "common/base/backoff.h"
#include "common/config/config.h"
#include "common/dds/messages.h"
#include "common/dds/participant.h"
#include "common/dds/peer_watch.h"
#include "common/dds/sample_gate.h"
#include "common/dds/summaries.h"
#include "common/runtime/incarnation.h"
#include "common/runtime/process_summary.h"
#include "learner/episode_ledger.h"
#include "learner/learner_loop.h"

namespace airdrop {

namespace {
using Clock = std::chrono::steady_clock;
constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
// At the end, a member silent this long is not waited for: a stopping actor
// or replay keeps its heartbeat up until it publishes its summary, except
// for a few seconds of final acknowledgements and its last checkpoint.
constexpr double kSummaryHeartbeatGraceS = 10.0;
// Long enough for the rate limiter to wait for actors, short enough to
// recover quickly from a lost request.
constexpr auto kRequestTimeout = std::chrono::seconds(5);

void FillWeights(const Mlp& actor, uint64_t incarnation, uint64_t version, uint8_t task,
                 msg::ActorWeights* m) {
  m->learner_incarnation(incarnation);
  m->version(version);
  m->task(task);
  m->layer_sizes(actor.LayerSizes());
  m->activations(actor.Activations());
  m->params(actor.FlatParams());
}

// What an episode of this task can be.
EpisodeLimits EpisodeLimitsOf(const config::RunConfig& cfg) {
  const EnvParams env = EnvParams::FromConfig(cfg);
  const ValueBounds bounds = ValueBoundsOf(env);
  return EpisodeLimits{env.max_steps, bounds.reward_lo, bounds.reward_hi,
                       static_cast<uint64_t>(cfg.schedule().envs_per_actor())};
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

// One run() of the learner: the DDS entities around the LearnerLoop and the
// state of the request pipeline. Only run()'s thread touches it; stop()
// reaches it through the StopState (its waits end, and `wake_` wakes the
// DDS waits).
class LearnerApp::Session {
 public:
  Session(LearnerLoop& loop, const LearnerOptions& options, StopState& stop, uint64_t incarnation,
          Clock::time_point start);
  int Run();

 private:
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  bool Stopping() const {
    return loop_.done() || stop_.stopped() || failed_ || peers_.gave_up() || peers_.rejoin_needed();
  }
  void ProgressLine(bool final_line);
  void PublishStatus();
  // Heartbeat and peers, from every loop including waits.
  void Service();
  void Checkpoint();
  // Waits until the replay service is there before asking it for anything;
  // returns 0, or the exit code if the learner must end first.
  int WaitForReplay();
  // Logs the episodes the run's actors reported (false: failed).
  bool TakeEpisodes();
  void RequestBatches();
  // Takes one sample batch, if one comes within a few ms, and trains on it.
  void TrainOnNextBatch();
  void SendPriorities();
  void PublishWeights();
  void Learn();
  int Finish();

  LearnerLoop& loop_;
  const config::RunConfig& cfg_;
  const LearnerOptions& options_;
  StopState& stop_;
  const uint64_t incarnation_;
  const Clock::time_point start_;

  dds::Participant participant_;
  dds::SampleRequestWriter requests_;
  dds::SampleBatchReader batches_;
  dds::PriorityUpdateWriter priorities_;
  dds::WeightsWriter weights_;
  dds::EpisodeReader episodes_;
  dds::ControlWriter control_;
  dds::StatusWriter status_;
  dds::SummaryCollector summaries_;
  dds::PeerWatch peers_;
  // Sample batches only from the run's replay, episodes only from its actors.
  dds::SampleGate batches_gate_;
  dds::SampleGate episodes_gate_;
  ParticipantKey sender_{};
  EpisodeLedger episode_ledger_;

  Ddpg& ddpg_;
  const uint8_t task_;
  const int state_dim_;
  const uint32_t batch_size_;
  const uint32_t minibatches_per_request_;

  model::ProcessSummary summary_;
  msg::ActorWeights weights_msg_;
  msg::SampleRequest request_;
  msg::SampleBatch batch_;
  msg::PriorityUpdate update_;
  msg::EpisodeResult episode_;
  msg::ProcessStatus st_;
  std::vector<float> abs_td_, all_td_;
  uint64_t last_weights_update_;
  Clock::time_point last_weights_time_ = Clock::now();
  const Clock::duration weights_min_interval_;
  double update_seconds_ = 0;  // in DDPG updates: the learner's utilisation
  uint64_t next_request_ = 0, in_flight_ = 0, rejected_batches_ = 0;
  const uint64_t first_update_;
  Clock::time_point next_progress_;
  Clock::time_point next_status_ = Clock::now();
  Clock::time_point last_batch_ = Clock::now();
  Clock::time_point hold_requests_until_ = Clock::now();
  uint64_t updates_at_last_progress_, steps_at_last_progress_;
  double time_at_last_progress_ = 0;
  bool failed_ = false;

  // Last: stop() wakes the DDS waits in progress.
  std::stop_callback<std::function<void()>> wake_;
};

LearnerApp::Session::Session(LearnerLoop& loop, const LearnerOptions& options, StopState& stop,
                             uint64_t incarnation, Clock::time_point start)
    : loop_(loop),
      cfg_(loop.config()),
      options_(options),
      stop_(stop),
      incarnation_(incarnation),
      start_(start),
      participant_(options.process.domain, "learner",
                   dds::MemberOptions(options.process, "learner", "learner", incarnation)),
      requests_(participant_, dds::kSampleRequests),
      batches_(participant_, dds::kSampleBatches),
      priorities_(participant_, dds::kPriorityUpdates),
      weights_(participant_, dds::kWeights),
      episodes_(participant_, dds::kEpisodes),
      control_(participant_, dds::kControl),
      status_(participant_, dds::kStatus),
      summaries_(participant_),
      peers_(participant_, "learner", incarnation, {"replay", "actor"},
             PeerTrackerOptions{1.5, options.process.peer_timeout_s}),
      batches_gate_(participant_, std::string(dds::kSampleBatches.name), {"replay"}),
      episodes_gate_(participant_, std::string(dds::kEpisodes.name), {"actor"}),
      episode_ledger_(EpisodeLimitsOf(cfg_)),
      ddpg_(loop.ddpg()),
      task_(static_cast<uint8_t>(cfg_.task())),
      state_dim_(ddpg_.options().state_dim),
      batch_size_(static_cast<uint32_t>(cfg_.replay().batch_size())),
      minibatches_per_request_(static_cast<uint32_t>(
          std::clamp<int>(options.minibatches_per_request, 1,
                          static_cast<int>(msg::MAX_BATCH / std::max<uint32_t>(1, batch_size_))))),
      last_weights_update_(loop.updates()),
      weights_min_interval_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(options.weights_min_interval_s))),
      first_update_(loop.updates()),
      next_progress_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options.progress_period_s))),
      updates_at_last_progress_(loop.updates()),
      steps_at_last_progress_(loop.env_steps()),
      wake_(stop.token(), [this] {
        batches_.Wake();
        episodes_.Wake();
      }) {
  spdlog::info("learner: run {} (DDS partition {}){}", options.process.run_id,
               dds::RunPartition(options.process.run_id),
               participant_.secure() ? ", DDS Security on" : "");
  summary_.set_process("learner");
  summary_.set_role("learner");
  summary_.set_incarnation(incarnation);
  // The current weights at once: actors take a new incarnation's weights
  // whatever their version, so a resumed learner's policy applies now.
  FillWeights(ddpg_.actor(), incarnation, loop.updates(), task_, &weights_msg_);
  (void)weights_.Write(weights_msg_);
  st_.process("learner");
  st_.role("learner");
  st_.incarnation(incarnation);
}

void LearnerApp::Session::ProgressLine(bool final_line) {
  const double now = Elapsed();
  const double dt = std::max(1e-9, now - time_at_last_progress_);
  const uint64_t updates = loop_.updates();
  const double val = loop_.validation_win_rate();
  std::printf(
      "%s episodes %6llu/%llu  win(100) %5.1f%%  updates %7llu (%6.0f/s)  transitions/s %8.0f  "
      "loss %.3g  weights v%llu%s  %.1fs\n",
      final_line ? "[done]" : "[train]", static_cast<unsigned long long>(loop_.episodes()),
      static_cast<unsigned long long>(loop_.budget()), 100 * loop_.recent_win_rate(),
      static_cast<unsigned long long>(updates), (updates - updates_at_last_progress_) / dt,
      (loop_.env_steps() - steps_at_last_progress_) / dt, loop_.critic_loss(),
      static_cast<unsigned long long>(weights_msg_.version()),
      val >= 0 ? ("  val " + std::to_string(val * 100).substr(0, 5) + "%").c_str() : "",
      loop_.wall_seconds());
  std::fflush(stdout);
  updates_at_last_progress_ = updates;
  steps_at_last_progress_ = loop_.env_steps();
  time_at_last_progress_ = now;
}

void LearnerApp::Session::PublishStatus() {
  st_.uptime_s(Elapsed());
  st_.steps(loop_.updates());
  st_.episodes(loop_.episodes());
  st_.wins(loop_.wins());
  st_.weight_version(weights_msg_.version());
  st_.queue_depth(static_cast<uint32_t>(in_flight_));
  st_.batches_rejected(rejected_batches_);
  st_.rate(Elapsed() > 0 ? static_cast<double>(loop_.updates() - first_update_) / Elapsed() : 0.0);
  (void)status_.Write(st_);
}

void LearnerApp::Session::Service() {
  if (Clock::now() >= next_status_) {
    PublishStatus();
    next_status_ = Clock::now() + kStatusPeriod;
  }
  for (const PeerTracker::Event& e : peers_.Poll()) {
    // A replay that came back or restarted lost the requests in flight.
    if (e.kind == PeerTracker::Event::Kind::kSelfPaused ||
        (e.role == "replay" && (e.kind == PeerTracker::Event::Kind::kBack ||
                                e.kind == PeerTracker::Event::Kind::kRestarted))) {
      in_flight_ = 0;
      // A replay back from a pause drops, once its own lease timers fire,
      // what it received just before: ask again after a moment.
      hold_requests_until_ = Clock::now() + std::chrono::seconds(1);
      last_batch_ = hold_requests_until_;
    }
  }
}

void LearnerApp::Session::Checkpoint() {
  if (Status s = loop_.WriteCheckpoint(); !s.ok()) {
    spdlog::error("learner: checkpoint failed: {}", s.message());
    failed_ = true;
    return;
  }
  msg::Control c;
  c.command(msg::CONTROL_CHECKPOINT);
  c.episodes_done(loop_.episodes());
  c.reason("learner checkpoint");
  (void)control_.Write(c);
}

int LearnerApp::Session::WaitForReplay() {
  // Writer-side matches matter (a reader may see a writer before the writer
  // sees it).
  while (!peers_.Alive("replay") || requests_.MatchedSubscriptions() == 0 ||
         batches_.MatchedPublications() == 0 || priorities_.MatchedSubscriptions() == 0) {
    Service();
    if (stop_.stopped()) return 130;
    if (peers_.gave_up()) return 4;
    requests_.WaitForMatch(1, std::chrono::milliseconds(20));
  }
  return 0;
}

bool LearnerApp::Session::TakeEpisodes() {
  while (!loop_.done() && episodes_.TakeNext(episode_, &sender_)) {
    const RunClaims* claims = episodes_gate_.Admit(sender_);
    if (claims == nullptr) continue;  // not one of the run's actors
    if (episode_.actor_id() != claims->process || episode_.incarnation() != claims->incarnation ||
        episode_.actor_id() != "actor-" + std::to_string(episode_.actor_index())) {
      episodes_gate_.Ignore(sender_, "episode names another actor or incarnation than its sender");
      continue;
    }
    const EpisodeVerdict verdict = episode_ledger_.Admit(
        EpisodeReport{episode_.incarnation(), episode_.actor_episode(), episode_.steps(),
                      episode_.win(), episode_.out_of_bounds(), episode_.total_reward()});
    if (verdict != EpisodeVerdict::kAccepted) {
      const char* bad = VerdictText(verdict);
      (*summary_.mutable_rejected_by_reason())[std::string(dds::kEpisodes.name) + ": " + bad] += 1;
      spdlog::warn("learner: rejected episode {} of {}: {}", episode_.actor_episode(),
                   episode_.actor_id(), bad);
      continue;
    }
    if (Status s = loop_.AddEpisode(episode_.actor_index(), static_cast<int>(episode_.steps()),
                                    EpisodeOutcome(episode_), episode_.total_reward());
        !s.ok()) {
      spdlog::error("learner: {}", s.message());
      failed_ = true;
      return false;
    }
  }
  return true;
}

void LearnerApp::Session::RequestBatches() {
  // A refused write is the replay's back-pressure: ask again on the next
  // round, which waits for a batch first.
  while (in_flight_ < static_cast<uint64_t>(options_.requests_in_flight)) {
    request_.request_id(next_request_);
    request_.batch_size(batch_size_);
    request_.minibatches(minibatches_per_request_);
    if (!requests_.Write(request_)) break;
    ++next_request_;
    ++in_flight_;
  }
  if (in_flight_ > 0 && Clock::now() - last_batch_ > kRequestTimeout) {
    // Nothing answered for a long time: the requests may have been lost
    // (e.g. a replay restarted). Ask again; late answers are still used.
    spdlog::warn("learner: no sample batch for {}s; re-sending requests",
                 std::chrono::duration<double>(kRequestTimeout).count());
    in_flight_ = 0;
    last_batch_ = Clock::now();
  }
}

void LearnerApp::Session::TrainOnNextBatch() {
  // Woken by a batch or stop().
  if (!batches_.Wait(std::chrono::milliseconds(5)) || !batches_.TakeNext(batch_, &sender_) ||
      batches_gate_.Admit(sender_) == nullptr) {
    return;
  }
  last_batch_ = Clock::now();
  if (in_flight_ > 0) --in_flight_;
  Status s = CheckSampleBatch(batch_, state_dim_, batch_size_, minibatches_per_request_);
  all_td_.clear();
  UpdateStats stats;
  for (uint32_t m = 0; s.ok() && m < batch_.minibatches(); ++m) {
    const size_t first = static_cast<size_t>(m) * batch_size_;
    TrainingBatch tb{static_cast<int>(batch_size_),
                     state_dim_,
                     batch_.states().data() + first * state_dim_,
                     batch_.actions().data() + first,
                     batch_.rewards().data() + first,
                     batch_.next_states().data() + first * state_dim_,
                     batch_.terminals().data() + first,
                     batch_.weights().data() + first};
    const auto t0 = Clock::now();
    s = loop_.Train(tb, batch_.beta(), &abs_td_, &stats);
    update_seconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
    if (s.ok()) all_td_.insert(all_td_.end(), abs_td_.begin(), abs_td_.end());
  }
  if (!s.ok()) {
    ++rejected_batches_;
    spdlog::warn("learner: batch {} not used: {}", batch_.request_id(), s.message());
    if (!ddpg_.actor().AllFinite() || !ddpg_.critic().AllFinite()) {
      spdlog::error("learner: networks diverged; stopping");
      failed_ = true;
      return;
    }
    // The minibatches trained before the bad one keep their updates; their
    // priorities are still sent.
    if (all_td_.empty()) return;
  }
  SendPriorities();
  PublishWeights();
}

void LearnerApp::Session::SendPriorities() {
  update_.request_id(batch_.request_id());
  update_.keys().assign(batch_.keys().begin(), batch_.keys().begin() + all_td_.size());
  update_.abs_td_errors(all_td_);
  // Lossless: retried with backoff while the replay is there (a replay that
  // went away takes no priorities; its restart re-sends nothing of ours).
  (void)RetryWithBackoff([&] { return priorities_.Write(update_); },
                         [&] {
                           Service();
                           return peers_.Alive("replay");
                         },
                         stop_.token());
}

void LearnerApp::Session::PublishWeights() {
  // At most every weights_min_interval_s: each broadcast is a copy of the
  // actor network to every actor, and with many actors a copy per sample
  // batch cost more than the updates (Step 6).
  if (loop_.updates() >= last_weights_update_ + static_cast<uint64_t>(options_.weights_period) &&
      Clock::now() - last_weights_time_ >= weights_min_interval_) {
    FillWeights(ddpg_.actor(), incarnation_, loop_.updates(), task_, &weights_msg_);
    (void)weights_.Write(weights_msg_);  // KEEP_LAST 1: the newest wins
    last_weights_update_ = loop_.updates();
    last_weights_time_ = Clock::now();
  }
}

void LearnerApp::Session::Learn() {
  while (!Stopping()) {
    Service();
    if (!TakeEpisodes() || loop_.done()) break;
    if (loop_.CheckpointDue()) Checkpoint();
    if (!peers_.Alive("replay") || Clock::now() < hold_requests_until_) {
      // Nothing to ask; episodes still in flight are counted above. Woken by
      // an episode or stop().
      episodes_.Wait(std::chrono::milliseconds(20));
      continue;
    }
    RequestBatches();
    TrainOnNextBatch();
    if (failed_) break;
    if (Clock::now() >= next_progress_) {
      ProgressLine(false);
      next_progress_ += std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(options_.progress_period_s));
    }
  }
}

int LearnerApp::Session::Finish() {
  if (peers_.rejoin_needed() && !loop_.done()) {
    // Saved now, the next incarnation resumes exactly from here.
    if (Status s = loop_.WriteCheckpoint(); !s.ok()) {
      spdlog::error("learner: {}", s.message());
      return 1;
    }
    return dds::kRejoinExitCode;
  }
  if (peers_.gave_up()) {
    // Keep the checkpoint: a later --resume continues from here.
    if (Status s = loop_.WriteCheckpoint(); !s.ok()) spdlog::error("learner: {}", s.message());
    spdlog::error("learner: {}", peers_.give_up_message());
    return 4;
  }
  if (failed_) return 1;
  const bool completed = loop_.done();
  if (completed) {
    msg::Control stop;
    stop.command(msg::CONTROL_STOP);
    stop.episodes_done(loop_.episodes());
    stop.reason("episode budget reached");
    (void)control_.Write(stop);
  }
  FillWeights(ddpg_.actor(), incarnation_, loop_.updates(), task_, &weights_msg_);
  (void)weights_.Write(weights_msg_);
  ProgressLine(true);

  auto chosen = loop_.Finish();
  if (!chosen.ok()) {
    spdlog::error("learner: {}", chosen.status().message());
    return 1;
  }
  loop_.FillProcessSummary(&summary_);
  summary_.set_batches_rejected(rejected_batches_);
  summary_.set_episodes_rejected(episode_ledger_.rejected());
  for (const dds::SampleGate* gate : std::initializer_list<const dds::SampleGate*>{
           &batches_gate_, &episodes_gate_, &peers_.gate(), &summaries_.gate()}) {
    dds::AddIgnored(*gate, summary_.mutable_ignored_by_reason());
  }
  summary_.set_policy_source(chosen->source);
  summary_.set_update_seconds(update_seconds_);
  FillCpuTimes(&summary_);
  if (Status s = loop_.artifacts().WriteProcessSummary("learner.json", summary_); !s.ok()) {
    spdlog::error("learner: {}", s.message());
    return 1;
  }
  // Give the stop and the last weights time to reach late readers.
  control_.WaitForAcknowledgments(std::chrono::seconds(2));
  // The other processes' exit summaries, wherever they run, for report.json.
  if (completed && !options_.process.out_dir.empty()) {
    // Not for a member whose heartbeat stopped (frozen, or wedged) or that
    // never sent one within the first 5 s (a participant that only claims to
    // be a member): the wait would last the whole 30 s. A killed process
    // leaves the roster by itself once its DDS lease expires.
    const auto collect_start = Clock::now();
    const auto still_there = [&](const RunClaims& member) {
      peers_.Take();
      const double silent = peers_.SecondsSinceHeard(member.process, member.incarnation);
      if (std::isinf(silent)) return Clock::now() - collect_start < std::chrono::seconds(5);
      return silent < kSummaryHeartbeatGraceS;
    };
    const int n =
        summaries_.Collect(options_.process.out_dir, std::chrono::seconds(30), still_there);
    spdlog::info("learner: {} exit summaries collected into {}", n, options_.process.out_dir);
  }
  // Interrupted (stop(), a signal): the final checkpoint is written; not finished.
  return completed ? 0 : 130;
}

int LearnerApp::Session::Run() {
  if (const int code = WaitForReplay(); code != 0) return code;
  Learn();
  return Finish();
}

LearnerApp::LearnerApp(const config::RunConfig& cfg, const LearnerOptions& options)
    : cfg_(cfg), options_(options) {}

LearnerApp::~LearnerApp() = default;

int LearnerApp::run() {
  const auto start = Clock::now();
  const uint64_t incarnation = NewIncarnation();
  LearnerLoopOptions loop_options;
  loop_options.out_dir = options_.process.out_dir;
  loop_options.resume = options_.process.resume;
  loop_options.checkpoint_kind = "learner";
  loop_options.async_validation = true;  // off the update loop's critical path
  auto loop_or = LearnerLoop::Create(cfg_, loop_options);
  if (!loop_or.ok()) {
    spdlog::error("learner: {}", loop_or.status().message());
    return 2;
  }
  LearnerLoop& loop = *loop_or.value();
  if (options_.process.resume) {
    spdlog::info("learner: resumed from {} at episode {}/{}, update {} (resume {})",
                 loop.resumed_from(), loop.episodes(), loop.budget(), loop.updates(),
                 loop.resumes());
  }
  try {
    Session session(loop, options_, stop_, incarnation, start);
    return session.Run();
  } catch (const std::exception& e) {
    spdlog::error("learner: {}", e.what());
    return 1;
  }
}

}  // namespace airdrop
