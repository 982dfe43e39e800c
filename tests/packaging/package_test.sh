#!/usr/bin/env bash
# Packaging tests (tests/packaging/CMakeLists.txt):
#   package_test.sh install BUILD_DIR   cmake --install BUILD_DIR into a
#       temporary prefix, then run the installed programs from there.
#   package_test.sh deb SOURCE_DIR      build the portable .deb
#       (deploy/package.sh), unpack it into a temporary root with dpkg -x, check
#       its metadata, that its code is portable, and run the programs.
# Each check prints what failed and the script exits 1; it removes what it made.
set -uo pipefail
mode="${1:?usage: package_test.sh install BUILD_DIR | deb SOURCE_DIR}"
arg="${2:?missing directory}"
tmp="$(mktemp -d /tmp/airdrop-package-test.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
expect_file() { [[ -f "$1" ]] || fail "missing $1"; }

# Runs the installed programs under PREFIX (bin/, share/airdrop/).
check_prefix() {
  local prefix="$1" version
  for p in airdrop-train airdrop-eval airdrop-actor airdrop-replay airdrop-learner airdrop-spy; do
    [[ -x "$prefix/bin/$p" ]] || { fail "$prefix/bin/$p not installed"; continue; }
    "$prefix/bin/$p" --help >"$tmp/help.txt" 2>&1 || fail "$p --help exited $?"
    grep -q -- "--version" "$tmp/help.txt" || fail "$p --help lists no --version"
  done
  expect_file "$prefix/share/airdrop/qos/airdrop_qos.xml"
  expect_file "$prefix/share/airdrop/idl/airdrop.idl"
  expect_file "$prefix/share/airdrop/proto/config.proto"
  expect_file "$prefix/share/doc/airdrop/README.md"
  version="$("$prefix/bin/airdrop-train" --version)" || fail "airdrop-train --version exited $?"
  [[ "$version" =~ ^airdrop-train\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "airdrop-train --version printed '$version'"
  "$prefix/bin/airdrop-learner" --check-config --task guidance >"$tmp/cfg.txt" 2>"$tmp/cfg.err" \
    || fail "airdrop-learner --check-config exited $?: $(cat "$tmp/cfg.err")"
  grep -q "task: GUIDANCE" "$tmp/cfg.txt" || fail "--check-config printed no task: GUIDANCE"
  # A real (short) training run from the installed copy, away from the
  # source tree, and an evaluation of the policy it wrote.
  (cd "$tmp" && "$prefix/bin/airdrop-train" --quiet --task turn_round --episodes 20 \
     --set eval.episodes=10 --out "$tmp/run" >"$tmp/train.txt" 2>&1) \
    || fail "installed airdrop-train exited $?: $(tail -5 "$tmp/train.txt")"
  expect_file "$tmp/run/policy.pb"
  "$prefix/bin/airdrop-eval" --policy "$tmp/run/policy.pb" --eval-episodes 10 --json >"$tmp/eval.json" 2>&1 \
    || fail "installed airdrop-eval exited $?: $(cat "$tmp/eval.json")"
  grep -q '"win_rate"' "$tmp/eval.json" || fail "airdrop-eval --json printed no win_rate"
}

case "$mode" in
  install)
    cmake --install "$arg" --prefix "$tmp/prefix" --component airdrop >"$tmp/install.log" 2>&1 \
      || { cat "$tmp/install.log" >&2; fail "cmake --install $arg failed"; }
    check_prefix "$tmp/prefix"
    ;;
  deb)
    deb="$("$arg/deploy/package.sh" --build-dir "${AIRDROP_PACKAGE_BUILD_DIR:-$arg/build/package}" 2>"$tmp/package.log")" \
      || { tail -30 "$tmp/package.log" >&2; fail "deploy/package.sh failed"; exit 1; }
    [[ -f "$deb" ]] || { fail "deploy/package.sh printed '$deb', not a .deb"; exit 1; }
    echo "package: $deb ($(du -h "$deb" | cut -f1))"
    [[ "$(dpkg-deb -f "$deb" Package)" == airdrop ]] || fail "package name is not airdrop"
    depends="$(dpkg-deb -f "$deb" Depends)"
    for lib in libfastrtps libprotobuf libspdlog; do
      [[ "$depends" == *"$lib"* ]] || fail "Depends lacks $lib: $depends"
    done
    dpkg -x "$deb" "$tmp/root" || fail "dpkg -x $deb failed"
    # Portable: no AVX (ymm) or AVX-512 (zmm) registers in airdrop's own
    # code, which a -march=native build on this machine uses throughout.
    for p in airdrop-train airdrop-learner airdrop-actor; do
      n="$(objdump -d --no-show-raw-insn "$tmp/root/usr/bin/$p" | grep -cE '%[yz]mm[0-9]')"
      [[ "$n" == 0 ]] || fail "$p uses $n AVX/AVX-512 instructions: not portable"
    done
    check_prefix "$tmp/root/usr"
    ;;
  *) echo "package_test.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
if ((failures)); then
  echo "package_test.sh $mode: $failures check(s) failed" >&2
  exit 1
fi
echo "package_test.sh $mode: all checks passed"
