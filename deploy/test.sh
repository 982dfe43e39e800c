#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs the
# unit and integration suites (including the slow learning test).
# Usage: deploy/test.sh [extra ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install_deps.sh"
"$root/deploy/build.sh" release
cd "$root/build/release"
# Stale shared-memory segments from killed Fast DDS processes are harmless
# to correctness but waste /dev/shm; clean them before and after.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
status=0
ctest -L 'unit|integration' --output-on-failure --timeout 900 "$@" || status=$?
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
exit $status
