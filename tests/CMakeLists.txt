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
  # Every tracked source is clang-formatted (deploy/format.sh --check); needs
  # a git checkout and clang-format (deploy/install_deps.sh installs it).
  find_program(AIRDROP_CLANG_FORMAT clang-format)
  if(AIRDROP_CLANG_FORMAT AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
    add_test(NAME format.SourcesAreClangFormatted
             COMMAND ${PROJECT_SOURCE_DIR}/deploy/format.sh --check)
    set_tests_properties(format.SourcesAreClangFormatted PROPERTIES LABELS unit)
  else()
    message(STATUS "format check test left out: no clang-format or no git checkout")
  endif()
  # The structure of the code (deploy/check_layers.py): common/'s floors,
  # no include cycle, every library links what it includes; and the checker
  # itself on small trees that break each rule.
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME layers.CommonIncludesGoDownTheFloors
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/deploy/check_layers.py
                   --root ${PROJECT_SOURCE_DIR})
  add_test(NAME layers.CheckerFindsEachBrokenRule
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/layers/check_layers_test.py)
  set_tests_properties(layers.CommonIncludesGoDownTheFloors layers.CheckerFindsEachBrokenRule
                       PROPERTIES LABELS unit)
  add_subdirectory(actor)
  # The locking the code declares (common/base/mutex.h: GUARDED_BY, REQUIRES,
  # ...), checked by clang++ -Wthread-safety over every source that includes
  # it, with this build's compile commands (deploy/check_thread_safety.sh).
  # Skipped when clang++ is not installed.
  add_test(NAME tidy.ThreadSafetyAnnotationsHold
           COMMAND ${PROJECT_SOURCE_DIR}/deploy/check_thread_safety.sh
                   --build-dir ${PROJECT_BINARY_DIR} --jobs 2)
  set_tests_properties(tidy.ThreadSafetyAnnotationsHold PROPERTIES
                       LABELS unit SKIP_RETURN_CODE 77 PROCESSORS 2 TIMEOUT 900)
  add_subdirectory(common)
  add_subdirectory(policy)
  add_subdirectory(learner)
  add_subdirectory(replay)
  if(AIRDROP_WITH_DDS)
    add_subdirectory(dds)
    add_subdirectory(cluster)
    add_subdirectory(interop)
    # The long system suites (labels faults, security, multihost); the
    # sanitizer presets, which run only unit and integration, leave them out.
    if(AIRDROP_BUILD_SYSTEM_TESTS)
      add_subdirectory(faults)
      add_subdirectory(security)
      add_subdirectory(isolation)
      add_subdirectory(multihost)
    endif()
  endif()
  add_subdirectory(packaging)
endif()
if(AIRDROP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
