#!/usr/bin/env bash
# Formats every C and C++ source git tracks or would track (not ignored) with clang-format and the
# repository's .clang-format (Google style, 100 columns).
# Usage: deploy/format.sh          rewrite the files in place
#        deploy/format.sh --check  change nothing; list the files that need
#                                  formatting and exit 1 if there are any
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
check=0
case "${1:-}" in
  "") ;;
  --check) check=1 ;;
  -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "format.sh: unknown argument '$1' (expected --check or nothing)" >&2; exit 2 ;;
esac
if ! command -v clang-format >/dev/null; then
  echo "format.sh: clang-format is not installed (apt-get install clang-format)" >&2
  exit 2
fi
# Tracked and not deleted in the work tree (a removed file stays listed until
# its removal is committed).
files=()
while IFS= read -r f; do
  [[ -f "$f" ]] && files+=("$f")
done < <(git ls-files --cached --others --exclude-standard '*.cc' '*.h' '*.c' '*.cpp' '*.hpp')
if (( ${#files[@]} == 0 )); then
  echo "format.sh: no sources found under $root" >&2
  exit 2
fi
if (( check )); then
  # 20 files per clang-format, on every core; each misformatted spot is
  # reported as "FILE:LINE:COL: error: code should be clang-formatted".
  out="$(printf '%s\0' "${files[@]}" |
    xargs -0 -n 20 -P "$(nproc)" clang-format --dry-run --Werror 2>&1)" && rc=0 || rc=$?
  mapfile -t bad < <(sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: .*/\1/p' <<<"$out" | sort -u)
  if (( ${#bad[@]} )); then
    printf 'needs formatting (run deploy/format.sh): %s\n' "${bad[@]}" >&2
    exit 1
  fi
  if (( rc != 0 )); then
    printf 'format.sh: clang-format failed:\n%s\n' "$out" >&2
    exit 2
  fi
  echo "format.sh: ${#files[@]} files formatted correctly"
else
  clang-format -i "${files[@]}"
  echo "format.sh: formatted ${#files[@]} files"
fi
