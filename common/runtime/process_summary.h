// Reading and writing the per-process exit summaries (model.proto
// ProcessSummary) as JSON files, and turning a summary into the status
// message every process publishes.
#pragma once

#include <string>

#include "common/base/status.h"
#include "common/proto/model.pb.h"

namespace airdrop {

// The summary as the JSON of its file, and back.
StatusOr<std::string> SummaryToJson(const model::ProcessSummary& summary);
StatusOr<model::ProcessSummary> SummaryFromJson(const std::string& json);
// The file a summary is written to in a run folder: "replay.json",
// "learner.json", "actor-3.<incarnation hex>.json" (one per incarnation, so a
// restarted actor never overwrites the accounting of its earlier life).
std::string SummaryFileName(const model::ProcessSummary& summary);

Status WriteSummaryJson(const std::string& path, const model::ProcessSummary& summary);
StatusOr<model::ProcessSummary> ReadSummaryJson(const std::string& path);
// Sets cpu_user_seconds and cpu_system_seconds from getrusage (this
// process, all threads, so far).
void FillCpuTimes(model::ProcessSummary* summary);
// Adds `n` to dropped_by_reason[reason] and to transitions_dropped.
void CountDropped(model::ProcessSummary* summary, const std::string& reason, uint64_t n);

}  // namespace airdrop
