#include "replay/table_config.h"

#include "common/config/config_validate.h"

namespace airdrop::replay {

StatusOr<std::unique_ptr<ReplayTable>> MakeReplayTable(const config::RunConfig& cfg,
                                                       int state_dim) {
  const auto& r = cfg.replay();
  // The configuration's limits are the table's: ValidateReplay is what
  // config::Validate() runs on this section.
  AIRDROP_RETURN_IF_ERROR(config::ValidateReplay(r));
  ReplayTableOptions options;
  options.capacity = static_cast<size_t>(r.capacity());
  options.state_dim = static_cast<size_t>(state_dim);
  options.action_dim = 1;
  options.alpha = r.prioritized() ? r.alpha() : 0.0;
  options.priority_eps = r.priority_eps();
  // Samples (transitions) per inserted transition: k per K (spec §4).
  const double spi = static_cast<double>(r.batch_size()) / static_cast<double>(r.learn_every());
  // ValidateReplay holds the tolerance to the limiter's least, max(1, k / K).
  auto limiter = RateLimiter::Create(spi, static_cast<uint64_t>(r.min_size()),
                                     r.samples_per_insert_tolerance());
  if (!limiter.ok()) return limiter.status().WithPrefix("replay rate limiter: ");
  return ReplayTable::Create(options, SelectorKind::kPrioritized, *limiter);
}

}  // namespace airdrop::replay
