# Unit tests for common/config (included from tests/common/CMakeLists.txt).
add_executable(config_test ${CMAKE_CURRENT_LIST_DIR}/config_test.cc)
target_link_libraries(config_test PRIVATE airdrop_common protobuf::libprotobuf GTest::gtest_main airdrop_options)
gtest_discover_tests(config_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The configuration's limits against the components built from it (replay
# table, Ddpg).
add_executable(config_limits_test ${CMAKE_CURRENT_LIST_DIR}/config_limits_test.cc)
target_link_libraries(config_limits_test PRIVATE airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(config_limits_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
