#!/usr/bin/env bash
# Builds the portable .deb: configures build/package (Release,
# AIRDROP_NATIVE=OFF so the programs run on any x86-64 CPU, no tests or
# benchmarks), builds the programs and runs CPack. Prints the package's path
# on stdout.
# Install it with `apt install ./airdrop_<version>_amd64.deb` (pulls the
# runtime libraries: Fast DDS, Protobuf, spdlog) or unpack it anywhere with
# `dpkg -x`: the programs find their QoS profiles relative to themselves.
# Usage: deploy/package.sh [--build-dir DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$root/build/package"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "package.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
"$root/deploy/install_deps.sh" >&2
# One build of $dir at a time (deploy/test.sh builds it in the background
# while the package test may start).
mkdir -p "$(dirname "$dir")"
exec 9>"$dir.lock"
flock 9
if [[ ! -f "$dir/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DAIRDROP_NATIVE=OFF \
    -DAIRDROP_BUILD_TESTS=OFF -DAIRDROP_BUILD_BENCHMARKS=OFF >/dev/null
fi
native=$(sed -n 's/^AIRDROP_NATIVE:BOOL=//p' "$dir/CMakeCache.txt")
if [[ "$native" != OFF ]]; then
  echo "package.sh: $dir was configured with AIRDROP_NATIVE=$native; use a fresh --build-dir" >&2
  exit 2
fi
cmake --build "$dir" -j"$(nproc)" -- --no-print-directory -s >&2
(cd "$dir" && cpack -G DEB >&2)
ls -t "$dir"/airdrop_*.deb | head -1
