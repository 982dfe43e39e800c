function(airdrop_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE airdrop_common GTest::gtest_main airdrop_options)
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

airdrop_unit_test(uav_env_test uav_env_test.cc)
airdrop_unit_test(mlp_test mlp_test.cc)
airdrop_unit_test(mlp_alloc_test mlp_alloc_test.cc)
target_link_libraries(mlp_alloc_test PRIVATE airdrop_learner)

include(${CMAKE_CURRENT_SOURCE_DIR}/config_tests.cmake OPTIONAL)
