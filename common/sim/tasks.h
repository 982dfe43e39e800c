// The registry of the environment's tasks (common/sim/task.h): the one
// object of each, by the configuration's id. Kept apart from task.h, which
// the tasks include.
//
// Thread-safety: the tasks are immutable and constant-initialised: safe
// from any thread, also during static initialisation.
#pragma once

#include <span>

#include "common/proto/config.pb.h"
#include "common/sim/dynamics.h"
#include "common/sim/task.h"

namespace airdrop {

// The task of `id`. TASK_UNSPECIFIED is read as turn round, as the
// defaults read it (config::Validate refuses it in a configuration).
const Task& TaskOf(config::Task id);

// Every task, in the order of their ids.
std::span<const Task* const> AllTasks();

// dim(S): TaskOf(p.task).ObservationSize(p) (spec §2: 2 for turn round, 3 for
// guidance; spec §6: 7 for drop, 8 with its planner row), plus the three edge
// rays with observe_edges.
int ObservationSize(const EnvParams& p);

}  // namespace airdrop
