#include "common/rl/baselines.h"

#include <algorithm>

#include "common/base/status.h"
#include "common/sim/geometry.h"
#include "common/sim/tasks.h"

namespace airdrop {

EnvParams BaselineParams(EnvParams params) {
  params.action_repeat = 1;
  return params;
}

BatchPolicy ProportionalPolicy(const EnvParams& params) {
  const double gain = params.speed / (params.gravity * params.step_s);
  // The row of delta_psi / pi in the task's observation.
  const int heading_row = TaskOf(params.task).HeadingErrorRow();
  const double ny_max = params.ny_max;
  return [gain, heading_row, ny_max](const ConstMatrixMap& obs, float* actions) {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      const double delta_psi = static_cast<double>(obs(heading_row, j)) * kPi;
      const double ns = std::clamp(delta_psi * gain, -ny_max, ny_max);
      actions[j] = static_cast<float>(ns / ny_max);
    }
  };
}

BatchPolicy DubinsDropPolicy(const EnvParams& params, const DubinsPolicyOptions& options) {
  const DubinsDropPlanner planner(params, options);
  return [planner](const ConstMatrixMap& obs, float* actions) {
    AIRDROP_CHECK(obs.rows() >= kDropPlannerObservationRows);
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      actions[j] = static_cast<float>(planner.Action(obs.col(j).data()));
    }
  };
}

}  // namespace airdrop
