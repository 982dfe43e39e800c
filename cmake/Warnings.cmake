# INTERFACE target carrying the project's warning flags; linked PRIVATE (via
# airdrop_options) so they never leak to consumers or generated code.
add_library(airdrop_warnings INTERFACE)
target_compile_options(airdrop_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
  # GCC 12 reports false positives inside Eigen's AVX-512 intrinsics.
  -Wno-maybe-uninitialized)
option(AIRDROP_WERROR "Treat warnings as errors" OFF)
if(AIRDROP_WERROR)
  target_compile_options(airdrop_warnings INTERFACE -Werror)
endif()
