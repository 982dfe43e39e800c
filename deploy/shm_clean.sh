#!/usr/bin/env bash
# Removes stale Fast DDS shared-memory files from /dev/shm: first what
# `fastdds shm clean` removes (segments whose lock files are free), then any
# /dev/shm/fastrtps_* file that no live process maps or holds open. The second
# step is needed because after kill -9 Fast DDS 2.9 leaves port segments
# without lock files, which `fastdds shm clean` does not touch.
# Files in use by any process (another run, another test) are never removed.
# Usage: deploy/shm_clean.sh [-v]
set -uo pipefail
verbose=0
[[ "${1:-}" == -v ]] && verbose=1
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1
shopt -s nullglob
files=(/dev/shm/fastrtps_* /dev/shm/sem.fastrtps_*)
(( ${#files[@]} )) || exit 0
in_use="$( { cat /proc/[0-9]*/maps 2>/dev/null | grep -o '/dev/shm/[^ ]*';
             find /proc/[0-9]*/fd -lname '/dev/shm/*' -printf '%l\n' 2>/dev/null; } | sort -u)"
removed=0
for f in "${files[@]}"; do
  if ! grep -qxF "$f" <<<"$in_use"; then
    rm -f "$f" && removed=$((removed + 1))
  fi
done
(( verbose )) && echo "shm_clean: removed $removed of ${#files[@]} files"
exit 0
