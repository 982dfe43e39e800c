#include "common/dds/peer_watch.h"

#include <spdlog/spdlog.h>

#include <limits>
#include <thread>

namespace airdrop::dds {

PeerWatch::PeerWatch(Participant& participant, std::string self, uint64_t self_incarnation,
                     const std::vector<std::string>& required_roles, PeerTrackerOptions options)
    : self_(std::move(self)),
      self_incarnation_(self_incarnation),
      start_(std::chrono::steady_clock::now()),
      reader_(participant, kStatus.name, kPeersProfile),
      gate_(participant, std::string(kStatus.name), {"replay", "learner", "actor"}),
      tracker_(required_roles, options, 0.0),
      give_up_after_s_(options.give_up_after_s),
      lease_s_(participant.lease_duration_s()) {}

double PeerWatch::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

const msg::ProcessStatus* PeerWatch::Latest(const std::string& role) const {
  const auto it = latest_.find(role);
  return it == latest_.end() ? nullptr : &it->second;
}

double PeerWatch::SecondsSinceHeard(const std::string& process, uint64_t incarnation) const {
  const double heard = tracker_.LastHeard(process, incarnation);
  return heard < 0 ? std::numeric_limits<double>::infinity() : Now() - heard;
}

void PeerWatch::Take() {
  ParticipantKey sender;
  while (reader_.TakeNext(sample_, &sender)) {
    if (sample_.incarnation() == self_incarnation_) continue;
    // Who sent it is the publication's identity (discovery), not the
    // sample's own process and role fields: a heartbeat from outside the
    // run, or from a participant posing as a member, is ignored.
    const RunClaims* claims = gate_.Admit(sender);
    if (claims == nullptr) continue;
    if (sample_.role() != claims->role || sample_.process() != claims->process ||
        sample_.incarnation() != claims->incarnation) {
      gate_.Ignore(sender, "status names another process than its sender");
      continue;
    }
    tracker_.Observe(claims->role, claims->process, claims->incarnation, Now());
    latest_[claims->role] = sample_;
  }
}

std::vector<PeerTracker::Event> PeerWatch::Poll() {
  Take();
  // How long the whole process stood still since the last Poll (its clock
  // thread stopped too), as against how long this loop did not poll.
  const double stopped_s = pause_clock_.TakeLongestStop();
  std::vector<PeerTracker::Event> events = tracker_.Update(Now());
  for (const PeerTracker::Event& e : events) {
    switch (e.kind) {
      case PeerTracker::Event::Kind::kLost:
        if (e.never_seen) {
          spdlog::info("{}: waiting for {} ({})", self_, e.role, e.detail);
        } else {
          spdlog::warn("{}: waiting for {} ({})", self_, e.role, e.detail);
        }
        break;
      case PeerTracker::Event::Kind::kBack:
        spdlog::info("{}: {} {} ({})", self_, e.role, e.never_seen ? "found" : "is back", e.detail);
        break;
      case PeerTracker::Event::Kind::kRestarted:
        spdlog::info("{}: {} restarted ({}, new incarnation)", self_, e.role, e.detail);
        break;
      case PeerTracker::Event::Kind::kSelfPaused:
        if (stopped_s <= lease_s_ && e.seconds > lease_s_) {
          // The process ran (Fast DDS's threads asserted its lease); only
          // this loop was held up. The peers kept this participant.
          spdlog::warn(
              "{}: this process's loop did not poll its peers {} (the process itself stood "
              "still at most {:.1f} s, within the DDS lease of {:.0f} s: it stays)",
              self_, e.detail, stopped_s, lease_s_);
        } else if (e.seconds > lease_s_) {
          rejoin_needed_ = true;
          spdlog::warn(
              "{}: this process was paused {}, longer than the DDS lease ({:.0f} s): its peers "
              "dropped it; saving state and exiting (code {}) to rejoin as a new incarnation",
              self_, e.detail, lease_s_, kRejoinExitCode);
        } else {
          spdlog::warn("{}: this process was paused {}; peers may have dropped what was in flight",
                       self_, e.detail);
        }
        break;
      case PeerTracker::Event::Kind::kGaveUp:
        give_up_message_ = "no heartbeat from " + e.role + " (" + e.detail + ", --peer-timeout " +
                           std::to_string(static_cast<int>(give_up_after_s_)) + " s)";
        spdlog::error("{}: giving up: {}", self_, give_up_message_);
        break;
    }
  }
  return events;
}

bool PeerWatch::WaitForAll(const std::function<bool()>& stop_requested) {
  while (true) {
    Poll();
    if (tracker_.AllAlive()) return true;
    if (tracker_.gave_up() || stop_requested()) return false;
    reader_.Wait(std::chrono::milliseconds(50));
  }
}

}  // namespace airdrop::dds
