# common/: what the cluster's programs share, as floors, each a library that
# links exactly the floors it includes (deploy/check_layers.py checks it, as
# the CTest layers.CommonIncludesGoDownTheFloors). From the ground up:
#   base     status, checks, file I/O, parsing, strings, random streams,
#            stop state, backoff, annotated mutexes
#   proto    the protobuf schemas (configuration, model, checkpoints)
#   nn       the MLP and Adam (Eigen)
#   sim      the UAV model, the tasks, the Dubins geometry and planner
#   policy   the policy runtime: a trained policy flown by any program
#   config   the run configuration pipeline (file, overrides, defaults, checks)
#   rl       rollouts, noise, evaluation, baselines, the run's networks
#   runtime  process flags and options, shutdown, checkpoints, summaries,
#            peers: the process runtime without a transport
#   dds      the Fast DDS transport (built only with AIRDROP_WITH_DDS)
# Nothing on a floor includes anything above it.
add_subdirectory(base)
add_subdirectory(proto)
add_subdirectory(nn)
add_subdirectory(sim)
add_subdirectory(policy)
add_subdirectory(config)
add_subdirectory(rl)
add_subdirectory(runtime)
if(AIRDROP_WITH_DDS)
  add_subdirectory(dds)
endif()

# Everything of common/ below the transport, for the tests and benchmarks
# that exercise several floors at once. Libraries link their floors
# directly, not this.
add_library(airdrop_common INTERFACE)
target_link_libraries(airdrop_common INTERFACE
  airdrop_base airdrop_proto airdrop_nn airdrop_sim airdrop_policy airdrop_config airdrop_rl
  airdrop_runtime)
