# airdrop_dds: the DDS transport (participant, typed writers/readers, topic
# and QoS profile names) over Fast DDS 2.9 and the generated airdrop_idl types.
add_library(airdrop_dds
  network.cc
  participant.cc
  peer_watch.cc
  sample_gate.cc
  reader.cc
  security.cc
  summaries.cc
  writer.cc)
target_include_directories(airdrop_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_dds
  PUBLIC airdrop_idl airdrop_base airdrop_proto airdrop_runtime fastrtps spdlog::spdlog Threads::Threads
  PRIVATE airdrop_options)
# Last-resort QoS file when neither an argument, FASTRTPS_DEFAULT_PROFILES_FILE
# nor an installed copy next to the executable is found (participant.h).
target_compile_definitions(airdrop_dds PRIVATE
  AIRDROP_SOURCE_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/airdrop_qos.xml")
# Default security folder, <source>/deploy/security/pki (security.h).
set_source_files_properties(security.cc PROPERTIES COMPILE_DEFINITIONS AIRDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")


