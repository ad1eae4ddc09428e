#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `make test-sanitize`: the test suite under the sanitizers (README "Sanitizers and faults").
#  1. ASan + UBSan (gcc, -fsanitize=address,undefined -fno-sanitize-recover=undefined, leak
#     checking on, -O1): the whole development build without the Verilated RTL (-DGLASSES_RTL=OFF:
#     the four Verilated models would add their long compiles and an RTL regression slowed down by
#     the instrumentation; the C++ models the RTL is checked against are in), the fast engine's
#     Highway kernels for AVX3_DL, AVX2 and SCALAR only (tests/sanitize/sanitizer_build.cmake), and
#     every ctest test of it except those that run no C++ of this build (firmware and HDL builds,
#     the generated-files check, the package and unit checks, the arm64 build under qemu) and
#     fuzz.libfuzzer_short (it builds its own ASan+UBSan clang tree).
#  2. TSan: the threaded parts - the run loop's frame queue, the audio thread (with its ALSA fault
#     and serial fault tests), the link's frame ring and its libusb event thread against the
#     umockdev-emulated glasses. (The fast engine's worker pool is left out to keep the run short:
#     its test sweeps every SIMD target with 1-3 threads.)
# Suppressions (tests/sanitize/*.supp) cover uninstrumented system libraries only. Besides the
# tests' exit statuses, the output of every test (ctest -V, DIR/ctest.log) is searched for
# sanitizer reports, and any report fails the run, so a report in a child process whose parent
# test ignores the child's exit status but passes its output on is not lost. (log_path cannot be
# used: umockdev's preload intercepts the runtime's early open of its log file, and the emulated
# USB tests then crash under ASan or lose LD_PRELOAD under TSan.)
#
#   scripts/sanitize.sh [--asan-build DIR] [--tsan-build DIR] [--only asan|tsan] [--jobs N]
#                       [--tests REGEX] [--planted KIND] [--no-build]
#
# --no-build runs the tests of the build folders as they are, neither configured nor built (after
# an interrupted build, or to re-run a few tests); tests whose programs are not built fail.
# --tests REGEX runs only the ASan stage's ctest tests matching REGEX. --planted KIND adds
# tests/sanitize/planted_error.cpp (heap-overflow, use-after-free, leak, signed-overflow: ASan
# stage; data-race: TSan stage), run with its exit status ignored: the script must then fail.
# Exit status 1 when a sanitizer reported an error or a test failed, 2 when a build failed or an
# option is wrong.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
asan_build="$root/build/asan"
tsan_build="$root/build/tsan"
only=""
jobs="$(nproc)"
tests=""
planted=""
no_build=""
usage="usage: sanitize.sh [--asan-build DIR] [--tsan-build DIR] [--only asan|tsan] [--jobs N] [--tests REGEX] [--planted KIND] [--no-build]"
while [ $# -gt 0 ]; do
  if [ "$1" = --no-build ]; then no_build=1; shift; continue; fi
  [ $# -ge 2 ] || { echo "sanitize.sh: option '$1' needs a value; $usage" >&2; exit 2; }
  case "$1" in
    --asan-build) asan_build="$(realpath -m "$2")"; shift 2 ;;
    --tsan-build) tsan_build="$(realpath -m "$2")"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --tests) tests="$2"; shift 2 ;;
    --planted) planted="$2"; shift 2 ;;
    *) echo "sanitize.sh: unknown option '$1'; $usage" >&2; exit 2 ;;
  esac
done
case "$only" in ""|asan|tsan) ;; *) echo "sanitize.sh: --only takes asan or tsan" >&2; exit 2 ;; esac
case "$planted" in
  ""|heap-overflow|use-after-free|leak|signed-overflow|data-race) ;;
  *) echo "sanitize.sh: --planted takes heap-overflow, use-after-free, leak, signed-overflow or data-race" >&2
     exit 2 ;;
esac
supp="$root/tests/sanitize"

