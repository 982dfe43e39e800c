#include "learner/episode_ledger.h"

#include <algorithm>
#include <cmath>

namespace airdrop {

// Episodes of a vectorised actor finish out of order; no actor is this far
// ahead of its newest report.
constexpr uint64_t kEpisodeLead = 4096;

const char* VerdictText(EpisodeVerdict verdict) {
  switch (verdict) {
    case EpisodeVerdict::kAccepted:
      return "accepted";
    case EpisodeVerdict::kStepsOutOfRange:
      return "steps outside [1, env.max_steps]";
    case EpisodeVerdict::kWonAndOutOfBounds:
      return "both won and out of bounds";
    case EpisodeVerdict::kRewardOutOfBounds:
      return "total reward outside the bound of the reward configuration";
    case EpisodeVerdict::kFarFromNewest:
      return "episode number far from the newest one";
  }
  return "unknown verdict";
}

EpisodeVerdict EpisodeLedger::Judge(const EpisodeReport& e) const {
  if (e.steps < 1 || e.steps > static_cast<uint32_t>(limits_.max_steps)) {
    return EpisodeVerdict::kStepsOutOfRange;
  }
  if (e.win && e.out_of_bounds) return EpisodeVerdict::kWonAndOutOfBounds;
  if (!std::isfinite(e.total_reward) ||
      e.total_reward < e.steps * std::min(0.0, limits_.reward_lo) ||
      e.total_reward > e.steps * std::max(0.0, limits_.reward_hi)) {
    return EpisodeVerdict::kRewardOutOfBounds;
  }
  if (e.actor_episode > newest(e.incarnation) + kEpisodeLead + limits_.envs_per_actor) {
    return EpisodeVerdict::kFarFromNewest;
  }
  return EpisodeVerdict::kAccepted;
}

EpisodeVerdict EpisodeLedger::Admit(const EpisodeReport& report) {
  const EpisodeVerdict verdict = Judge(report);
  if (verdict == EpisodeVerdict::kAccepted) {
    uint64_t& newest = newest_[report.incarnation];
    newest = std::max(newest, report.actor_episode);
  } else {
    ++rejected_;
    ++rejections_[verdict];
  }
  return verdict;
}

uint64_t EpisodeLedger::rejected(EpisodeVerdict verdict) const {
  const auto it = rejections_.find(verdict);
  return it == rejections_.end() ? 0 : it->second;
}

uint64_t EpisodeLedger::newest(uint64_t incarnation) const {
  const auto it = newest_.find(incarnation);
  return it == newest_.end() ? 0 : it->second;
}

}  // namespace airdrop
