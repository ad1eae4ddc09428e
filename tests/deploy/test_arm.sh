#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `make cross` / `make test-arm`: the device build (-DGLASSES_DEV=OFF, tests on) cross-compiled for
# ARCH (arm64 | armhf) with cmake/toolchain-*.cmake, and its tests run under qemu-user.
#   test_arm.sh build ARCH CROSS_DIR            configure and build
#   test_arm.sh test ARCH CROSS_DIR X86_DIR     also list the x86 device build's tests (X86_DIR),
#                                               compare the two lists, run the cross tests under qemu
# The x86 device build only lists its tests, so it is built without optimisation (-O0, no debug
# information) and only its GoogleTest programs are built (the names ctest shows come from the
# CMake files and from those programs' sources, never from the optimisation; no test source uses
# NDEBUG): about a fifth of a Release build of everything. Every cross test has a time limit
# (its own TIMEOUT, else QEMU_TEST_TIMEOUT, 600 s).
# The lists must be equal except for the x86-only tests: those that run under umockdev-wrapper
# (tests/link_usb's emulated_glasses_test and link_driver_test: umockdev preloads a library into
# the test to emulate /dev and /sys, which does not work through qemu-user, and Debian's umockdev
# is not installed for the target).
set -euo pipefail
mode="${1:?usage: test_arm.sh build|test ARCH CROSS_DIR [X86_DIR]}"
arch="${2:?ARCH: arm64 or armhf}"
cross="${3:?CROSS_DIR}"
x86="${4:-}"
root="$(cd "$(dirname "$0")/../.." && pwd)"
jobs="${JOBS:-$(nproc)}"
case "$arch" in
  arm64) toolchain="$root/cmake/toolchain-aarch64-linux-gnu.cmake" ;;
  armhf) toolchain="$root/cmake/toolchain-arm-linux-gnueabihf.cmake" ;;
  *) echo "test_arm.sh: ARCH must be arm64 or armhf, not '$arch'" >&2; exit 2 ;;
esac

configure() {  # dir, extra cmake args...
  local dir="$1"
  shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    echo "test_arm.sh: configuring $dir"
    cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGLASSES_DEV=OFF \
      -DGLASSES_RTL=OFF "$@" >"$dir.configure.log" 2>&1 ||
      { tail -20 "$dir.configure.log"; echo "test_arm.sh: configuring $dir failed" >&2; exit 1; }
    grep "Highway targets" "$dir.configure.log" || true
  fi
}
build() {  # dir [targets...]
  local dir="$1"
  shift
  echo "test_arm.sh: building $dir${1:+ ($# test programs)} (-j $jobs)"
  cmake --build "$dir" -j "$jobs" ${1:+--target "$@"} >"$dir.build.log" 2>&1 ||
    { grep -A12 "FAILED" "$dir.build.log" | head -40; echo "test_arm.sh: building $dir failed" >&2; exit 1; }
}

triplet="$(sed -n 's/^set(GLASSES_CROSS_TRIPLET \(.*\))$/\1/p' "$toolchain")"
for tool in "$triplet-g++" "$(sed -n 's/^set(GLASSES_CROSS_QEMU \(.*\))$/\1/p' "$toolchain")"; do
  command -v "$tool" >/dev/null ||
    { echo "test_arm.sh: $tool is not installed: bash scripts/deps.sh cross --arch $arch" >&2; exit 1; }
done
mkdir -p "$(dirname "$cross")"
configure "$cross" -DCMAKE_TOOLCHAIN_FILE="$toolchain"
build "$cross"
[ "$mode" = build ] && { echo "test_arm.sh: $arch device build in $cross"; exit 0; }
[ "$mode" = test ] || { echo "test_arm.sh: mode must be build or test" >&2; exit 2; }
[ -n "$x86" ] || { echo "test_arm.sh: test needs the x86 device build's folder" >&2; exit 2; }

# Test names, and those run under umockdev-wrapper (x86 only).
list_tests() {  # dir -> "NAME<TAB>COMMAND0" lines
  ctest --test-dir "$1" --show-only=json-v1 | python3 -c '
import json, sys
for t in json.load(sys.stdin)["tests"]:
    cmd = t.get("command") or [""]
    print(t["name"] + "\t" + cmd[0])'
}

mkdir -p "$(dirname "$x86")"
configure "$x86" -DCMAKE_BUILD_TYPE=ListOnly -DCMAKE_CXX_FLAGS_LISTONLY=-O0 -DCMAKE_C_FLAGS_LISTONLY=-O0
# The GoogleTest programs: gtest_discover_tests() writes TARGET[1]_include.cmake for each at
# configure time (rebuilt on every run, so that the list follows the sources).
mapfile -t gtest_programs < <(find "$x86" -name '*\[1\]_include.cmake' -printf '%f\n' |
  sed 's/\[1\]_include\.cmake$//' | sort -u)
