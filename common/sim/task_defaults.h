// What each task (turn round, guidance, drop) sets in a run configuration
// before the schema defaults: the fields config.proto leaves without a
// [default] (episode length, wind, schedule, replay sizes, networks,
// reward), and the size of its observation. config::ResolveDefaults()
// (common/config/config.h) applies these first.
// Free functions without shared state: thread-safe.
#pragma once

#include "common/proto/config.pb.h"

namespace airdrop::config {

// Fills the unset task-dependent fields of `cfg` with the column of
// cfg->task() (turn round for TASK_UNSPECIFIED), with 0 for a reward weight
// the task's paper shaping does not use when reward.mode is paper (SPEC 3)
// and for w_heading / w_manoeuvre with reward.mode=progress. Set fields are
// never changed; other fields are left unset.
void ApplyTaskDefaults(RunConfig* cfg);

// Whether reward.mode=paper adds the heading factor h (turn round, Eq. 15)
// and the distance factor q (guidance, Eq. 16) for `task`; the manoeuvre
// factor m is in both. TASK_UNSPECIFIED is taken as turn round; drop, which
// has no paper mode, uses neither.
bool PaperModeUsesHeading(Task task);
bool PaperModeUsesDistance(Task task);

// dim(S) of `task` (SPEC 2: 2 for turn round, 3 for guidance; SPEC 6: 7 for
// drop, uav_env.h), plus drop's planner row with env.observe_planner and
// the three edge rays with env.observe_edges.
int ObservationDim(Task task, bool observe_edges, bool observe_planner = false);

}  // namespace airdrop::config
