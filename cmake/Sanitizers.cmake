# INTERFACE target for sanitizer flags, selected with AIRDROP_SANITIZE
# (e.g. "address;undefined" or "thread"). Any finding fails the program:
# UBSan does not recover, ASan and TSan abort on their first report (set in
# the test environment, see tests/sanitizers.env.cmake).
set(AIRDROP_SANITIZE "" CACHE STRING "Sanitizers to enable (address;undefined or thread)")
add_library(airdrop_sanitizers INTERFACE)
if(AIRDROP_SANITIZE)
  list(JOIN AIRDROP_SANITIZE "," _airdrop_san)
  set(_airdrop_san_flags -fsanitize=${_airdrop_san} -fno-omit-frame-pointer)
  # GCC 12 at -O1 with a sanitizer warns falsely inside system headers
  # (Eigen's AVX-512 transpose, libstdc++'s string); the release build keeps
  # both warnings.
  set(_airdrop_san_compile_only -Wno-uninitialized -Wno-null-dereference)
  if("undefined" IN_LIST AIRDROP_SANITIZE)
    list(APPEND _airdrop_san_flags -fno-sanitize-recover=undefined)
  endif()
  target_compile_options(airdrop_sanitizers INTERFACE ${_airdrop_san_flags}
                                                     ${_airdrop_san_compile_only})
  if("thread" IN_LIST AIRDROP_SANITIZE)
    # Protobuf's headers change the layout of MapFieldBase under TSan
    # (map_field.h adds seq1_/seq2_ when __SANITIZE_THREAD__ is defined), so
    # code built with -fsanitize=thread disagrees with Debian's uninstrumented
    # libprotobuf about every message with a map field (it crashed in
    # Map::operator[] and ByteSizeLong). Hide the macro; keep libstdc++'s
    # shared_ptr annotations, which it gates on it, with _GLIBCXX_TSAN. Our
    # own code asks for AIRDROP_TSAN.
    target_compile_options(airdrop_sanitizers INTERFACE -U__SANITIZE_THREAD__ -D_GLIBCXX_TSAN=1
                                                        -DAIRDROP_TSAN=1)
  endif()
  target_link_options(airdrop_sanitizers INTERFACE ${_airdrop_san_flags})
endif()
