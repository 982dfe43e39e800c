# Tests: unit (fast, no network), slow (learning), integration (multi-process
# DDS), bench (Google Benchmark, not run by CI's test command).
if(AIRDROP_BUILD_TESTS)
  add_subdirectory(common)
  add_subdirectory(learner)
  add_subdirectory(replay)
  if(AIRDROP_WITH_DDS)
    add_subdirectory(dds)
    add_subdirectory(cluster)
  endif()
endif()
if(AIRDROP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
