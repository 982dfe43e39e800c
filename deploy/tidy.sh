#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy's checks, every warning an error) over every
# C++ source of the project, with the compile commands of a configured build
# (default build/release; deploy/build.sh release makes it), on all cores.
# Headers are checked where the project's sources include them; generated
# code (build/gen) is not checked. Clang's thread-safety analysis of the
# annotations of common/base/mutex.h runs too, with the flags of
# deploy/check_thread_safety.sh. Exits non-zero if any check fails.
# Usage: deploy/tidy.sh [--build-dir DIR] [FILE_REGEX]   e.g. deploy/tidy.sh 'replay/.*\.cc'
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$root/build/release"
if [[ "${1:-}" == "--build-dir" ]]; then dir="$2"; shift 2; fi
filter="${1:-(common|actor|learner|replay|tests)/.*\.(cc|c)}"
[[ -f "$dir/compile_commands.json" ]] || {
  echo "tidy.sh: no $dir/compile_commands.json: run deploy/build.sh release first" >&2
  exit 2
}
command -v run-clang-tidy >/dev/null || {
  echo "tidy.sh: run-clang-tidy is not installed (apt-get install clang-tidy)" >&2
  exit 2
}
run-clang-tidy -quiet -p "$dir" -j "$(nproc)" \
  -extra-arg=-Wthread-safety -extra-arg=-Wthread-safety-beta \
  -extra-arg=-Werror=thread-safety -extra-arg=-Werror=thread-safety-beta \
  -header-filter "^$root/(common|actor|learner|replay|tests)/" \
  "^$root/$filter\$"
