#!/usr/bin/env bash
# Checks the locking the code declares (common/base/mutex.h: GUARDED_BY,
# REQUIRES, EXCLUDES, ...) with Clang's thread-safety analysis: runs
# clang++ -fsyntax-only -Wthread-safety(-beta) as errors over every
# source of the project's programs and libraries that includes
# common/base/mutex.h, directly or through other project headers, and over
# the tests that include it directly (the other tests only call annotated
# classes, whose locks they cannot name: --all checks them too). It uses the
# include paths and defines of a configured build's compile_commands.json
# (default build/release): the build's compiler, usually GCC, is swapped for
# clang++ and its warning flags are dropped, so that only the analysis
# speaks. Generated code is not checked. Needs the build's generated headers
# (protobuf, IDL): build first.
# Exit status: 0 when every source is clean, 1 when any breaks its
# annotations, 2 on a usage or setup error, 77 when clang++ is not
# installed (the CTest tidy.ThreadSafetyAnnotationsHold then skips).
# Usage: deploy/check_thread_safety.sh [--build-dir DIR] [--jobs N] [--all] [--list]
#   --all   every test that includes the header indirectly, too
#   --list  print the sources that would be checked, check nothing
# CLANGXX overrides the compiler (default: clang++).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$root/build/release"
jobs=2
list=0
all=0
while (($#)); do
  case "$1" in
    --build-dir) dir="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --list) list=1; shift ;;
    --all) all=1; shift ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check_thread_safety.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
clang="${CLANGXX:-clang++}"
if ! command -v "$clang" >/dev/null; then
  echo "check_thread_safety.sh: $clang is not installed (apt-get install clang): not checked" >&2
  exit 77
fi
[[ -f "$dir/compile_commands.json" ]] || {
  echo "check_thread_safety.sh: no $dir/compile_commands.json: configure a build first" >&2
  exit 2
}
exec python3 - "$root" "$dir" "$(command -v "$clang")" "$jobs" "$list" "$all" <<'EOF'
import concurrent.futures
import json
import os
import re
import shlex
import subprocess
import sys

root, build, clang = sys.argv[1:4]
jobs, list_only, every_test = int(sys.argv[4]), sys.argv[5] == "1", sys.argv[6] == "1"
HEADER = "common/base/mutex.h"
FOLDERS = ("common", "actor", "learner", "replay", "spy", "tests")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
FLAGS = ["-fsyntax-only", "-Wno-everything", "-Wthread-safety", "-Wthread-safety-beta",
         "-Werror=thread-safety", "-Werror=thread-safety-beta"]

# The project's include graph, by quoted includes (root-relative, as the
# project writes them, or relative to the including file).
includes = {}
for folder in FOLDERS:
    for base, _, names in os.walk(os.path.join(root, folder)):
        for name in names:
            if name.endswith((".h", ".cc")):
                path = os.path.relpath(os.path.join(base, name), root)
                with open(os.path.join(root, path), encoding="utf-8") as f:
                    found = []
                    for inc in INCLUDE.findall(f.read()):
                        local = os.path.normpath(os.path.join(os.path.dirname(path), inc))
                        found.append(inc if os.path.exists(os.path.join(root, inc)) else local)
                    includes[path] = found

reaches = {}
def reaches_header(path, seen=()):
    if path == HEADER:
        return True
    if path in reaches:
        return reaches[path]
    if path in seen:
        return False
    result = any(reaches_header(i, seen + (path,)) for i in includes.get(path, []))
    reaches[path] = result
    return result

# One command per source (a source built into several targets is checked once).
with open(os.path.join(build, "compile_commands.json"), encoding="utf-8") as f:
    entries = json.load(f)
commands = {}
for e in entries:
    path = os.path.relpath(os.path.realpath(e["file"]), root)
    if path.startswith("..") or not path.endswith(".cc") or path not in includes:
        continue
    if path in commands or not reaches_header(path):
        continue
    if path.startswith("tests/") and not every_test and HEADER not in includes[path]:
        continue
    commands[path] = e

def clang_command(entry):
    args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    out = [clang]
    skip = False
    for a in args[1:]:
        if skip:
            skip = False
            continue
        if a == "-o":
            skip = True
            continue
        # The build's own warnings (and GCC-only ones); the output and the
        # source, given again below.
        if a in ("-c", "-w") or a.startswith("-W") or os.path.realpath(
                os.path.join(entry["directory"], a)) == os.path.realpath(entry["file"]):
            continue
        out.append(a)
    return out + FLAGS + [entry["file"]]

if list_only:
    print("\n".join(sorted(commands)))
    sys.exit(0)

def check(path):
    entry = commands[path]
    run = subprocess.run(clang_command(entry), cwd=entry["directory"], capture_output=True,
                         text=True)
    return path, run.returncode, run.stdout + run.stderr

failed = []
with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
    for path, code, output in pool.map(check, sorted(commands)):
        if code != 0:
            failed.append(path)
            sys.stdout.write(output)
            print(f"check_thread_safety: {path}: FAILED")
if not commands:
    print(f"check_thread_safety: no source in {build}/compile_commands.json includes {HEADER}")
    sys.exit(2)
if failed:
    print(f"check_thread_safety: {len(failed)} of {len(commands)} sources break their "
          f"thread-safety annotations: {' '.join(failed)}")
    sys.exit(1)
print(f"check_thread_safety: {len(commands)} sources that include {HEADER} are clean under "
      f"{os.path.basename(clang)} {' '.join(FLAGS[1:])}")
EOF
