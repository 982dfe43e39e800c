# Fault-tolerance integration tests (label "faults"): deploy/run_local.sh
# --no-build runs a real cluster while the test kills (SIGKILL), freezes
# (SIGSTOP) or starves (a full disk) its processes, corrupts its checkpoints,
# and checks that the run recovers. Each test runs in its own process
# (gtest_discover_tests), on its own DDS domain and temporary folder, serially
# (RUN_SERIAL: the timings and the /dev/shm checks must not see other tests'
# load or files). Not part of deploy/test.sh (label 'unit|integration'); run
# with `ctest -L faults`. Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS.

airdrop_cluster_program(faults_test ${CMAKE_CURRENT_LIST_DIR}/faults_test.cc)
gtest_discover_tests(faults_test
  TEST_PREFIX "faults."
  PROPERTIES LABELS faults TIMEOUT 480 RUN_SERIAL TRUE)
