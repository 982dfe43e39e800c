#include "common/dds/sample_gate.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

namespace airdrop::dds {

SampleGate::SampleGate(const Participant& participant, std::string topic,
                       std::vector<std::string> roles)
    : participant_(participant), topic_(std::move(topic)), roles_(std::move(roles)) {}

const RunClaims* SampleGate::Admit(const ParticipantKey& sender) {
  // A sample can overtake its writer's discovery by a moment: wait briefly.
  participant_.roster().LookupOrWait(sender, std::chrono::milliseconds(100));
  std::string note;
  const RunRoster::Identity id = participant_.mutable_roster().Admit(sender, &note);
  if (!note.empty()) spdlog::info("{}: {}", participant_.name(), note);
  std::string reason;
  if (id.verdict != RunRoster::Verdict::kMember) {
    reason = RunRoster::VerdictName(id.verdict);
  } else if (std::find(roles_.begin(), roles_.end(), id.claims.role) == roles_.end()) {
    reason = "written by a " +
             (id.claims.role.empty() ? std::string("process without a role") : id.claims.role);
  }
  claims_ = id.claims;
  if (reason.empty()) return &claims_;
  Ignore(sender, reason);
  return nullptr;
}

void SampleGate::Ignore(const ParticipantKey& sender, const std::string& reason) {
  const std::string key = topic_ + ": " + reason;
  ++ignored_[key];
  ++total_;
  last_reason_ = key;
  if (logged_.emplace(sender, reason).second) {
    const RunRoster::Identity id = participant_.roster().Lookup(sender);
    spdlog::warn("{}: ignoring samples on {} from participant '{}' ({}): {}", participant_.name(),
                 topic_, id.claims.name.empty() ? "?" : id.claims.name,
                 id.claims.run_id.empty() ? "no run" : "run " + id.claims.run_id, reason);
  }
}

}  // namespace airdrop::dds
