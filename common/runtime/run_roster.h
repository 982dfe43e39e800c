// RunRoster: who belongs to a run, by the identity DDS discovery gives each
// participant (its GUID prefix), not by a name written into the data.
//
// Every airdrop process announces, in its participant's discovery data, the
// run id, its role ("replay", "learner", "actor", "monitor"), its process
// name ("actor-3") and its incarnation. A sample is from the run only if its
// writer's participant announced this run's id; and from a given process
// only if that participant holds the process name: the first live claimant
// holds it, a later one claiming the same name while the first is alive is
// an impostor (logged, its samples ignored). It takes the name over when the
// first leaves the domain, or when nothing has been heard from the first for
// `takeover` (1.5 s, as PeerTracker's loss): a process restarted after
// kill -9 is heard at once, long before DDS drops the dead one's participant
// (its 4 s lease). Members are heard through Admit (every process reads
// every peer's 250 ms status heartbeat).
//
// Without DDS Security the announcement itself is not authenticated: this
// keeps out other runs, tools and misconfigured nodes, not a participant
// that deliberately copies a member's announcement (README, "Security and
// isolation"). With --secure, participants are authenticated and the
// permissions decide who may write what.
//
// Pure bookkeeping, no DDS: unit-tested in tests/common/run_roster_test.cc.
// Thread-safety: all methods may be called concurrently (discovery callbacks
// add and remove, readers look up).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/base/mutex.h"

namespace airdrop {

// A DDS participant's GUID prefix (12 octets).
using ParticipantKey = std::array<uint8_t, 12>;

// What a participant announces about itself.
struct RunClaims {
  std::string run_id;   // empty: not an airdrop process
  std::string role;     // replay | learner | actor | monitor
  std::string process;  // "replay", "learner", "actor-3", "airdrop-spy"
  uint64_t incarnation = 0;
  std::string name;  // the DDS participant name (for log lines)
};

class RunRoster {
 public:
  explicit RunRoster(std::string run_id,
                     std::chrono::milliseconds takeover = std::chrono::milliseconds(1500));

  enum class Verdict {
    kMember,    // of this run, holds its process name
    kForeign,   // announced another run id, or nothing (not airdrop)
    kImpostor,  // of this run, but another participant holds its process name
    kUnknown,   // never discovered (or already removed)
  };
  struct Identity {
    Verdict verdict = Verdict::kUnknown;
    RunClaims claims;  // as announced (empty for kUnknown)
  };

  // Discovery: a participant appeared (or changed its announcement).
  // Returns a log line when it is an impostor or replaces one, else "".
  std::string Add(const ParticipantKey& key, const RunClaims& claims) EXCLUDES(mutex_);
  // Discovery: a participant left (removed or dropped). The next claimant
  // of its process name, if any, takes it over; returns a log line then.
  // The one that left keeps its verdict: its last samples can still be
  // waiting in a reader's queue (a stopping actor's final batches), and they
  // are the run's data.
  std::string Remove(const ParticipantKey& key) EXCLUDES(mutex_);

  Identity Lookup(const ParticipantKey& key) const EXCLUDES(mutex_);
  // As Lookup for a sample just received: a member is marked as heard now;
  // an impostor takes the name over if its holder has been silent for
  // `takeover` (and a log line says so in *note).
  Identity Admit(const ParticipantKey& key, std::string* note = nullptr) EXCLUDES(mutex_);
  // As Lookup, but waits up to `wait` for an unknown key to be discovered
  // (a sample can overtake its writer's discovery callback by a moment).
  Identity LookupOrWait(const ParticipantKey& key, std::chrono::milliseconds wait) const
      EXCLUDES(mutex_);

  const std::string& run_id() const { return run_id_; }
  // Members holding their names, for tests and logs.
  std::vector<RunClaims> Members() const EXCLUDES(mutex_);

  static const char* VerdictName(Verdict v);

 private:
  struct Entry {
    RunClaims claims;
    uint64_t order = 0;  // discovery order: the earliest claimant holds a name
    bool departed = false;
    bool held_at_departure = false;
    std::chrono::steady_clock::time_point heard;  // discovery, then each admitted sample
  };
  static constexpr size_t kMaxDeparted = 4096;
  Identity LookupLocked(const ParticipantKey& key) const REQUIRES(mutex_);

  const std::string run_id_;
  const std::chrono::milliseconds takeover_;
  mutable Mutex mutex_;
  mutable CondVar changed_;  // signalled by Add
  std::map<ParticipantKey, Entry> entries_ GUARDED_BY(mutex_);
  std::map<std::string, ParticipantKey> holders_ GUARDED_BY(mutex_);  // process name -> holder
  uint64_t next_order_ GUARDED_BY(mutex_) = 0;
  size_t departed_ GUARDED_BY(mutex_) = 0;
};

}  // namespace airdrop
