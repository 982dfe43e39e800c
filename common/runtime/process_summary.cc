#include "common/runtime/process_summary.h"

#include <google/protobuf/util/json_util.h>
#include <sys/resource.h>

#include "common/base/file_io.h"
#include "common/runtime/incarnation.h"

namespace airdrop {

StatusOr<std::string> SummaryToJson(const model::ProcessSummary& summary) {
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(summary, &json, options).ok()) {
    return Status::Internal("cannot serialise the summary of " + summary.process());
  }
  return json + "\n";
}

StatusOr<model::ProcessSummary> SummaryFromJson(const std::string& json) {
  model::ProcessSummary summary;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &summary);
  if (!status.ok()) return Status::InvalidArgument(std::string(status.message()));
  return summary;
}

std::string SummaryFileName(const model::ProcessSummary& summary) {
  if (summary.role() == "actor") {
    return summary.process() + "." + IncarnationHex(summary.incarnation()) + ".json";
  }
  return summary.role() + ".json";
}

Status WriteSummaryJson(const std::string& path, const model::ProcessSummary& summary) {
  auto json = SummaryToJson(summary);
  if (!json.ok()) {
    return Status::FromCode(json.status().code(), json.status().message() + " for " + path);
  }
  return WriteFileAtomic(path, *json);
}

StatusOr<model::ProcessSummary> ReadSummaryJson(const std::string& path) {
  std::string text;
  AIRDROP_RETURN_IF_ERROR(ReadFile(path, &text));
  auto summary = SummaryFromJson(text);
  // A file that does not parse is damaged (this program wrote it whole).
  if (!summary.ok()) return Status::DataLoss(path + ": " + summary.status().message());
  return summary;
}

void FillCpuTimes(model::ProcessSummary* summary) {
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) != 0) return;
  auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  summary->set_cpu_user_seconds(seconds(usage.ru_utime));
  summary->set_cpu_system_seconds(seconds(usage.ru_stime));
}

void CountDropped(model::ProcessSummary* summary, const std::string& reason, uint64_t n) {
  if (n == 0) return;
  (*summary->mutable_dropped_by_reason())[reason] += n;
  summary->set_transitions_dropped(summary->transitions_dropped() + n);
}

}  // namespace airdrop
