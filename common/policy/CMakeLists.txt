# airdrop_policy: the policy runtime, a trained policy flown by any program
# (common/policy/policy.h): the model, the network and the schemas, no
# transport and no configuration pipeline.
add_library(airdrop_policy STATIC
  policy.cc)
target_include_directories(airdrop_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_policy
  PUBLIC airdrop_base airdrop_proto airdrop_nn airdrop_sim
  PRIVATE airdrop_options)
