# DDS Security tests (label "security"): a PKI made by
# deploy/security/make_security.sh in a temporary directory, raw Fast DDS
# participants configured through common/dds/security.h, each test on its own
# DDS domain id (150..160, derived from the process id).
add_executable(secure_dds_test secure_dds_test.cc)
target_include_directories(secure_dds_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(secure_dds_test PRIVATE airdrop_dds GTest::gtest_main airdrop_options
  Threads::Threads)
target_compile_definitions(secure_dds_test PRIVATE
  AIRDROP_MAKE_SECURITY_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/make_security.sh")
gtest_discover_tests(secure_dds_test
  TEST_PREFIX "security."
  PROPERTIES LABELS security TIMEOUT 60)

# Plain vs secure throughput over UDP loopback (not a ctest: run by hand,
# e.g. secure_transport_bench --samples 20000 --profile lossless).
if(AIRDROP_BUILD_BENCHMARKS)
  add_executable(secure_transport_bench ${PROJECT_SOURCE_DIR}/tests/bench/secure_transport_bench.cc)
  target_include_directories(secure_transport_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(secure_transport_bench PRIVATE airdrop_dds airdrop_options Threads::Threads)
  target_compile_definitions(secure_transport_bench PRIVATE
    AIRDROP_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/airdrop_qos.xml"
    AIRDROP_MAKE_SECURITY_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/make_security.sh")
endif()
