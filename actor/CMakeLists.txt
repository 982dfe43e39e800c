# airdrop_actor_core: rollouts of the policy with OU noise (no transport).
add_library(airdrop_actor_core STATIC
  rollout.cc
)
target_include_directories(airdrop_actor_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_actor_core PUBLIC airdrop_common PRIVATE airdrop_options)
