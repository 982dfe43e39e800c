# airdrop_config: a run's configuration from a file, overrides, the task's
# and the schema's defaults, then checked (common/config/config.h).
add_library(airdrop_config STATIC
  config.cc
  config_defaults.cc
  config_file.cc
  config_overrides.cc
  config_reflect.cc
  config_validate.cc)
target_include_directories(airdrop_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_config
  PUBLIC airdrop_base airdrop_proto airdrop_sim
  PRIVATE airdrop_options)