# Configures DIR with the sanitizer FLAGS (re-run on an existing DIR, so that it gets this
# script's settings; unchanged settings rebuild nothing); prints what it is doing.
configure() {
  local dir="$1" flags="$2" link="$3"
  shift 3
  [ -n "$no_build" ] && [ -f "$dir/build.ninja" ] && return 0
  echo "sanitize.sh: configuring $dir ($flags)"
  mkdir -p "$dir"
  cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGLASSES_RTL=OFF \
    -DGLASSES_TEST_ARM64=OFF -DGLASSES_TEST_ARMHF=OFF \
    "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" \
    "-DCMAKE_EXE_LINKER_FLAGS=$link" "-DCMAKE_SHARED_LINKER_FLAGS=$link" "$@" \
    >"$dir/configure.log" 2>&1 || { tail -n 30 "$dir/configure.log" >&2; exit 2; }
}

build() {
  local dir="$1"; shift
  local began
  [ -n "$no_build" ] && { echo "sanitize.sh: --no-build: $dir as it is"; return 0; }
  began=$(date +%s)
  local what="${*:-(all)}"
  [ $# -gt 8 ] && what="$# targets"
  echo "sanitize.sh: building $dir: $what with $jobs jobs (log: $dir/build.log)"
  # gtest_discover_tests runs the test programs at build time, the umockdev ones under
  # umockdev-wrapper, whose preload comes ahead of the ASan runtime (see ASAN_OPTIONS below).
  ASAN_OPTIONS="verify_asan_link_order=0:detect_leaks=0" \
    cmake --build "$dir" -j "$jobs" ${1:+--target "$@"} >"$dir/build.log" 2>&1 ||
    { tail -n 40 "$dir/build.log" >&2; exit 2; }
  echo "sanitize.sh: built $dir in $(( $(date +%s) - began )) s (load $(cut -d' ' -f1-3 /proc/loadavg))"
}

# The files the phony TARGET of DIR's build.ninja stands for, directories' "all" expanded.
default_targets() {
  local dir="$1" target="$2" input
  while read -r input; do
    case "$input" in
      */all) default_targets "$dir" "$input" ;;
      *) echo "$input" ;;
    esac
  done < <(ninja -C "$dir" -t query "$target" | sed -n '/^  input:/,/^  outputs:/p' |
    grep -vE '^  (input|outputs):' | awk '{print $NF}')
}

# Fails the run if a sanitizer reported in the output of the tests (DIR/ctest.log, verbose) or of
# the planted error (DIR/planted.log); prints the reports' first lines.
check_logs() {
  local dir="$1" name="$2" lines
  lines="$(grep -hE '^([0-9]+: )?([^ ]+:[0-9]+:[0-9]+: runtime error: |==[0-9]+==ERROR: [A-Za-z]+Sanitizer|WARNING: ThreadSanitizer|SUMMARY: [A-Za-z]+Sanitizer)' \
    "$dir/ctest.log" "$dir/planted.log" 2>/dev/null | sort -u || true)"
  [ -z "$lines" ] && return 0
  echo "sanitize.sh: $name: sanitizer reports (in full: $dir/ctest.log, $dir/planted.log):" >&2
  echo "$lines" | head -n 40 >&2
  status=1
}

# Compiles tests/sanitize/planted_error.cpp with FLAGS into DIR and runs KIND, ignoring its exit
# status as a careless test would.
run_planted() {
  local dir="$1" flags="$2"
  echo "sanitize.sh: planted error '$planted' (tests/sanitize/planted_error.cpp, exit status ignored)"
  # shellcheck disable=SC2086
  c++ -std=c++20 -pthread $flags -o "$dir/planted_error" "$supp/planted_error.cpp" ||
    { echo "sanitize.sh: could not compile the planted error" >&2; exit 2; }
  "$dir/planted_error" "$planted" >"$dir/planted.log" 2>&1 || true
  cat "$dir/planted.log"
}

# ctest in DIR for the tests matching REGEX ("" = all) with the extra arguments; counts them.
run_ctest() {
  local dir="$1" name="$2" regex="$3"
  shift 3
  local began out
  began=$(date +%s)
  out="$dir/ctest.log"
  rm -f "$dir/planted.log"
  # Verbose: the output of passing tests too, for check_logs.
  (cd "$dir" && ctest -V -j "$jobs" --timeout 900 ${regex:+-R "$regex"} "$@") >"$out" 2>&1 ||
    status=1
  grep -E '^[0-9]+% tests passed|^The following tests FAILED|^[[:space:]]+[0-9]+ - ' "$out" || true
  echo "sanitize.sh: $name: ctest took $(( $(date +%s) - began )) s (load $(cut -d' ' -f1-3 /proc/loadavg); log: $out)"
}
status=0

