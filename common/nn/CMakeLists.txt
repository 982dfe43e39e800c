# airdrop_nn: the fully connected network and its Adam optimiser, on Eigen.
# airdrop_arch is PUBLIC: every unit that sees Eigen types must agree on -march.
add_library(airdrop_nn STATIC
  adam.cc
  mlp.cc)
target_include_directories(airdrop_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_nn
  PUBLIC airdrop_base airdrop_proto airdrop_arch Eigen3::Eigen
  PRIVATE airdrop_options)
