// PeerTracker: which of the peers a process depends on are alive, judged
// from their heartbeats (the status every process publishes every 250 ms).
//
// A process names the roles it needs ("replay", "learner", "actor"). A role
// is alive while at least one process of that role was heard from within
// `lost_after_s`. A role that is not alive, whether lost or never seen yet,
// is "missing"; once it has been missing for `give_up_after_s` in a row the
// tracker gives up (the caller exits non-zero, naming the role).
//
// Each heartbeat carries the sender's incarnation, a random id drawn at
// process start: a new incarnation of a known process means it restarted.
//
// Knows nothing of DDS; time is passed in (seconds on a monotonic clock), so
// the logic is tested without a network or sleeps.
// Thread-safety: none; owned by one loop.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace airdrop {

struct PeerTrackerOptions {
  double lost_after_s = 1.5;     // silence after which a peer is lost
  double give_up_after_s = 300;  // missing this long in a row: give up
};

class PeerTracker {
 public:
  struct Event {
    enum class Kind {
      kLost,        // a role that was alive is missing
      kBack,        // a missing role is alive again (or seen the first time)
      kRestarted,   // a process of a role came back with a new incarnation
      kGaveUp,      // missing for give_up_after_s
      kSelfPaused,  // this process itself was not updating for lost_after_s
                    // (SIGSTOP, a frozen VM): its peers took it as lost
    };
    Kind kind;
    std::string role;
    std::string detail;       // the process name, and how long it was missing
    bool never_seen = false;  // kLost: not heard yet; kBack: heard the first time
    double seconds = 0;       // kSelfPaused: how long this process was not updating
  };

  // `now` starts every role's missing clock (nothing is heard yet).
  PeerTracker(const std::vector<std::string>& required_roles, PeerTrackerOptions options,
              double now);

  // Records a heartbeat. Roles not required are remembered too (for
  // Incarnation()), but never reported missing.
  void Observe(const std::string& role, const std::string& process, uint64_t incarnation,
               double now);

  // Re-evaluates every required role at `now` and returns what changed since
  // the last call: each role's loss and return once, a restart once, and
  // kGaveUp once.
  std::vector<Event> Update(double now);

  // As of the last Update().
  bool Alive(const std::string& role) const;
  bool AllAlive() const;
  bool gave_up() const { return gave_up_; }
  // Required roles not alive, e.g. "replay, learner" ("" when none).
  std::string Missing() const;
  // Newest incarnation heard from a process of `role` (0 if none).
  uint64_t Incarnation(const std::string& role) const;
  // How many times any process of `role` was seen with a new incarnation
  // after its first one.
  uint64_t Restarts(const std::string& role) const;
  // When `process` was last heard as `incarnation`; negative if never (or
  // only as another incarnation).
  double LastHeard(const std::string& process, uint64_t incarnation) const;

 private:
  struct Process {
    std::string role;
    uint64_t incarnation = 0;
    double last_heard = 0;
  };
  struct Role {
    bool required = false;
    bool alive = false;
    bool reported_missing = false;  // a kLost (or the initial wait) was returned
    double missing_since = 0;
    uint64_t newest_incarnation = 0;
    double newest_heard = -1;
    uint64_t restarts = 0;
    uint64_t restarts_reported = 0;
    std::string restarted_process;
    bool ever_alive = false;
  };

  PeerTrackerOptions options_;
  std::map<std::string, Role> roles_;
  std::map<std::string, Process> processes_;  // by process name
  bool gave_up_ = false;
  double last_update_ = -1;
};

}  // namespace airdrop
