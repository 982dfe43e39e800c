# Fault-tolerance integration tests (label "faults"): deploy/run_local.sh
# --no-build runs a real cluster while the test kills (SIGKILL), freezes
# (SIGSTOP) or starves (a full disk) its processes, corrupts its checkpoints,
# and checks that the run recovers. Each test runs in its own process
# (gtest_discover_tests), on its own DDS domain and temporary folder, serially
# (RUN_SERIAL: the timings and the /dev/shm checks must not see other tests'
# load or files). Not part of deploy/test.sh (label 'unit|integration'); run
# with `ctest -L faults`. Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS.

add_executable(faults_test
  ${CMAKE_CURRENT_LIST_DIR}/faults_test.cc
  # The cluster tests' helpers (DomainLease, TempDir, Child, report readers).
  ${CMAKE_CURRENT_LIST_DIR}/../cluster/cluster_util.cc)
target_include_directories(faults_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(faults_test PRIVATE
  airdrop_common protobuf::libprotobuf GTest::gtest_main Threads::Threads airdrop_options)
target_compile_definitions(faults_test PRIVATE
  AIRDROP_ACTOR_PATH="$<TARGET_FILE:airdrop-actor>"
  AIRDROP_REPLAY_PATH="$<TARGET_FILE:airdrop-replay>"
  AIRDROP_LEARNER_PATH="$<TARGET_FILE:airdrop-learner>"
  AIRDROP_EVAL_PATH="$<TARGET_FILE:airdrop-eval>"
  AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>"
  AIRDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  # run_local.sh's AIRDROP_BIN: it expects <dir>/actor/airdrop-actor etc.
  AIRDROP_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(faults_test airdrop-actor airdrop-replay airdrop-learner airdrop-eval)
gtest_discover_tests(faults_test
  TEST_PREFIX "faults."
  PROPERTIES LABELS faults TIMEOUT 480 RUN_SERIAL TRUE)
