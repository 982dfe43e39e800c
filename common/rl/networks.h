// The networks of PER-DDPG: their shapes, from a run's configuration, and
// their initial weights, from the agent's init seed (agent.init_seed). The
// learner's Ddpg (learner/ddpg.h) starts from these networks, and an actor
// process (actor/actor_app.h) builds the same initial actor here, so the
// actor's weight version 0 is the learner's initial actor bit for bit without
// a message (tests/learner/initial_networks_test.cc checks it).
//
// Initial weights come from one Rng(init_seed), drawn in this order: the
// actor, the critic, then the second critic (agent.twin_critics). The actor
// is drawn first, so MakeInitialActor needs no critic.
// Thread-safety: free functions without shared state.
#pragma once

#include <cstdint>
#include <vector>

#include "common/base/random.h"
#include "common/nn/mlp.h"
#include "common/proto/config.pb.h"

namespace airdrop {

struct NetworkShape {
  int state_dim = 2;
  std::vector<int> actor_hidden{32, 64};
  std::vector<int> critic_hidden{32, 64};
  // Columns of each network's buffers (common/nn/mlp.h): the learner's batch
  // size (replay.batch_size, at least 1).
  int max_batch = 64;

  // The shape of the networks of the run `cfg` describes: the state size of
  // its task (EnvParams), agent.actor_hidden and agent.critic_hidden.
  static NetworkShape FromConfig(const config::RunConfig& cfg);
};

// The actor mu(s): tanh hidden layers, one tanh output (the action in [-1, 1]).
Mlp MakeActorNetwork(const NetworkShape& shape, Rng& rng);
// A critic Q(s, a): input state_dim + 1, ReLU hidden layers, one linear output.
Mlp MakeCriticNetwork(const NetworkShape& shape, Rng& rng);

struct InitialNetworks {
  Mlp actor;
  Mlp critic;
  Mlp critic2;  // the twin critic; empty (no layers) without twin critics
};

// The networks a fresh learner starts from.
InitialNetworks MakeInitialNetworks(const NetworkShape& shape, uint64_t init_seed,
                                    bool twin_critics);

// The initial actor of the run `cfg` describes: equal, weights and shape, to
// the actor of a Ddpg built from DdpgOptions::FromConfig(cfg).
Mlp MakeInitialActor(const config::RunConfig& cfg);

}  // namespace airdrop
