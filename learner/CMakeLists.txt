# airdrop_learner: the DDPG update, the training bookkeeping and the
# in-process trainer (no transport); airdrop-train is its thin main.
add_library(airdrop_learner STATIC
  ddpg.cc
  local_trainer.cc
  training_log.cc
)
target_include_directories(airdrop_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_learner PUBLIC airdrop_common airdrop_replay_config airdrop_actor_core PRIVATE airdrop_options)

add_executable(airdrop-train train_main.cc)
target_link_libraries(airdrop-train PRIVATE airdrop_learner airdrop_options)