[ ${#gtest_programs[@]} -gt 0 ] || { echo "test_arm.sh: no GoogleTest program in $x86" >&2; exit 1; }
build "$x86" "${gtest_programs[@]}"
x86_list="$(list_tests "$x86")"
arm_list="$(list_tests "$cross")"
x86_names="$(cut -f1 <<<"$x86_list" | sort)"
x86_only="$(awk -F'\t' '$2 ~ /umockdev-wrapper$/ {print $1}' <<<"$x86_list" | sort)"
arm_names="$(cut -f1 <<<"$arm_list" | sort)"
expected="$(comm -23 <(echo "$x86_names") <(echo "$x86_only"))"
n_x86=$(grep -c . <<<"$x86_names" || true)
n_only=$(grep -c . <<<"$x86_only" || true)
n_arm=$(grep -c . <<<"$arm_names" || true)
echo "test_arm.sh: x86 device build $n_x86 tests ($n_only x86-only, under umockdev-wrapper); $arch $n_arm tests"
if grep -q "_NOT_BUILT$" <<<"$x86_names$arm_names"; then
  echo "test_arm.sh: a test program was not built:" $(grep "_NOT_BUILT$" <<<"$x86_names$arm_names") >&2
  exit 1
fi
if [ "$expected" != "$arm_names" ]; then
  echo "test_arm.sh: the $arch test list differs from x86's device tests:" >&2
  diff <(echo "$expected") <(echo "$arm_names") | sed -n '1,20p' >&2
  exit 1
fi

# Host-only checks that never run a target program and do not depend on ARCH: the short libFuzzer
# runs (they build the x86 clang fuzz build, minutes) and the board RTL's testbenches (iverilog).
# They are in the list compared above; the development build's `make test` runs them.
host_only='^(fuzz\.libfuzzer_short|GlassesBoard\.)'
# The emulator command of the cross build (CMAKE_CROSSCOMPILING_EMULATOR, a CMake list).
IFS=';' read -r -a emulator <<<"$(grep -m1 '^CMAKE_CROSSCOMPILING_EMULATOR' "$cross/CMakeCache.txt" | cut -d= -f2)"
echo "test_arm.sh: running the $arch tests under ${emulator[*]}" \
  "except $(grep -cE "$host_only" <<<"$arm_names") host-only checks ($host_only)"
# Tests that start a target program themselves run it through the emulator too (the kernel would
# need a binfmt_misc entry for qemu): tests/common/test_emulator.hpp reads this.
export GLASSES_TEST_EMULATOR="${emulator[*]}"
# armhf: Debian's 32-bit libespeak-ng lists its voices with readdir() without large-file support,
# and under qemu-user the host's ext4 gives 64-bit directory offsets, so readdir() fails with
# EOVERFLOW and espeak-ng finds no voice (a 32-bit kernel on the board gives 32-bit offsets to a
# 32-bit program; tmpfs gives small ones to both): the tests read a copy of the data on tmpfs.
if [ "$arch" = armhf ] && [ -d "/usr/lib/$triplet/espeak-ng-data" ]; then
  espeak_copy="$(mktemp -d /dev/shm/glasses-espeak.XXXXXX)"
  trap 'rm -rf "$espeak_copy"' EXIT
  cp -r "/usr/lib/$triplet/espeak-ng-data" "$espeak_copy/"
  export ESPEAK_DATA_PATH="$espeak_copy"
fi
ctest --test-dir "$cross" --output-on-failure -j "$jobs" --timeout "${QEMU_TEST_TIMEOUT:-600}" -E "$host_only" \
  >"$cross.ctest.log" 2>&1 && ok=1 || ok=0
grep -E "tests passed|tests failed|Total Test time" "$cross.ctest.log" || true
# The Highway targets that ran the fast engine against the model's golden words.
timeout 300 "${emulator[@]}" "$cross/bin/test_fast_golden" 2>&1 |
  grep -E "targets on this CPU|engine runs| words differ" | sed "s/^/test_arm.sh: $arch: /" || true
if [ "$arch" = armhf ]; then
  # The engine takes its NEON kernels on any armv7 CPU with NEON (fast_kernels.cpp, "stage:
  # dispatch"), the Cortex-A9 too, which has no VFPv4, although Highway compiles them with
  # +neon-vfpv4 (qemu's cortex-a9 model runs VFPv4 code, so this is checked in the program).
  vfpv4="$("$triplet-objdump" -d --no-show-raw-insn "$cross/bin/glasses" | awk '
    /^[0-9a-f]+ <.*>:$/ { neon = index($0, "N_NEON") > 0; next }
    neon && /\tv(fma|fms|fnma|fnms)\.|\tvcvt[a-z]*\.f(16\.f32|32\.f16)/' | head -5)"
  if [ -n "$vfpv4" ]; then
    echo "test_arm.sh: the armhf NEON kernels use VFPv4 or half-precision instructions, which the Cortex-A9 lacks:" >&2
    echo "$vfpv4" >&2
    ok=0
  else
    echo "test_arm.sh: armhf: the NEON kernels of bin/glasses hold no VFPv4 or half-precision instruction"
  fi
fi
if [ "$ok" != 1 ]; then
  grep -B2 -A30 "FAILED\|\*\*\*Failed\|Failed  \|Timeout" "$cross.ctest.log" | head -80 >&2
  echo "test_arm.sh: $arch tests failed (log: $cross.ctest.log)" >&2
  exit 1
fi
echo "test_arm.sh: $arch: all $n_arm device tests but the $(grep -cE "$host_only" <<<"$arm_names") host-only ones passed under qemu (log: $cross.ctest.log)"
