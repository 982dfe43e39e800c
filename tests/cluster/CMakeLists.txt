# Multi-process cluster tests (label "integration"): the real airdrop-replay,
# airdrop-learner, airdrop-actor, airdrop-eval and airdrop-spy executables, and
# deploy/run_local.sh, run as separate processes over Fast DDS. Each test runs
# in its own process (gtest_discover_tests), on its own DDS domain id and its
# own temporary folder; every child is stopped on every exit path.
# Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS.
#
# Paths use CMAKE_CURRENT_LIST_DIR so that this file also works when it is
# include()d rather than add_subdirectory()d.

airdrop_cluster_program(cluster_test ${CMAKE_CURRENT_LIST_DIR}/cluster_test.cc)
target_link_libraries(cluster_test PRIVATE airdrop_dds airdrop_learner)
# RUN_SERIAL: the shutdown test checks /dev/shm for leftovers, which other
# tests' participants would add to if they ran beside it under ctest -j.
gtest_discover_tests(cluster_test
  TEST_PREFIX "cluster."
  PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
