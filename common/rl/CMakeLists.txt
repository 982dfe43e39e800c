# airdrop_rl: rollouts with exploration noise, Monte-Carlo evaluation, the
# classical baselines and the run's networks.
add_library(airdrop_rl STATIC
  baselines.cc
  evaluation.cc
  networks.cc
  rollout.cc)
target_include_directories(airdrop_rl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_rl
  PUBLIC airdrop_base airdrop_proto airdrop_nn airdrop_sim
  PRIVATE airdrop_options)
