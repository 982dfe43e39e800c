# Multi-host tests (label "multihost"): a run over three emulated hosts
# (network namespaces on a bridge), each host's share started by
# deploy/run_node.sh. Needs root for ip netns and nft; skipped otherwise.
add_executable(multihost_test
  ${CMAKE_CURRENT_LIST_DIR}/multihost_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/../cluster/cluster_util.cc)
target_include_directories(multihost_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(multihost_test PRIVATE
  airdrop_common protobuf::libprotobuf GTest::gtest_main Threads::Threads airdrop_options)
target_compile_definitions(multihost_test PRIVATE
  AIRDROP_ACTOR_PATH="$<TARGET_FILE:airdrop-actor>"
  AIRDROP_REPLAY_PATH="$<TARGET_FILE:airdrop-replay>"
  AIRDROP_LEARNER_PATH="$<TARGET_FILE:airdrop-learner>"
  AIRDROP_EVAL_PATH="$<TARGET_FILE:airdrop-eval>"
  AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>"
  AIRDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AIRDROP_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(multihost_test airdrop-actor airdrop-replay airdrop-learner airdrop-eval airdrop-spy)
gtest_discover_tests(multihost_test
  TEST_PREFIX "multihost."
  PROPERTIES LABELS multihost TIMEOUT 600 RUN_SERIAL TRUE)
