# Unit tests of the replay core (replay/). One binary per concept, as the
# library has one file pair per concept.
foreach(_replay_test IN ITEMS
    sum_tree_test
    rate_limiter_test
    prioritized_selector_test
    uniform_selector_test
    replay_table_test
    table_snapshot_test
    stream_ledger_test
    batch_checks_test)
  add_executable(replay_${_replay_test} ${_replay_test}.cc)
  target_link_libraries(replay_${_replay_test} PRIVATE airdrop_replay GTest::gtest_main airdrop_options)
  gtest_discover_tests(replay_${_replay_test} PROPERTIES LABELS unit)
endforeach()

# The protobuf form of table checkpoints lives in airdrop_replay_config.
add_executable(replay_table_checkpoint_test table_checkpoint_test.cc)
target_link_libraries(replay_table_checkpoint_test
  PRIVATE airdrop_replay_config GTest::gtest_main airdrop_options)
gtest_discover_tests(replay_table_checkpoint_test PROPERTIES LABELS unit)
# The codes of the core's errors, checkpoints included.
add_executable(replay_status_codes_test status_codes_test.cc)
target_link_libraries(replay_status_codes_test
  PRIVATE airdrop_replay_config GTest::gtest_main airdrop_options)
gtest_discover_tests(replay_status_codes_test PROPERTIES LABELS unit)
