# airdrop-spy: a thin main over airdrop_dds_spy (options, formatting, the app),
# which the tests link too.
add_library(airdrop_dds_spy
  format.cc
  spy.cc)
target_include_directories(airdrop_dds_spy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_dds_spy PUBLIC airdrop_dds PRIVATE airdrop_options)

add_executable(airdrop-spy main.cc)
target_link_libraries(airdrop-spy PRIVATE airdrop_dds_spy airdrop_options Threads::Threads)

install(TARGETS airdrop-spy RUNTIME DESTINATION bin)
