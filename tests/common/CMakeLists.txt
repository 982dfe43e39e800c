function(airdrop_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE airdrop_common GTest::gtest_main airdrop_options)
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

airdrop_unit_test(uav_env_test uav_env_test.cc)
airdrop_unit_test(drop_env_test drop_env_test.cc)
airdrop_unit_test(mlp_test mlp_test.cc)
airdrop_unit_test(rollout_test rollout_test.cc)
airdrop_unit_test(stop_state_test stop_state_test.cc)
airdrop_unit_test(peer_tracker_test peer_tracker_test.cc)
airdrop_unit_test(pause_clock_test pause_clock_test.cc)
airdrop_unit_test(run_roster_test run_roster_test.cc)
airdrop_unit_test(network_options_test network_options_test.cc)
airdrop_unit_test(status_test status_test.cc)
airdrop_unit_test(cli_test cli_test.cc)
target_compile_definitions(cli_test PRIVATE AIRDROP_TEST_VERSION="${PROJECT_VERSION}")
airdrop_unit_test(mlp_alloc_test mlp_alloc_test.cc)
target_link_libraries(mlp_alloc_test PRIVATE airdrop_learner)
airdrop_unit_test(file_io_test file_io_test.cc)
airdrop_unit_test(checkpoint_file_test checkpoint_file_test.cc)
airdrop_unit_test(optimizer_state_test optimizer_state_test.cc)
airdrop_unit_test(dubins_test dubins_test.cc)
airdrop_unit_test(drop_planner_test drop_planner_test.cc)
airdrop_unit_test(drop_progress_test drop_progress_test.cc)

# Golden hashes of the environment and the task defaults; the episodes' are
# recorded for the release preset's kind of build (sim_golden_test.cc).
add_executable(sim_golden_test sim_golden_test.cc)
target_link_libraries(sim_golden_test PRIVATE
  airdrop_sim airdrop_config airdrop_base airdrop_proto GTest::gtest_main airdrop_options)
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$" AND AIRDROP_NATIVE
   AND AIRDROP_OPTIMIZE MATCHES "^-O[23]$" AND NOT AIRDROP_SANITIZE)
  target_compile_definitions(sim_golden_test PRIVATE AIRDROP_GOLDEN_BUILD)
endif()
gtest_discover_tests(sim_golden_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

include(${CMAKE_CURRENT_SOURCE_DIR}/config_tests.cmake OPTIONAL)