run_asan() {
  local flags="-g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
  # -O1 (ASan's recommended level) instead of -O3: it halves the compile time of this build.
  configure "$asan_build" "$flags" "-fsanitize=address,undefined" \
    "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" \
    "-DCMAKE_PROJECT_glasses_INCLUDE=$supp/sanitizer_build.cmake"
  # Everything `all` builds but the benchmarks and corpus/seed tools, which no ctest test runs
  # (the tests' helper programs come in through their add_dependencies).
  local programs=()
  if [ -z "$no_build" ]; then
    mapfile -t programs < <(default_targets "$asan_build" all | sort -u |
      grep -vE '^bin/(bench_.*|engine_profile|soak_link|fuzz_make_seeds|flash_make_fuzz_seeds)$')
    [ "${#programs[@]}" -gt 0 ] || { echo "sanitize.sh: no targets in $asan_build" >&2; exit 2; }
  fi
  build "$asan_build" "${programs[@]}"
  # verify_asan_link_order=0: umockdev-wrapper and the pty shim preload uninstrumented libraries
  # ahead of the ASan runtime (it still intercepts everything: the preloads define no malloc).
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:verify_asan_link_order=0:detect_stack_use_after_return=1:strict_string_checks=1"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  local skip='^(fuzz\.libfuzzer_short|haptic_firmware_build|haptic_firmware_sam3x_build|bridge\.BridgeFirmware\.BuildsFromSources|GlassesBoard\..*|LinkProtocol\.GeneratedFilesUpToDate|Deploy\.Package.*|Deploy\.UnitVerify.*|Deploy\.Cross.*)$'
  echo "sanitize.sh: ASan+UBSan: ctest in $asan_build${tests:+ -R \"$tests\"} (skipped: $skip)"
  run_ctest "$asan_build" "ASan+UBSan" "$tests" -E "$skip"
  case "$planted" in
    heap-overflow|use-after-free|leak|signed-overflow) run_planted "$asan_build" "$flags -O1" ;;
  esac
  check_logs "$asan_build" "ASan+UBSan"
  unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS
}

run_tsan() {
  local flags="-g1 -fno-omit-frame-pointer -fsanitize=thread"
  # The fast engine is not run under TSan: its kernels for three targets only, to build quickly.
  configure "$tsan_build" "$flags" "-fsanitize=thread" \
    "-DCMAKE_PROJECT_glasses_INCLUDE=$supp/sanitizer_build.cmake"
  local targets=(frame_queue_test test_feedback test_feedback_faults test_link)
  # The umockdev tests exist when umockdev is installed (tests/link_usb/CMakeLists.txt).
  if grep -qE '^build bin/link_driver_test[ :]' "$tsan_build/build.ninja"; then
    targets+=(link_driver_test emulated_glasses_test)
  fi
  build "$tsan_build" "${targets[@]}"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
  # The ctest names of those executables' tests (gtest_discover_tests lists them); --tests does
  # not narrow this stage (ctest takes one -R).
  local pattern='^(FrameQueue|feedback\.AsyncAudioOutput|feedback\.AudioFault|feedback\.SerialFault|LinkFrameRing|LinkBackoff|LinkUsbDevice|LinkDriverTest|EmulatedGlassesTest)'
  echo "sanitize.sh: TSan: ctest -R '$pattern' in $tsan_build"
  run_ctest "$tsan_build" "TSan" "$pattern"
  [ "$planted" = data-race ] && run_planted "$tsan_build" "$flags -O1"
  check_logs "$tsan_build" "TSan"
  unset TSAN_OPTIONS
}

start=$(date +%s)
[ "$only" != "tsan" ] && run_asan
[ "$only" != "asan" ] && run_tsan
echo "sanitize.sh: done in $(( $(date +%s) - start )) s, $([ $status -eq 0 ] && echo 'no findings' || echo 'FAILED')"
exit $status
