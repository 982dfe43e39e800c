#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs the
# unit, integration, fault-injection, security and multi-host suites (including
# the slow learning test; the multi-host tests emulate hosts with network
# namespaces and skip without root). The fault tests kill, pause and restart cluster processes; the
# disk-full one needs root (it mounts a small tmpfs) and skips otherwise.
# Usage: deploy/test.sh [extra ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/install_deps.sh"
"$root/deploy/build.sh" release
cd "$root/build/release"
# Stale shared-memory segments from killed Fast DDS processes are harmless
# to correctness but waste /dev/shm; clean them before and after.
"$root/deploy/shm_clean.sh" || true
status=0
ctest -L 'unit|slow|integration|faults|security|multihost' --output-on-failure --timeout 900 "$@" || status=$?
"$root/deploy/shm_clean.sh" || true
exit $status
