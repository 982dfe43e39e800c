# airdrop_actor_core: rollouts of the policy with OU noise (no transport).
add_library(airdrop_actor_core STATIC
  rollout.cc
)
target_include_directories(airdrop_actor_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_actor_core PUBLIC airdrop_common PRIVATE airdrop_options)

if(AIRDROP_WITH_DDS)
  add_library(airdrop_actor_app STATIC actor_app.cc)
  target_link_libraries(airdrop_actor_app PUBLIC airdrop_actor_core airdrop_learner airdrop_dds PRIVATE airdrop_options)
  add_executable(airdrop-actor main.cc)
  target_link_libraries(airdrop-actor PRIVATE airdrop_actor_app airdrop_options)
endif()
