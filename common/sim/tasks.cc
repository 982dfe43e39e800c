#include "common/sim/tasks.h"

#include "common/base/status.h"
#include "common/sim/tasks/drop.h"
#include "common/sim/tasks/guidance.h"
#include "common/sim/tasks/turn_round.h"

namespace airdrop {
namespace {

template <typename T>
constinit const T kTask{};

// The registry: one entry per task.
constinit const Task* const kTasks[] = {
    &kTask<TurnRoundTask>,
    &kTask<GuidanceTask>,
    &kTask<DropTask>,
};

// Built once: EnvParams() copies from it. The turn-round task's defaults;
// every other field reads as its schema default (config.proto), as
// config::DefaultConfig(TURN_ROUND) would set it.
const config::RunConfig& DefaultTurnRoundConfig() {
  static const config::RunConfig cfg = [] {
    config::RunConfig c;
    c.set_task(config::TURN_ROUND);
    TaskOf(config::TURN_ROUND).ApplyDefaults(&c);
    return c;
  }();
  return cfg;
}

}  // namespace

const Task& TaskOf(config::Task id) {
  if (id == config::TASK_UNSPECIFIED) id = config::TURN_ROUND;
  for (const Task* task : kTasks) {
    if (task->id() == id) return *task;
  }
  AIRDROP_CHECK(false && "a task without an entry in the registry");
  return *kTasks[0];
}

std::span<const Task* const> AllTasks() { return kTasks; }

int ObservationSize(const EnvParams& p) { return TaskOf(p.task).ObservationSize(p); }

// Declared with EnvParams (common/sim/dynamics.h); defined here, where the
// turn-round task's defaults are.
EnvParams::EnvParams() : EnvParams(DefaultTurnRoundConfig()) {}

}  // namespace airdrop
