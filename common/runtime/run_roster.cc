#include "common/runtime/run_roster.h"

#include <utility>

namespace airdrop {

RunRoster::RunRoster(std::string run_id, std::chrono::milliseconds takeover)
    : run_id_(std::move(run_id)), takeover_(takeover) {}

const char* RunRoster::VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kMember:
      return "member";
    case Verdict::kForeign:
      return "not of this run";
    case Verdict::kImpostor:
      return "impostor (another participant holds its name)";
    case Verdict::kUnknown:
      return "unknown participant";
  }
  return "?";
}

std::string RunRoster::Add(const ParticipantKey& key, const RunClaims& claims) {
  MutexLock lock(mutex_);
  std::string line;
  auto it = entries_.find(key);
  if (it != entries_.end() && it->second.departed) {  // back under the same identity: a new entry
    entries_.erase(it);
    --departed_;
    it = entries_.end();
  }
  if (it == entries_.end()) {
    it = entries_
             .emplace(key,
                      Entry{claims, next_order_++, false, false, std::chrono::steady_clock::now()})
             .first;
  } else {
    // A changed announcement: give up a name it held under other claims.
    const std::string& old = it->second.claims.process;
    if (auto h = holders_.find(old);
        h != holders_.end() && h->second == key && old != claims.process) {
      holders_.erase(h);
    }
    it->second.claims = claims;
  }
  if (claims.run_id == run_id_ && !claims.process.empty()) {
    auto [h, inserted] = holders_.emplace(claims.process, key);
    if (!inserted && h->second != key) {
      const RunClaims& holder = entries_.at(h->second).claims;
      line = "participant '" + claims.name + "' claims to be " + claims.process + " of run " +
             run_id_ + ", which participant '" + holder.name +
             "' already is: its samples are ignored until that one leaves the domain";
    }
  }
  changed_.NotifyAll();
  return line;
}

std::string RunRoster::Remove(const ParticipantKey& key) {
  MutexLock lock(mutex_);
  auto it = entries_.find(key);
  if (it == entries_.end() || it->second.departed) return "";
  const std::string process = it->second.claims.process;
  const bool held = [&]() REQUIRES(mutex_) {
    auto h = holders_.find(process);
    return h != holders_.end() && h->second == key;
  }();
  it->second.departed = true;
  it->second.held_at_departure = held;
  // Bounded memory: forget the oldest departed participants.
  if (++departed_ > kMaxDeparted) {
    auto oldest = entries_.end();
    for (auto e = entries_.begin(); e != entries_.end(); ++e) {
      if (e->second.departed && e != it &&
          (oldest == entries_.end() || e->second.order < oldest->second.order)) {
        oldest = e;
      }
    }
    if (oldest != entries_.end()) {
      entries_.erase(oldest);
      --departed_;
    }
  }
  if (!held) return "";
  holders_.erase(process);
  // The earliest remaining claimant of the name takes it over.
  const std::pair<const ParticipantKey, Entry>* next = nullptr;
  for (const auto& e : entries_) {
    if (!e.second.departed && e.second.claims.run_id == run_id_ &&
        e.second.claims.process == process &&
        (next == nullptr || e.second.order < next->second.order)) {
      next = &e;
    }
  }
  if (next == nullptr) return "";
  holders_[process] = next->first;
  return "participant '" + next->second.claims.name + "' is now " + process + " of run " + run_id_ +
         " (the earlier one left the domain)";
}

RunRoster::Identity RunRoster::LookupLocked(const ParticipantKey& key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) return {};
  const RunClaims& c = it->second.claims;
  if (c.run_id != run_id_ || c.process.empty()) return {Verdict::kForeign, c};
  if (it->second.departed) {
    return {it->second.held_at_departure ? Verdict::kMember : Verdict::kImpostor, c};
  }
  const auto h = holders_.find(c.process);
  return {h != holders_.end() && h->second == key ? Verdict::kMember : Verdict::kImpostor, c};
}

RunRoster::Identity RunRoster::Lookup(const ParticipantKey& key) const {
  MutexLock lock(mutex_);
  return LookupLocked(key);
}

RunRoster::Identity RunRoster::LookupOrWait(const ParticipantKey& key,
                                            std::chrono::milliseconds wait) const {
  MutexLock lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + wait;
  Identity id;
  changed_.WaitUntil(mutex_, deadline, [&]() REQUIRES(mutex_) {
    id = LookupLocked(key);
    return id.verdict != Verdict::kUnknown;
  });
  return id;
}

RunRoster::Identity RunRoster::Admit(const ParticipantKey& key, std::string* note) {
  MutexLock lock(mutex_);
  Identity id = LookupLocked(key);
  const auto now = std::chrono::steady_clock::now();
  auto it = entries_.find(key);
  if (id.verdict == Verdict::kImpostor && it != entries_.end() && !it->second.departed) {
    auto h = holders_.find(id.claims.process);
    if (h != holders_.end()) {
      const Entry& holder = entries_.at(h->second);
      if (now - holder.heard > takeover_) {
        if (note) {
          *note = "participant '" + id.claims.name + "' is now " + id.claims.process + " of run " +
                  run_id_ + " (nothing heard from '" + holder.claims.name + "' for " +
                  std::to_string(
                      std::chrono::duration_cast<std::chrono::milliseconds>(now - holder.heard)
                          .count()) +
                  " ms: restarted)";
        }
        h->second = key;
        id.verdict = Verdict::kMember;
      }
    }
  }
  if (id.verdict == Verdict::kMember && it != entries_.end()) it->second.heard = now;
  return id;
}

std::vector<RunClaims> RunRoster::Members() const {
  MutexLock lock(mutex_);
  std::vector<RunClaims> out;
  for (const auto& [process, key] : holders_) out.push_back(entries_.at(key).claims);
  return out;
}

}  // namespace airdrop
