# Multi-host tests (label "multihost"): a run over three emulated hosts
# (network namespaces on a bridge), each host's share started by
# deploy/run_node.sh. Needs root for ip netns and nft; skipped otherwise.
airdrop_cluster_program(multihost_test ${CMAKE_CURRENT_LIST_DIR}/multihost_test.cc)
gtest_discover_tests(multihost_test
  TEST_PREFIX "multihost."
  PROPERTIES LABELS multihost TIMEOUT 600 RUN_SERIAL TRUE)
