# Unit tests of the actor's transport-free core (airdrop_actor).
add_executable(actor_send_window_test send_window_test.cc)
target_link_libraries(actor_send_window_test PRIVATE airdrop_actor GTest::gtest_main airdrop_options)
gtest_discover_tests(actor_send_window_test PROPERTIES LABELS unit)
