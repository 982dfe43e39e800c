# airdrop_sim: the UAV model (spec §1, 6), its tasks (spec §2, 3, 6), one file
# each under tasks/ with their registry in tasks.cc, the Dubins geometry and
# the drop planner. Reads the configuration's schema (config.proto), not the
# configuration pipeline, which sits above it.
add_library(airdrop_sim STATIC
  drop_planner.cc
  dubins.cc
  dynamics.cc
  geometry.cc
  shaping.cc
  task.cc
  tasks.cc
  tasks/drop.cc
  tasks/guidance.cc
  tasks/turn_round.cc
  uav_env.cc)
target_include_directories(airdrop_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_sim
  PUBLIC airdrop_base airdrop_proto
  PRIVATE airdrop_options)
