# Multi-process cluster tests (label "integration"): the real airdrop-replay,
# airdrop-learner, airdrop-actor, airdrop-eval and airdrop-spy executables, and
# deploy/run_local.sh, run as separate processes over Fast DDS. Each test runs
# in its own process (gtest_discover_tests), on its own DDS domain id and its
# own temporary folder; every child is stopped on every exit path.
# Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS.
#
# Paths use CMAKE_CURRENT_LIST_DIR so that this file also works when it is
# include()d rather than add_subdirectory()d.

add_executable(cluster_test
  ${CMAKE_CURRENT_LIST_DIR}/cluster_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/cluster_util.cc)
target_include_directories(cluster_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cluster_test PRIVATE
  airdrop_dds airdrop_learner airdrop_common protobuf::libprotobuf
  GTest::gtest_main Threads::Threads airdrop_options)
target_compile_definitions(cluster_test PRIVATE
  AIRDROP_ACTOR_PATH="$<TARGET_FILE:airdrop-actor>"
  AIRDROP_REPLAY_PATH="$<TARGET_FILE:airdrop-replay>"
  AIRDROP_LEARNER_PATH="$<TARGET_FILE:airdrop-learner>"
  AIRDROP_EVAL_PATH="$<TARGET_FILE:airdrop-eval>"
  AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>"
  AIRDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  # run_local.sh's AIRDROP_BIN: it expects <dir>/actor/airdrop-actor etc.
  AIRDROP_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(cluster_test airdrop-actor airdrop-replay airdrop-learner airdrop-eval airdrop-spy)
# RUN_SERIAL: the shutdown test checks /dev/shm for leftovers, which other
# tests' participants would add to if they ran beside it under ctest -j.
gtest_discover_tests(cluster_test
  TEST_PREFIX "cluster."
  PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
