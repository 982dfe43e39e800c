# airdrop_runtime: what a process of the cluster needs besides a transport:
# flags and process options, shutdown, checkpoint files, exit summaries,
# the run's roster and peer tracking, the pause clock.
add_library(airdrop_runtime STATIC
  checkpoint_file.cc
  cli.cc
  network_options.cc
  pause_clock.cc
  peer_tracker.cc
  process_options.cc
  process_summary.cc
  run_roster.cc
  shutdown.cc)
target_include_directories(airdrop_runtime PUBLIC ${PROJECT_SOURCE_DIR})
# --version of every program (common/runtime/cli.h Version()).
set_source_files_properties(cli.cc PROPERTIES COMPILE_DEFINITIONS AIRDROP_VERSION="${PROJECT_VERSION}")
target_link_libraries(airdrop_runtime
  PUBLIC airdrop_base airdrop_proto airdrop_config spdlog::spdlog
  PRIVATE airdrop_options)
