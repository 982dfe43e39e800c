# airdrop_common: the UAV model, networks (and their initial weights), noise,
# rollouts, evaluation and configuration: all that actors and learners share.
# Knows nothing of DDS (that lives in common/dds, built only with DDS).

set(AIRDROP_GEN_DIR ${PROJECT_BINARY_DIR}/gen)
set(_protos config model replay_state replay_service)
set(_proto_srcs)
foreach(_p IN LISTS _protos)
  set(_out_cc ${AIRDROP_GEN_DIR}/common/proto/${_p}.pb.cc)
  set(_out_h ${AIRDROP_GEN_DIR}/common/proto/${_p}.pb.h)
  add_custom_command(
    OUTPUT ${_out_cc} ${_out_h}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AIRDROP_GEN_DIR}
    COMMAND protobuf::protoc --cpp_out=${AIRDROP_GEN_DIR} -I ${PROJECT_SOURCE_DIR}
            ${PROJECT_SOURCE_DIR}/common/proto/${_p}.proto
    DEPENDS ${PROJECT_SOURCE_DIR}/common/proto/${_p}.proto protobuf::protoc
    COMMENT "protoc common/proto/${_p}.proto"
    VERBATIM)
  list(APPEND _proto_srcs ${_out_cc})
endforeach()

add_library(airdrop_proto STATIC ${_proto_srcs})
target_include_directories(airdrop_proto PUBLIC ${AIRDROP_GEN_DIR})
target_link_libraries(airdrop_proto PUBLIC protobuf::libprotobuf)
target_compile_options(airdrop_proto PRIVATE -w)

add_library(airdrop_common STATIC
  cli.cc
  network_options.cc
  process_summary.cc
  run_roster.cc
  config.cc
  config_defaults.cc
  config_file.cc
  config_overrides.cc
  config_reflect.cc
  config_strings.cc
  config_validate.cc
  uav_env.cc
  mlp.cc
  networks.cc
  adam.cc
  rollout.cc
  evaluation.cc
  dubins.cc
  drop_planner.cc
  file_io.cc
  checkpoint_file.cc
  pause_clock.cc
  peer_tracker.cc
  shutdown.cc
)
target_include_directories(airdrop_common PUBLIC ${PROJECT_SOURCE_DIR})
# --version of every program (common/cli.h Version()).
set_source_files_properties(cli.cc PROPERTIES COMPILE_DEFINITIONS AIRDROP_VERSION="${PROJECT_VERSION}")
target_link_libraries(airdrop_common
  PUBLIC airdrop_proto airdrop_arch Eigen3::Eigen spdlog::spdlog Threads::Threads
  PRIVATE airdrop_options)

if(AIRDROP_WITH_DDS)
  add_subdirectory(dds)
endif()
