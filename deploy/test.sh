#!/usr/bin/env bash
# The README's test command: installs what is missing, then for each CMake
# preset builds it and runs its suites (CMakePresets.json, testPresets). With
# no --preset it runs all three in turn, as CI does (each runs even if an
# earlier one failed; the exit status is non-zero if any failed):
#   release     unit, slow (learning), integration, faults,
#               security and multihost. The fault tests kill, pause and
#               restart cluster processes; the disk-full one needs root (it
#               mounts a small tmpfs) and the multi-host ones need
#               CAP_NET_ADMIN (network namespaces); both skip otherwise.
#   asan-ubsan  unit and integration under AddressSanitizer (with
#               LeakSanitizer) and UndefinedBehaviorSanitizer.
#   tsan        unit and integration under ThreadSanitizer.
# Any sanitizer report fails its test (tests/sanitizers/ holds the
# suppressions, each with its reason). With all three, the portable package
# and the sanitizer builds are built at nice 19 while release's tests run.
# Usage: deploy/test.sh [--preset release|asan-ubsan|tsan] [extra ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
preset=all
if [[ "${1:-}" == "--preset" ]]; then
  preset="${2:-}"
  shift 2 || true
elif [[ "${1:-}" == --preset=* ]]; then
  preset="${1#--preset=}"
  shift
fi
case "$preset" in
  all)
    "$root/deploy/install_deps.sh"
    status=0
    all_start=$SECONDS
    "$root/deploy/build.sh" release || status=1
    # Many suites wait on timers, pauses and peers and leave a core idle.
    # Meanwhile build what comes next at the lowest CPU priority, one build
    # at a time: during release's tests the portable package (release's last
    # test installs it; package.sh holds a lock, so that test waits for this
    # build rather than race it) and asan-ubsan, then tsan, also during
    # asan-ubsan's tests. Against nice 19 a test keeps about 98 % of a core.
    # Each preset's own build below finishes what is left and reports any
    # error; these logs are only for the curious.
    mkdir -p "$root/build"
    (
      nice -n 19 "$root/deploy/package.sh" >/dev/null 2>"$root/build/prebuild-package.log"
      nice -n 19 "$root/deploy/build.sh" asan-ubsan >"$root/build/prebuild-asan-ubsan.log" 2>&1
    ) &
    declare -A prebuild=([asan-ubsan]=$!)
    (
      while kill -0 "${prebuild[asan-ubsan]}" 2>/dev/null; do sleep 2; done
      nice -n 19 "$root/deploy/build.sh" tsan >"$root/build/prebuild-tsan.log" 2>&1
    ) &
    prebuild[tsan]=$!
    for p in release asan-ubsan tsan; do
      start=$SECONDS
      if [[ -n "${prebuild[$p]:-}" ]]; then
        wait "${prebuild[$p]}" || true
        echo "test.sh: background build of $p done $((SECONDS - all_start)) s after the start" >&2
      fi
      "$root/deploy/test.sh" --preset "$p" "$@" || status=1
      echo "test.sh: preset $p finished in $((SECONDS - start)) s" >&2
    done
    echo "test.sh: all presets finished in $((SECONDS - all_start)) s" >&2
    exit $status
    ;;
  release|asan-ubsan|tsan) ;;
  *) echo "test.sh: unknown preset '$preset' (expected release, asan-ubsan or tsan)" >&2; exit 2 ;;
esac
"$root/deploy/install_deps.sh"
"$root/deploy/build.sh" "$preset"
cd "$root"
# Stale shared-memory segments from killed Fast DDS processes are harmless
# to correctness but waste /dev/shm; clean them before and after.
"$root/deploy/shm_clean.sh" || true
status=0
start=$SECONDS
ctest --preset "$preset" "$@" || status=$?
echo "test.sh: preset $preset: ctest exit $status in $((SECONDS - start)) s" >&2
"$root/deploy/shm_clean.sh" || true
exit $status
