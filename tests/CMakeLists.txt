# Tests: unit (fast, no network), slow (learning), integration (multi-process
# DDS), bench (Google Benchmark, not run by CI's test command).
# A test program that runs the cluster's executables as child processes
# (tests/cluster/cluster_util.h): the helpers, the executables' paths baked
# in, and a build dependency on them. Extra sources after the name.
function(airdrop_cluster_program name)
  add_executable(${name} ${ARGN} ${PROJECT_SOURCE_DIR}/tests/cluster/cluster_util.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE
    airdrop_common protobuf::libprotobuf GTest::gtest_main Threads::Threads airdrop_options)
  target_compile_definitions(${name} PRIVATE
    AIRDROP_ACTOR_PATH="$<TARGET_FILE:airdrop-actor>"
    AIRDROP_REPLAY_PATH="$<TARGET_FILE:airdrop-replay>"
    AIRDROP_LEARNER_PATH="$<TARGET_FILE:airdrop-learner>"
    AIRDROP_EVAL_PATH="$<TARGET_FILE:airdrop-eval>"
    AIRDROP_SPY_PATH="$<TARGET_FILE:airdrop-spy>"
    AIRDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    # run_local.sh's AIRDROP_BIN: it expects <dir>/actor/airdrop-actor etc.
    AIRDROP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${name} airdrop-actor airdrop-replay airdrop-learner airdrop-eval airdrop-spy)
endfunction()

if(AIRDROP_BUILD_TESTS)
  add_subdirectory(common)
  add_subdirectory(learner)
  add_subdirectory(replay)
  if(AIRDROP_WITH_DDS)
    add_subdirectory(dds)
    add_subdirectory(cluster)
    add_subdirectory(faults)
    add_subdirectory(security)
    add_subdirectory(isolation)
    add_subdirectory(interop)
    add_subdirectory(multihost)
  endif()
endif()
if(AIRDROP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
