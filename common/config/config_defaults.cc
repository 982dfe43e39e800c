// Defaults of the run configuration: ResolveDefaults() / DefaultConfig()
// (common/config/config.h). Each task's own defaults come from the task
// (common/sim/task.h, Task::ApplyDefaults); schema defaults live in
// common/proto/config.proto as [default = ...].
#include "common/config/config.h"
#include "common/config/config_reflect.h"
#include "common/sim/tasks.h"

namespace airdrop::config {

RunConfig DefaultConfig(Task task) {
  RunConfig cfg;
  cfg.set_task(task);
  ResolveDefaults(&cfg);
  return cfg;
}

void ResolveDefaults(RunConfig* cfg) {
  TaskOf(cfg->task()).ApplyDefaults(cfg);
  // Derived for every task: replay.min_size = replay.batch_size, and a
  // rate-limiter tolerance of 16 batches (with 2 batches of lead the
  // cluster's processes took turns waiting on each other; 16 lets the
  // learner ask for several minibatches per message and the actors run a
  // few episodes' steps ahead, and the ratio over the run stays exact).
  ReplayConfig* replay = cfg->mutable_replay();
  if (!replay->has_min_size()) {
    replay->set_min_size(replay->batch_size());
  }
  if (!replay->has_samples_per_insert_tolerance()) {
    replay->set_samples_per_insert_tolerance(16.0 * replay->batch_size());
  }

  reflect::FillSchemaDefaults(cfg);
}

}  // namespace airdrop::config
