# replay: the prioritised experience replay core (spec §4). Knows
# nothing of DDS; the replay service executable links this library.
add_library(airdrop_replay STATIC
  batch_checks.cc
  rate_limiter.cc
  replay_table.cc
  selectors/prioritized.cc
  selectors/uniform.cc
  stream_ledger.cc
  sum_tree.cc
  table_snapshot.cc
)
target_include_directories(airdrop_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_replay
  PUBLIC airdrop_base Threads::Threads
  PRIVATE airdrop_options)

# The table a RunConfig describes and the protobuf form of its checkpoints
# (need the protos, so kept apart from the dependency-free core above).
add_library(airdrop_replay_config STATIC table_config.cc table_checkpoint.cc)
target_include_directories(airdrop_replay_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_replay_config PUBLIC airdrop_replay airdrop_base airdrop_proto airdrop_config PRIVATE airdrop_options)

if(AIRDROP_WITH_DDS)
  add_library(airdrop_replay_service STATIC service.cc)
  target_link_libraries(airdrop_replay_service PUBLIC airdrop_base airdrop_proto airdrop_replay airdrop_replay_config airdrop_sim
    airdrop_runtime airdrop_dds spdlog::spdlog PRIVATE airdrop_options)
  add_executable(airdrop-replay main.cc)
  target_link_libraries(airdrop-replay PRIVATE airdrop_replay_service airdrop_options)
endif()
