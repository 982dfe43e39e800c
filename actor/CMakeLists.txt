# airdrop_actor: the actor's flow control (actor/send_window.h), without a
# transport, so that it is unit-tested without DDS.
add_library(airdrop_actor STATIC send_window.cc)
target_include_directories(airdrop_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_actor PRIVATE airdrop_options)

# airdrop-actor: rollouts (common/rl/rollout.h) of the run's initial actor
# (common/rl/networks.h) over DDS. Depends on common/ only.
if(AIRDROP_WITH_DDS)
  add_library(airdrop_actor_app STATIC actor_app.cc)
  target_link_libraries(airdrop_actor_app PUBLIC airdrop_actor airdrop_base airdrop_proto airdrop_rl airdrop_runtime airdrop_dds spdlog::spdlog
    PRIVATE airdrop_options)
  add_executable(airdrop-actor main.cc)
  target_link_libraries(airdrop-actor PRIVATE airdrop_actor_app airdrop_options)
endif()
