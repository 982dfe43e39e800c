# airdrop_proto: the protobuf schemas, generated at build time into
# ${PROJECT_BINARY_DIR}/gen (code includes "common/proto/<name>.pb.h").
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
