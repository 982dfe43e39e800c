#include "common/dds/summaries.h"

#include <spdlog/spdlog.h>

#include "common/runtime/process_summary.h"

namespace airdrop::dds {

SummaryPublisher::SummaryPublisher(Participant& participant) : writer_(participant, kSummaries) {}

bool SummaryPublisher::Publish(const model::ProcessSummary& summary,
                               std::chrono::milliseconds wait) {
  auto json = SummaryToJson(summary);
  if (!json.ok() || json->size() > msg::MAX_SUMMARY_BYTES) return false;
  msg::ExitSummary sample;
  sample.process(summary.process());
  sample.role(summary.role());
  sample.incarnation(summary.incarnation());
  sample.text().assign(json->begin(), json->end());
  if (!writer_.Write(sample)) return false;
  return writer_.WaitForAcknowledgments(wait);
}

SummaryCollector::SummaryCollector(Participant& participant)
    : participant_(participant),
      reader_(participant, kSummaries),
      gate_(participant, std::string(kSummaries.name), {"replay", "actor"}) {}

void SummaryCollector::Drain(const std::string& dir) {
  msg::ExitSummary sample;
  ParticipantKey sender{};
  while (reader_.TakeNext(sample, &sender)) {
    const RunClaims* claims = gate_.Admit(sender);
    if (claims == nullptr) continue;
    if (sample.process() != claims->process || sample.role() != claims->role ||
        sample.incarnation() != claims->incarnation) {
      gate_.Ignore(sender, "process, role or incarnation differ from the sender's");
      continue;
    }
    auto summary = SummaryFromJson(std::string(sample.text().begin(), sample.text().end()));
    if (!summary.ok() || summary->process() != claims->process || summary->role() != claims->role ||
        summary->incarnation() != claims->incarnation) {
      gate_.Ignore(sender, "summary unreadable or not the sender's");
      continue;
    }
    delivered_.insert({summary->process(), summary->incarnation()});
    if (Status s = WriteSummaryJson(dir + "/" + SummaryFileName(*summary), *summary); !s.ok()) {
      spdlog::error("learner: {}", s.message());
      continue;
    }
    ++written_;
  }
}

int SummaryCollector::Collect(const std::string& dir, std::chrono::milliseconds timeout,
                              const std::function<bool(const RunClaims&)>& still_there) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    Drain(dir);
    std::string pending;
    for (const RunClaims& member : participant_.roster().Members()) {
      if (member.role != "replay" && member.role != "actor") continue;
      if (still_there && !still_there(member)) continue;
      if (delivered_.count({member.process, member.incarnation}) == 0) {
        pending += " " + member.process;
      }
    }
    if (pending.empty()) break;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      spdlog::warn(
          "learner: no exit summary from{} within {} ms (report.json counts only what arrived)",
          pending, timeout.count());
      break;
    }
    reader_.Wait(std::min<std::chrono::steady_clock::duration>(deadline - now,
                                                               std::chrono::milliseconds(100)));
  }
  return written_;
}

}  // namespace airdrop::dds
