# airdrop_learner: the DDPG update (no transport).
add_library(airdrop_learner STATIC
  ddpg.cc
)
target_include_directories(airdrop_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_learner PUBLIC airdrop_common PRIVATE airdrop_options)
