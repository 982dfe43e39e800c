# INTERFACE target for sanitizer flags, selected with AIRDROP_SANITIZE
# (e.g. "address;undefined" or "thread"). Any finding fails the program:
# UBSan does not recover, ASan and TSan abort on their first report (set in
# the test environment, see tests/sanitizers.env.cmake).
set(AIRDROP_SANITIZE "" CACHE STRING "Sanitizers to enable (address;undefined or thread)")
add_library(airdrop_sanitizers INTERFACE)
if(AIRDROP_SANITIZE)
  list(JOIN AIRDROP_SANITIZE "," _airdrop_san)
  set(_airdrop_san_flags -fsanitize=${_airdrop_san} -fno-omit-frame-pointer)
  if("undefined" IN_LIST AIRDROP_SANITIZE)
    list(APPEND _airdrop_san_flags -fno-sanitize-recover=undefined)
  endif()
  target_compile_options(airdrop_sanitizers INTERFACE ${_airdrop_san_flags})
  target_link_options(airdrop_sanitizers INTERFACE ${_airdrop_san_flags})
endif()
