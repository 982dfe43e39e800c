# airdrop_base: the ground floor (common/CMakeLists.txt): status and checks,
# file I/O, strict parsing, strings, random streams, the stop state and
# backoff, annotated mutexes. Includes nothing of airdrop's.
add_library(airdrop_base STATIC
  file_io.cc
  parse.cc
  strings.cc)
target_include_directories(airdrop_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(airdrop_base
  PUBLIC spdlog::spdlog Threads::Threads
  PRIVATE airdrop_options)
