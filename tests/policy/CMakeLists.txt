# The policy runtime (common/policy): its loading and its agreement with the
# training code, and a program that links it alone.
add_executable(policy_test policy_test.cc)
target_link_libraries(policy_test PRIVATE
  airdrop_policy airdrop_learner GTest::gtest_main airdrop_options)
gtest_discover_tests(policy_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(policy_consumer policy_consumer.cc)
target_link_libraries(policy_consumer PRIVATE airdrop_policy airdrop_options)
# The runtime pulls in no Fast DDS: ldd of the consumer names neither
# libfastrtps nor libfastcdr (and does name the C library, so ldd ran).
add_test(NAME policy.RuntimeLinksNoFastDds
         COMMAND sh -c [=[
libs=$(ldd "$1") || { echo "ldd $1 failed" >&2; exit 1; }
echo "$libs" | grep -q 'libc\.so' || { echo "ldd $1 names no C library: $libs" >&2; exit 1; }
if echo "$libs" | grep -E 'libfast(rtps|cdr)'; then
  echo "FAIL: $1 links Fast DDS (above); the policy runtime must not pull it in" >&2
  exit 1
fi
echo "$1 links no Fast DDS"
]=] sh $<TARGET_FILE:policy_consumer>)
set_tests_properties(policy.RuntimeLinksNoFastDds PROPERTIES LABELS unit)
