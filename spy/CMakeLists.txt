# airdrop-spy: a thin main over airdrop_dds_spy (options, formatting, the
# spy and its app object), which the tests link too.

# airdrop_fastdds_statistics_types: the types of Fast DDS's statistics topics
# (_fastdds_statistics_*), for airdrop-spy --statistics. Debian's
# libfastrtps-dev installs only their IDL (fastdds/statistics/types.idl), not
# the generated C++ (the library has it, but privately). fastddsgen makes a
# copy from that IDL with the outer module renamed "airdrop_fdds", so no
# symbol clashes with the library's own; statistics.cc gives each type
# Fast DDS's name ("eprosima::fastdds::statistics::EntityCount", ...), which
# is what matching compares.
find_program(AIRDROP_FASTDDSGEN fastddsgen REQUIRED)
get_target_property(_fastrtps_includes fastrtps INTERFACE_INCLUDE_DIRECTORIES)
find_file(AIRDROP_FASTDDS_STATISTICS_IDL fastdds/statistics/types.idl
  HINTS ${_fastrtps_includes} PATHS /usr/include /usr/local/include REQUIRED)
set(_stats_gen ${PROJECT_BINARY_DIR}/gen/fastdds_statistics)
set(_stats_idl ${_stats_gen}/fastdds_statistics_types.idl)
set(_stats_files
  ${_stats_gen}/fastdds_statistics_types.h
  ${_stats_gen}/fastdds_statistics_types.cxx
  ${_stats_gen}/fastdds_statistics_typesPubSubTypes.h
  ${_stats_gen}/fastdds_statistics_typesPubSubTypes.cxx)
file(MAKE_DIRECTORY ${_stats_gen})
add_custom_command(
  OUTPUT ${_stats_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_stats_gen}
  COMMAND sed -e "s/^module eprosima {/module airdrop_fdds {/" -e "w ${_stats_idl}" -n
          ${AIRDROP_FASTDDS_STATISTICS_IDL}
  # -t: its own temporary folder (see idl/CMakeLists.txt).
  COMMAND ${AIRDROP_FASTDDSGEN} -replace -t ${_stats_gen} -d ${_stats_gen} ${_stats_idl}
  DEPENDS ${AIRDROP_FASTDDS_STATISTICS_IDL}
  WORKING_DIRECTORY ${_stats_gen}
  COMMENT "fastddsgen: Fast DDS statistics types for airdrop-spy --statistics"
  VERBATIM)
add_library(airdrop_fastdds_statistics_types STATIC ${_stats_files})
target_include_directories(airdrop_fastdds_statistics_types SYSTEM PUBLIC ${PROJECT_BINARY_DIR}/gen)
target_link_libraries(airdrop_fastdds_statistics_types PUBLIC fastrtps fastcdr)
# Generated code is not warning-clean (see idl/CMakeLists.txt).
target_compile_options(airdrop_fastdds_statistics_types PRIVATE -w)
set_target_properties(airdrop_fastdds_statistics_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(airdrop_dds_spy
  app.cc
  format.cc
  options.cc
  spy.cc
  statistics.cc)
target_include_directories(airdrop_dds_spy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_dds_spy
  PUBLIC airdrop_base airdrop_runtime airdrop_idl airdrop_dds airdrop_fastdds_statistics_types fastrtps
  PRIVATE airdrop_options)

add_executable(airdrop-spy main.cc)
target_link_libraries(airdrop-spy PRIVATE airdrop_dds_spy airdrop_options Threads::Threads)

