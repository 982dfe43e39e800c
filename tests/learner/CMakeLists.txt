add_executable(ddpg_test ddpg_test.cc)
target_link_libraries(ddpg_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(ddpg_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(learning_test learning_test.cc)
target_link_libraries(learning_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
# Label "slow" only: gtest_discover_tests (CMake 3.25) splits a list of
# labels into separate properties, so "unit;slow" only ever gave "unit",
# and `ctest --preset unit` could not leave these out. deploy/test.sh runs
# the "slow" label too.
gtest_discover_tests(learning_test PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60 TIMEOUT 600)

# common/rl/networks.h builds the learner's initial networks (Ddpg).
add_executable(initial_networks_test initial_networks_test.cc)
target_link_libraries(initial_networks_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(initial_networks_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(best_policy_test best_policy_test.cc)
target_link_libraries(best_policy_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(best_policy_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Checkpoints and resuming, and the run folder's files.
foreach(_test ddpg_checkpoint_test training_log_resume_test learner_loop_test run_artifacts_test)
  add_executable(${_test} ${_test}.cc)
  target_link_libraries(${_test} PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
  gtest_discover_tests(${_test} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endforeach()

add_executable(episode_ledger_test episode_ledger_test.cc)
target_link_libraries(episode_ledger_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(episode_ledger_test PROPERTIES LABELS unit)
