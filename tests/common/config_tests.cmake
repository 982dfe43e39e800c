# Unit tests for common/config (included from tests/common/CMakeLists.txt).
add_executable(config_test ${CMAKE_CURRENT_LIST_DIR}/config_test.cc)
target_link_libraries(config_test PRIVATE airdrop_common protobuf::libprotobuf GTest::gtest_main airdrop_options)
gtest_discover_tests(config_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
