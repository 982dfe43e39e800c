add_executable(ddpg_test ddpg_test.cc)
target_link_libraries(ddpg_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(ddpg_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
