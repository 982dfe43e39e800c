# airdrop_learner: the DDPG update, the training bookkeeping and the
# in-process trainer (no transport); airdrop-train is its thin main.
# Depends on replay/ and common/ only (the rollouts are common/rl/rollout.h).
add_library(airdrop_learner STATIC
  ddpg.cc
  episode_ledger.cc
  learner_loop.cc
  local_trainer.cc
  run_artifacts.cc
  training_log.cc
)
target_include_directories(airdrop_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_learner PUBLIC airdrop_base airdrop_proto airdrop_nn airdrop_sim airdrop_config airdrop_rl airdrop_runtime
         airdrop_replay airdrop_replay_config spdlog::spdlog PRIVATE airdrop_options)

add_executable(airdrop-train train_main.cc)
target_link_libraries(airdrop-train PRIVATE airdrop_learner airdrop_options)

if(AIRDROP_WITH_DDS)
  add_library(airdrop_learner_app STATIC learner_app.cc)
  target_link_libraries(airdrop_learner_app PUBLIC airdrop_base airdrop_proto airdrop_config airdrop_runtime airdrop_learner airdrop_dds
    spdlog::spdlog PRIVATE airdrop_options)
  add_executable(airdrop-learner main.cc)
  target_link_libraries(airdrop-learner PRIVATE airdrop_learner_app airdrop_options)
endif()

add_executable(airdrop-eval eval_main.cc)
target_link_libraries(airdrop-eval PRIVATE airdrop_learner airdrop_policy airdrop_options)
