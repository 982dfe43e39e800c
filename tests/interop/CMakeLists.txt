# Cross-vendor interop (label "integration"): airdrop-cyclone-status, an
# Eclipse Cyclone DDS (C API) reader of the airdrop/status topic built from
# the project's own idl/airdrop.idl, and cyclone_interop_test, which runs it
# against a real short cluster (Fast DDS) and checks that it hears replay,
# learner and actor. Proof that a second DDS implementation can monitor a run.
# Added from tests/CMakeLists.txt under AIRDROP_WITH_DDS; built only when
# Cyclone DDS is installed (Debian: cyclonedds-dev cyclonedds-tools, in
# deploy/install_deps.sh's required list).

find_package(CycloneDDS QUIET)
find_program(AIRDROP_CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT AIRDROP_CYCLONE_IDLC)
  message(STATUS "airdrop: Cyclone DDS (CycloneDDS CMake package and idlc) not found; "
                 "airdrop-cyclone-status and the interop test are not built "
                 "(Debian: apt-get install cyclonedds-dev cyclonedds-tools)")
  return()
endif()
message(STATUS "airdrop: Cyclone DDS ${CycloneDDS_VERSION} found; building airdrop-cyclone-status (idlc: ${AIRDROP_CYCLONE_IDLC})")

# idlc generates C; the project itself is C++ only.
enable_language(C)

# Cyclone's C types of idl/airdrop.idl, straight from the file (idlc 0.10
# accepts it as is: bounded sequences with named bounds, unbounded strings,
# @final). Options:
#   -x final  the default extensibility; every struct says @final already, so
#             this only guards a struct added without it. Fast DDS 2.9's
#             fastddsgen code speaks plain XCDR1 only, which is what Cyclone
#             uses for @final types.
#   -t        no XTypes type information in the topic descriptor: Fast DDS
#             2.9 has none for these types (fastddsgen without -typeobject,
#             idl/CMakeLists.txt), so endpoints match by type name alone
#             ("airdrop::msg::ProcessStatus" on both sides) and Fast DDS
#             has nothing to parse from Cyclone's discovery data.
set(_cyclone_gen ${PROJECT_BINARY_DIR}/gen/cyclone)
file(MAKE_DIRECTORY ${_cyclone_gen})
add_custom_command(
  OUTPUT ${_cyclone_gen}/airdrop.c ${_cyclone_gen}/airdrop.h
  COMMAND ${AIRDROP_CYCLONE_IDLC} -l c -x final -t -o ${_cyclone_gen} ${PROJECT_SOURCE_DIR}/idl/airdrop.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/airdrop.idl
  WORKING_DIRECTORY ${_cyclone_gen}
  COMMENT "idlc (Cyclone DDS): C types of idl/airdrop.idl for airdrop-cyclone-status"
  VERBATIM)

add_executable(airdrop-cyclone-status
  ${CMAKE_CURRENT_LIST_DIR}/cyclone_status_reader.c
  ${_cyclone_gen}/airdrop.c)
target_include_directories(airdrop-cyclone-status PRIVATE ${_cyclone_gen})
target_link_libraries(airdrop-cyclone-status PRIVATE CycloneDDS::ddsc)
set_target_properties(airdrop-cyclone-status PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
# The project's warning set is C++'s (airdrop_warnings); these are C's. The
# generated airdrop.c is not ours to fix.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/cyclone_status_reader.c PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wshadow")
set_source_files_properties(${_cyclone_gen}/airdrop.c PROPERTIES COMPILE_OPTIONS "-w")

if(AIRDROP_BUILD_TESTS)
  airdrop_cluster_program(cyclone_interop_test ${CMAKE_CURRENT_LIST_DIR}/cyclone_interop_test.cc)
  target_compile_definitions(cyclone_interop_test PRIVATE
    AIRDROP_CYCLONE_STATUS_PATH="$<TARGET_FILE:airdrop-cyclone-status>")
  add_dependencies(cyclone_interop_test airdrop-cyclone-status)
  # One cluster (run_local.sh, turn round, 1 actor): a few seconds; RUN_SERIAL
  # like the other cluster tests (tests/cluster/CMakeLists.txt).
  add_test(NAME interop.CycloneReadsClusterStatus COMMAND cyclone_interop_test)
  set_tests_properties(interop.CycloneReadsClusterStatus PROPERTIES
    LABELS integration TIMEOUT 180 RUN_SERIAL TRUE)
endif()
