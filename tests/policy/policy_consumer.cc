// A program outside the cluster flying a trained policy with the policy
// runtime alone (it links airdrop_policy and nothing else of airdrop's; the
// CTest policy.RuntimeLinksNoFastDds checks what it pulls in): one test
// episode of the policy's task, its outcome printed.
// Usage: policy_consumer POLICY_FILE [EPISODE]
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/policy/policy.h"
#include "common/sim/uav_env.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: policy_consumer POLICY_FILE [EPISODE]\n");
    return 2;
  }
  airdrop::StatusOr<airdrop::Policy> policy = airdrop::Policy::Load(argv[1]);
  if (!policy.ok()) {
    std::fprintf(stderr, "policy_consumer: %s\n", policy.status().message().c_str());
    return 1;
  }
  const airdrop::EnvParams& params = policy->params();
  const uint64_t episode = argc == 3 ? std::strtoull(argv[2], nullptr, 10) : 0;
  airdrop::VecEnv env(params, 1);
  env.Reset(0, policy->config().eval().seed(), episode);
  std::vector<float> observation(static_cast<size_t>(policy->observation_size()));
  airdrop::StepOutput out;
  float command = 0.0f;
  while (!env.over(0)) {
    if (airdrop::IsDecisionStep(env.state(0), params)) {
      policy->Observe(env.state(0), observation.data());
      command = policy->Act(observation.data());
    }
    env.Step(&command, &out);
  }
  const char* outcomes[] = {"none", "win", "out of bounds", "time-out"};
  std::printf("%s after %d steps\n", outcomes[static_cast<int>(out.outcome[0])],
              env.state(0).steps);
  return 0;
}
