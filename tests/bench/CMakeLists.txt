# Google Benchmark programs (label bench; never part of the test command).
add_executable(core_bench core_bench.cc)
target_link_libraries(core_bench PRIVATE airdrop_learner benchmark::benchmark airdrop_options)
add_test(NAME core_bench COMMAND core_bench --benchmark_min_time=0.05)
set_tests_properties(core_bench PROPERTIES LABELS bench)

# Full-state checkpoint of the guidance run: replay table and learner networks.
add_executable(checkpoint_bench checkpoint_bench.cc)
target_link_libraries(checkpoint_bench
  PRIVATE airdrop_replay_config airdrop_learner benchmark::benchmark airdrop_options)
add_test(NAME checkpoint_bench COMMAND checkpoint_bench --benchmark_min_time=0.05)
set_tests_properties(checkpoint_bench PROPERTIES LABELS bench)

include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_replay.cmake OPTIONAL)
