#include "common/runtime/peer_tracker.h"

#include <cstdio>

namespace airdrop {

PeerTracker::PeerTracker(const std::vector<std::string>& required_roles, PeerTrackerOptions options,
                         double now)
    : options_(options) {
  for (const std::string& role : required_roles) {
    Role& r = roles_[role];
    r.required = true;
    r.missing_since = now;
  }
}

void PeerTracker::Observe(const std::string& role, const std::string& process, uint64_t incarnation,
                          double now) {
  Process& p = processes_[process];
  Role& r = roles_[role];
  if (p.incarnation != 0 && p.incarnation != incarnation && p.role == role) {
    ++r.restarts;
    r.restarted_process = process;
  }
  p.role = role;
  p.incarnation = incarnation;
  p.last_heard = now;
  if (now >= r.newest_heard) {
    r.newest_heard = now;
    r.newest_incarnation = incarnation;
  }
}

std::vector<PeerTracker::Event> PeerTracker::Update(double now) {
  std::vector<Event> events;
  if (last_update_ >= 0 && now - last_update_ > options_.lost_after_s) {
    char detail[64];
    std::snprintf(detail, sizeof(detail), "for %.1f s", now - last_update_);
    events.push_back({Event::Kind::kSelfPaused, "", detail, false, now - last_update_});
  }
  last_update_ = now;
  for (auto& [name, role] : roles_) {
    if (role.restarts > role.restarts_reported) {
      role.restarts_reported = role.restarts;
      events.push_back({Event::Kind::kRestarted, name, role.restarted_process});
    }
    if (!role.required) continue;
    std::string heard_process;
    for (const auto& [process_name, process] : processes_) {
      if (process.role == name && now - process.last_heard <= options_.lost_after_s) {
        heard_process = process_name;
        break;
      }
    }
    const bool alive = !heard_process.empty();
    if (alive && !role.alive) {
      char detail[160];
      std::snprintf(detail, sizeof(detail), "%s after %.1f s", heard_process.c_str(),
                    now - role.missing_since);
      if (role.reported_missing) {
        events.push_back({Event::Kind::kBack, name, detail, !role.ever_alive});
      }
      role.reported_missing = false;
      role.ever_alive = true;
    } else if (!alive && role.alive) {
      role.missing_since = now;
    }
    if (!alive && !role.reported_missing) {
      role.reported_missing = true;
      const bool never_seen = role.newest_heard < 0;
      events.push_back(
          {Event::Kind::kLost, name, never_seen ? "not seen yet" : "no heartbeat", never_seen});
    }
    role.alive = alive;
    if (!alive && !gave_up_ && now - role.missing_since >= options_.give_up_after_s) {
      gave_up_ = true;
      char detail[96];
      std::snprintf(detail, sizeof(detail), "missing for %.0f s", now - role.missing_since);
      events.push_back({Event::Kind::kGaveUp, name, detail});
    }
  }
  return events;
}

bool PeerTracker::Alive(const std::string& role) const {
  const auto it = roles_.find(role);
  return it != roles_.end() && it->second.alive;
}

bool PeerTracker::AllAlive() const {
  for (const auto& [name, role] : roles_) {
    if (role.required && !role.alive) return false;
  }
  return true;
}

std::string PeerTracker::Missing() const {
  std::string out;
  for (const auto& [name, role] : roles_) {
    if (role.required && !role.alive) out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

uint64_t PeerTracker::Incarnation(const std::string& role) const {
  const auto it = roles_.find(role);
  return it == roles_.end() ? 0 : it->second.newest_incarnation;
}

double PeerTracker::LastHeard(const std::string& process, uint64_t incarnation) const {
  const auto it = processes_.find(process);
  if (it == processes_.end() || it->second.incarnation != incarnation) return -1.0;
  return it->second.last_heard;
}

uint64_t PeerTracker::Restarts(const std::string& role) const {
  const auto it = roles_.find(role);
  return it == roles_.end() ? 0 : it->second.restarts;
}

}  // namespace airdrop
