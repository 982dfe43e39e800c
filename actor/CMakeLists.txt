# airdrop-actor: rollouts (common/rl/rollout.h) of the run's initial actor
# (common/rl/networks.h) over DDS. Depends on common/ only.
if(AIRDROP_WITH_DDS)
  add_library(airdrop_actor_app STATIC actor_app.cc)
  target_link_libraries(airdrop_actor_app PUBLIC airdrop_base airdrop_proto airdrop_rl airdrop_runtime airdrop_dds spdlog::spdlog
    PRIVATE airdrop_options)
  add_executable(airdrop-actor main.cc)
  target_link_libraries(airdrop-actor PRIVATE airdrop_actor_app airdrop_options)
endif()
