// EpisodeLedger: which episode reports of the actors the learner counts.
// A report must be one an episode of this task can be: steps in
// [1, env.max_steps], not both won and out of bounds, a total reward within
// steps times the bounds of one transition's reward (common/sim/uav_env.h
// ValueBounds). Per actor incarnation the ledger keeps the newest episode
// number: a vectorised actor's episodes finish out of order, so only a
// number far beyond the newest (more than 4096 + envs_per_actor ahead) is
// impossible. Rejections are counted by verdict; their report keys are
// VerdictText.
// Thread-safety: none (a value type); owned by the learner's loop.
#pragma once

#include <cstdint>
#include <map>

namespace airdrop {

struct EpisodeLimits {
  int max_steps = 0;                    // env.max_steps
  double reward_lo = 0, reward_hi = 0;  // one transition's reward
  uint64_t envs_per_actor = 1;          // schedule.envs_per_actor
};

// An episode report as plain values.
struct EpisodeReport {
  uint64_t incarnation = 0;  // the actor's
  uint64_t actor_episode = 0;
  uint32_t steps = 0;
  bool win = false, out_of_bounds = false;
  float total_reward = 0;
};

enum class EpisodeVerdict {
  kAccepted,
  kStepsOutOfRange,
  kWonAndOutOfBounds,
  kRewardOutOfBounds,
  kFarFromNewest,
};

// The report key of a rejection ("steps outside [1, env.max_steps]", ...).
const char* VerdictText(EpisodeVerdict verdict);

class EpisodeLedger {
 public:
  explicit EpisodeLedger(EpisodeLimits limits) : limits_(limits) {}

  // Judges a report; an accepted one may raise its actor's newest episode.
  EpisodeVerdict Admit(const EpisodeReport& report);

  uint64_t rejected() const { return rejected_; }
  uint64_t rejected(EpisodeVerdict verdict) const;
  // The newest episode number accepted from an actor incarnation (0: none).
  uint64_t newest(uint64_t incarnation) const;

 private:
  EpisodeVerdict Judge(const EpisodeReport& report) const;

  const EpisodeLimits limits_;
  std::map<uint64_t, uint64_t> newest_;  // by actor incarnation
  std::map<EpisodeVerdict, uint64_t> rejections_;
  uint64_t rejected_ = 0;
};

}  // namespace airdrop
