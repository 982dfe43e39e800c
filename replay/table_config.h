// Builds the replay table a RunConfig asks for: capacity D, alpha (0 for
// UER: the same code, spec §4), eps, and the rate limiter of k samples per K
// inserts with its tolerance. Shared by the in-process trainer and the
// replay service so both apply the same rules. Fails with the problems
// config::ValidateReplay (common/config/config_validate.h) finds in cfg.replay(),
// the same messages as config validation gives ("replay.alpha must be in
// [0, 1] (got 1.5)").
#pragma once

#include <memory>

#include "common/base/status.h"
#include "common/proto/config.pb.h"
#include "replay/replay_table.h"

namespace airdrop::replay {

StatusOr<std::unique_ptr<ReplayTable>> MakeReplayTable(const config::RunConfig& cfg, int state_dim);

}  // namespace airdrop::replay
