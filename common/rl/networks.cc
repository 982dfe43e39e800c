#include "common/rl/networks.h"

#include <algorithm>

#include "common/sim/dynamics.h"
#include "common/sim/tasks.h"

namespace airdrop {

NetworkShape NetworkShape::FromConfig(const config::RunConfig& cfg) {
  NetworkShape s;
  s.state_dim = ObservationSize(EnvParams::FromConfig(cfg));
  const auto& a = cfg.agent();
  s.actor_hidden.assign(a.actor_hidden().begin(), a.actor_hidden().end());
  s.critic_hidden.assign(a.critic_hidden().begin(), a.critic_hidden().end());
  s.max_batch = std::max(cfg.replay().batch_size(), 1);
  return s;
}

Mlp MakeActorNetwork(const NetworkShape& shape, Rng& rng) {
  return Mlp::Make(shape.state_dim, shape.actor_hidden, Activation::kTanh, 1, Activation::kTanh,
                   shape.max_batch, rng);
}

Mlp MakeCriticNetwork(const NetworkShape& shape, Rng& rng) {
  return Mlp::Make(shape.state_dim + 1, shape.critic_hidden, Activation::kRelu, 1,
                   Activation::kIdentity, shape.max_batch, rng);
}

InitialNetworks MakeInitialNetworks(const NetworkShape& shape, uint64_t init_seed,
                                    bool twin_critics) {
  Rng init(init_seed);
  InitialNetworks n;
  n.actor = MakeActorNetwork(shape, init);
  n.critic = MakeCriticNetwork(shape, init);
  if (twin_critics) n.critic2 = MakeCriticNetwork(shape, init);
  return n;
}

Mlp MakeInitialActor(const config::RunConfig& cfg) {
  Rng init(cfg.agent().init_seed());
  return MakeActorNetwork(NetworkShape::FromConfig(cfg), init);
}

}  // namespace airdrop
