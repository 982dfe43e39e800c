# INTERFACE target for sanitizer flags, selected with AIRDROP_SANITIZE
# (e.g. "address;undefined" or "thread").
set(AIRDROP_SANITIZE "" CACHE STRING "Sanitizers to enable (address;undefined or thread)")
add_library(airdrop_sanitizers INTERFACE)
if(AIRDROP_SANITIZE)
  list(JOIN AIRDROP_SANITIZE "," _airdrop_san)
  target_compile_options(airdrop_sanitizers INTERFACE -fsanitize=${_airdrop_san} -fno-omit-frame-pointer)
  target_link_options(airdrop_sanitizers INTERFACE -fsanitize=${_airdrop_san})
endif()
