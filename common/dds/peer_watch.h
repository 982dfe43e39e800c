// PeerWatch: the liveness of a process's peers over DDS. It reads every
// peer's status (the 250 ms heartbeat, "peers" profile: a starting process
// gets each peer's latest status at once), feeds a PeerTracker, and logs each
// change once: "waiting for replay (no heartbeat)", "replay is back after
// 3.2 s", "learner restarted (new incarnation)". A role missing longer than
// the give-up time makes gave_up() true; the caller then exits non-zero.
//
// Thread-safety: none; one loop calls Poll() (cheap: non-blocking takes).
// It owns one thread, its PauseClock's.
// The Participant must outlive the PeerWatch.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/dds/messages.h"
#include "common/dds/sample_gate.h"
#include "common/runtime/pause_clock.h"
#include "common/runtime/peer_tracker.h"

namespace airdrop::dds {

// Exit code of a process that must rejoin the domain (see rejoin_needed()).
inline constexpr int kRejoinExitCode = 75;

class PeerWatch {
 public:
  // `self` names this process in log lines; `self_incarnation` lets it
  // ignore its own heartbeats.
  PeerWatch(Participant& participant, std::string self, uint64_t self_incarnation,
            const std::vector<std::string>& required_roles, PeerTrackerOptions options);

  // Takes waiting heartbeats, re-evaluates, logs what changed. Returns the
  // events (already logged) for callers that react to restarts.
  std::vector<PeerTracker::Event> Poll();

  // Takes waiting heartbeats into the tracker without re-evaluating or
  // logging (for a process that is finishing and only asks who is still
  // there, with SecondsSinceHeard).
  void Take();
  // Seconds since `process` was last heard as `incarnation`; infinity if
  // never.
  double SecondsSinceHeard(const std::string& process, uint64_t incarnation) const;

  // Polls until every required role is alive, shutdown is requested, or the
  // tracker gives up; returns whether all are alive.
  bool WaitForAll(const std::function<bool()>& stop_requested);

  const PeerTracker& tracker() const { return tracker_; }
  bool Alive(const std::string& role) const { return tracker_.Alive(role); }
  bool AllAlive() const { return tracker_.AllAlive(); }
  bool gave_up() const { return tracker_.gave_up(); }
  // "no heartbeat from replay for 300 s (--peer-timeout)"
  const std::string& give_up_message() const { return give_up_message_; }
  // True once this process was itself paused (SIGSTOP, a frozen VM) for
  // longer than the DDS lease (its PauseClock thread stood still that long
  // too; a loop that was only held up does not count: Fast DDS's own
  // threads kept the lease): its peers have removed this participant, and
  // Fast DDS 2.9 does not always rediscover a participant that comes back
  // under the same identity (seen here: one side deaf for good). The process
  // should then save its state and exit with kRejoinExitCode, so that its
  // supervisor starts it again as a new participant and incarnation.
  bool rejoin_needed() const { return rejoin_needed_; }
  // The status most recently heard from a process of `role`.
  const msg::ProcessStatus* Latest(const std::string& role) const;
  // Heartbeats ignored (from outside the run, or not matching their sender).
  const SampleGate& gate() const { return gate_; }

 private:
  double Now() const;

  std::string self_;
  uint64_t self_incarnation_;
  std::chrono::steady_clock::time_point start_;
  StatusReader reader_;
  SampleGate gate_;
  PeerTracker tracker_;
  msg::ProcessStatus sample_;
  std::map<std::string, msg::ProcessStatus> latest_;  // by role
  std::string give_up_message_;
  double give_up_after_s_;
  double lease_s_;
  bool rejoin_needed_ = false;
  PauseClock pause_clock_;
};

}  // namespace airdrop::dds
