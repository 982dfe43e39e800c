# Benchmarks of the replay hot paths (sum tree, replay table). Included from
# tests/bench/CMakeLists.txt; paths are relative to that folder.
add_executable(replay_bench ${CMAKE_CURRENT_LIST_DIR}/replay_bench.cc)
target_link_libraries(replay_bench PRIVATE airdrop_replay benchmark::benchmark airdrop_options)
add_test(NAME replay_bench
  COMMAND replay_bench --benchmark_min_time=0.05
          --benchmark_out=${CMAKE_CURRENT_BINARY_DIR}/replay_bench.json
          --benchmark_out_format=json)
set_tests_properties(replay_bench PROPERTIES LABELS bench)
