// The classical baselines a learned policy is measured against, as
// BatchPolicy objects (common/rl/evaluation.h): spec §5's proportional heading
// controller, and the drop task's Dubins planner (common/sim/drop_planner.h).
// Thread-safety: the policies hold no state between calls; each may be
// called from any one thread at a time (like every BatchPolicy).
#pragma once

#include "common/rl/evaluation.h"
#include "common/sim/drop_planner.h"
#include "common/sim/uav_env.h"

namespace airdrop {

// The environment a baseline (ProportionalPolicy, DubinsDropPolicy) is
// tested in: `params` with action_repeat 1. Action repeat is the learned
// agent's (drop's default holds for 4 steps); a baseline controller decides
// every step, at its best, whatever the task's default.
EnvParams BaselineParams(EnvParams params);

// spec §5 reference controller: N_s = clip(delta_psi * v / (g T)).
BatchPolicy ProportionalPolicy(const EnvParams& params);

// The planner as a BatchPolicy, used like ProportionalPolicy: one action per
// observation column of the drop task.
BatchPolicy DubinsDropPolicy(const EnvParams& params, const DubinsPolicyOptions& options = {});

}  // namespace airdrop
