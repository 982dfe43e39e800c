// Exit summaries over DDS (topic airdrop/summaries), so that the host that
// collects a run (the learner's) can write report.json with every host's
// counters:
//  - SummaryPublisher: the replay and each actor publish their exit summary
//    once, as they stop (besides writing it into their own --out folder);
//  - SummaryCollector: the learner, once it has finished, writes each
//    summary it receives into its run folder (SummaryFileName), until every
//    replay and actor of the run that is still on the domain has delivered
//    or a deadline passes. A process that was killed publishes nothing; its
//    peers' counters account for what it sent (learner/eval_main.cc).
// Only members of the run with the role replay or actor are heard
// (SampleGate); a summary whose process, role or incarnation differ from
// its sender's claims is ignored.
// Thread-safety: none; one thread each.
#pragma once

#include <chrono>
#include <functional>
#include <set>
#include <string>

#include "common/dds/messages.h"
#include "common/dds/sample_gate.h"
#include "common/proto/model.pb.h"

namespace airdrop::dds {

class SummaryPublisher {
 public:
  explicit SummaryPublisher(Participant& participant);
  // Publishes `summary` and waits up to `wait` for the learner to
  // acknowledge it. False if it could not be serialised or written, or was
  // not acknowledged in time (the learner may be gone: not an error).
  bool Publish(const model::ProcessSummary& summary, std::chrono::milliseconds wait);

 private:
  ExitSummaryWriter writer_;
};

class SummaryCollector {
 public:
  explicit SummaryCollector(Participant& participant);
  // Writes received summaries into `dir` until every replay and actor
  // member of the run (the roster's current holders) has delivered one, or
  // `timeout` passes. A member for which `still_there` returns false is not
  // waited for (e.g. one whose heartbeat stopped, or that never sent one: a
  // dead process, or a participant that only claims to be a member). Returns
  // how many summaries were written.
  int Collect(const std::string& dir, std::chrono::milliseconds timeout,
              const std::function<bool(const RunClaims&)>& still_there = nullptr);
  const SampleGate& gate() const { return gate_; }

 private:
  // Takes every waiting sample; writes the valid ones.
  void Drain(const std::string& dir);

  Participant& participant_;
  ExitSummaryReader reader_;
  SampleGate gate_;
  std::set<std::pair<std::string, uint64_t>> delivered_;  // (process, incarnation)
  int written_ = 0;
};

}  // namespace airdrop::dds
