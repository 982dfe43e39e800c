// The policy runtime: a trained policy (policy.pb, model::PolicyProto) flown
// by a program outside the cluster. It reads the actor network and the
// configuration the policy was trained with, writes the observation the
// network reads from a UAV's state with the very code the environment
// observes with (the task's, common/sim/task.h), and runs the network for
// the command. It needs the model, the network and the schemas only: no
// transport and no configuration pipeline (the saved configuration is read
// as it was written, not resolved or checked again).
//
//   StatusOr<Policy> policy = Policy::Load("runs/drop/policy.pb");
//   std::vector<float> observation(policy->observation_size());
//   policy->Observe(state, observation.data());
//   const float command = policy->Act(observation.data());  // N_s / Ny_max
//
// Thread-safety: Load and FromProto are free of shared state. A Policy's
// const methods (params, observation_size, Observe) may run concurrently;
// Act and ActBatch run the network in the Policy's own buffers, so one
// thread at a time per object: give each thread its own copy (a Policy is a
// value type).
#pragma once

#include <string>

#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"
#include "common/proto/model.pb.h"
#include "common/sim/dynamics.h"
#include "common/sim/task.h"

namespace airdrop {

class Policy {
 public:
  // Reads a policy file. Fails naming the file when it is missing or
  // unreadable, is not a PolicyProto (garbage, cut short), holds no
  // configuration or one that does not parse or names no task, or holds a
  // network that is invalid or whose shape does not fit the task's
  // observation and one command.
  static StatusOr<Policy> Load(const std::string& path);
  // The same checks on a policy in memory.
  static StatusOr<Policy> FromProto(const model::PolicyProto& proto);

  // The configuration the policy was trained with, as saved.
  const config::RunConfig& config() const { return config_; }
  // Its environment as a test flies it (EnvParams::ForEvaluation):
  // action_repeat says every how many steps the policy decides.
  const EnvParams& params() const { return params_; }
  const Task& task() const { return *task_; }
  // What the policy file says of itself ("best validation 0.995 at episode 800").
  const std::string& note() const { return note_; }

  // The rows of the observation (the actor's input size).
  int observation_size() const { return observation_size_; }
  // Writes observation_size() floats for `state`: exactly the rows the
  // environment gave the policy in training (Task::Observe).
  void Observe(const UavState& state, float* observation) const;

  // The command for one observation (observation_size() floats): the
  // actor's forward pass, in [-1, 1] (N_s / Ny_max).
  float Act(const float* observation);
  // The commands for `count` observations, column after column
  // (observation_size() x count, column-major), in batches of 256 columns,
  // as the training code's evaluation runs the network (common/rl/evaluation.h
  // MlpPolicy). One column's command may differ from Act's in the last bits
  // (about 1e-7): Eigen rounds a matrix-vector product apart from a
  // matrix-matrix one.
  void ActBatch(const float* observations, int count, float* commands);

 private:
  Policy() = default;
  static StatusOr<Policy> Make(const model::PolicyProto& proto, const std::string& name);

  config::RunConfig config_;
  EnvParams params_;
  const Task* task_ = nullptr;
  std::string note_;
  int observation_size_ = 0;
  Mlp actor_;
};

}  // namespace airdrop
