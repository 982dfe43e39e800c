# Isolation tests (label "security"): hostile participants on a running
# cluster's domain (airdrop-hostile, a raw Fast DDS program with its own,
# unbounded copy of the wire types) and what airdrop does about them.
# Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS.

# The hostile copy of the types: idl/airdrop.idl with every sequence bound
# removed, so it can send what the real types cannot.
set(_hostile_gen ${PROJECT_BINARY_DIR}/gen/hostile)
set(_hostile_idl ${_hostile_gen}/airdrop.idl)
file(MAKE_DIRECTORY ${_hostile_gen})
set(_hostile_files ${_hostile_gen}/airdrop.h ${_hostile_gen}/airdrop.cxx
                   ${_hostile_gen}/airdropPubSubTypes.h ${_hostile_gen}/airdropPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${_hostile_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_hostile_gen}
  COMMAND sed -E -e "s/sequence<([a-z ]+), *[A-Z_]+>/sequence<\\1>/" -e "w ${_hostile_idl}" -n ${PROJECT_SOURCE_DIR}/idl/airdrop.idl
  COMMAND ${AIRDROP_FASTDDSGEN} -replace -t ${_hostile_gen} -d ${_hostile_gen} ${_hostile_idl}
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/airdrop.idl
  WORKING_DIRECTORY ${_hostile_gen}
  COMMENT "fastddsgen: unbounded copy of the wire types for airdrop-hostile"
  VERBATIM)
add_executable(airdrop-hostile ${CMAKE_CURRENT_LIST_DIR}/hostile_main.cc ${_hostile_files})
target_include_directories(airdrop-hostile SYSTEM PRIVATE ${PROJECT_BINARY_DIR}/gen)
target_link_libraries(airdrop-hostile PRIVATE fastrtps fastcdr Threads::Threads)
target_compile_options(airdrop-hostile PRIVATE -w)

airdrop_cluster_program(isolation_test ${CMAKE_CURRENT_LIST_DIR}/isolation_test.cc)
target_compile_definitions(isolation_test PRIVATE AIRDROP_HOSTILE_PATH="$<TARGET_FILE:airdrop-hostile>")
add_dependencies(isolation_test airdrop-hostile)
gtest_discover_tests(isolation_test
  TEST_PREFIX "security."
  PROPERTIES LABELS security TIMEOUT 600 RUN_SERIAL TRUE)
