# DDS tests. Integration tests (label "integration") talk over real Fast DDS
# participants, each test on its own domain id derived from its process id;
# unit tests (label "unit") need no network.

# A separate reader process for the lossless burst test.
add_executable(airdrop_dds_burst_reader burst_reader_main.cc)
target_link_libraries(airdrop_dds_burst_reader PRIVATE airdrop_dds airdrop_options)

add_executable(dds_integration_test
  latest_state_test.cc
  lossless_burst_test.cc
  participant_test.cc
  spy_process_test.cc)
target_include_directories(dds_integration_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dds_integration_test PRIVATE airdrop_dds GTest::gtest_main airdrop_options
  Threads::Threads)
target_compile_definitions(dds_integration_test PRIVATE
  AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>"
  AIRDROP_BURST_READER_PATH="$<TARGET_FILE:airdrop_dds_burst_reader>"
  AIRDROP_MAKE_SECURITY_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/make_security.sh")
add_dependencies(dds_integration_test airdrop-spy airdrop_dds_burst_reader)
gtest_discover_tests(dds_integration_test
  TEST_PREFIX "dds."
  PROPERTIES LABELS integration TIMEOUT 60)

# Fast DDS statistics (--statistics) and airdrop-spy --statistics.
add_executable(dds_statistics_test statistics_test.cc)
target_include_directories(dds_statistics_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dds_statistics_test PRIVATE airdrop_dds_spy GTest::gtest_main airdrop_options
  Threads::Threads)
target_compile_definitions(dds_statistics_test PRIVATE
  AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>")
add_dependencies(dds_statistics_test airdrop-spy)
gtest_discover_tests(dds_statistics_test
  TEST_PREFIX "dds."
  PROPERTIES LABELS integration TIMEOUT 60)

add_executable(dds_unit_test
  qos_file_test.cc
  spy_format_test.cc)
target_include_directories(dds_unit_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dds_unit_test PRIVATE airdrop_dds_spy GTest::gtest_main airdrop_options)
target_compile_definitions(dds_unit_test PRIVATE
  AIRDROP_TEST_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/airdrop_qos.xml")
gtest_discover_tests(dds_unit_test TEST_PREFIX "dds." PROPERTIES LABELS unit)
