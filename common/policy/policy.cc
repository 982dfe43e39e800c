#include "common/policy/policy.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <utility>

#include "common/base/file_io.h"
#include "common/sim/tasks.h"

namespace airdrop {
namespace {

// Columns per forward pass of ActBatch: airdrop-eval's batch, so that its
// Monte-Carlo test runs the network as it always has.
constexpr int kBatchWidth = 256;

// Keeps the first parse error for the message instead of logging it.
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (error_.empty()) {
      error_ = "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) +
               ": " + message;
    }
  }
  const std::string& error() const { return error_; }

 private:
  std::string error_;
};

}  // namespace

StatusOr<Policy> Policy::Load(const std::string& path) {
  std::string bytes;
  if (Status s = ReadFile(path, &bytes); !s.ok()) {
    return s;
  }
  model::PolicyProto proto;
  if (!proto.ParseFromString(bytes)) {
    return Status::Error(path + " is not a valid " + proto.GetTypeName());
  }
  return Make(proto, path);
}

StatusOr<Policy> Policy::FromProto(const model::PolicyProto& proto) {
  return Make(proto, "the policy");
}

StatusOr<Policy> Policy::Make(const model::PolicyProto& proto, const std::string& name) {
  Policy policy;
  if (proto.config_text().empty()) {
    return Status::Error(name + " holds no configuration (its config_text is empty)");
  }
  google::protobuf::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(proto.config_text(), &policy.config_)) {
    return Status::Error(name + " holds no valid configuration (" + errors.error() + ")");
  }
  if (policy.config_.task() == config::TASK_UNSPECIFIED) {
    return Status::Error(name + " holds a configuration that names no task");
  }
  policy.task_ = &TaskOf(policy.config_.task());
  policy.params_ = EnvParams::ForEvaluation(policy.config_);
  policy.observation_size_ = policy.task_->ObservationSize(policy.params_);
  policy.note_ = proto.note();

  if (!proto.has_actor()) {
    return Status::Error(name + " holds no network");
  }
  StatusOr<Mlp> actor = Mlp::FromProto(proto.actor(), kBatchWidth);
  if (!actor.ok()) {
    return Status::Error(name + ": " + actor.status().message());
  }
  if (actor->input_dim() != policy.observation_size_ || actor->output_dim() != 1) {
    return Status::Error(name + ": network shape does not fit task " + policy.task_->name() +
                         " (the network maps " + std::to_string(actor->input_dim()) + " rows to " +
                         std::to_string(actor->output_dim()) + "; the task observes " +
                         std::to_string(policy.observation_size_) + " rows and takes one command)");
  }
  policy.actor_ = std::move(actor).value();
  return policy;
}

void Policy::Observe(const UavState& state, float* observation) const {
  task_->Observe(state, LineOfSightOf(state), params_, observation);
}

float Policy::Act(const float* observation) {
  return actor_.Forward(ConstMatrixMap(observation, observation_size_, 1))(0, 0);
}

void Policy::ActBatch(const float* observations, int count, float* commands) {
  const ConstMatrixMap all(observations, observation_size_, count);
  for (int c = 0; c < count; c += kBatchWidth) {
    const int width = std::min(kBatchWidth, count - c);
    const auto out = actor_.Forward(all.middleCols(c, width));
    for (int j = 0; j < width; ++j) commands[c + j] = out(0, j);
  }
}

}  // namespace airdrop
