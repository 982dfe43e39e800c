#!/usr/bin/env bash
# Installs, from Debian's packages, whatever airdrop needs and the machine lacks.
# Idempotent: a second run installs nothing and returns quickly.
set -euo pipefail

packages=(
  build-essential cmake
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libprotobuf-dev protobuf-compiler libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox
  cyclonedds-dev cyclonedds-tools
  iproute2 nftables
  clang clang-format git
)
# Optional extras: PyTorch peer for the learner benchmark. Only installed with
# --extras. (Cyclone DDS, for the cross-vendor test tests/interop, is required.)
extras=(python3-torch libopenblas0-pthread)

want=("${packages[@]}")
if [[ "${1:-}" == "--extras" ]]; then want+=("${extras[@]}"); fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "airdrop: installing missing packages: ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
