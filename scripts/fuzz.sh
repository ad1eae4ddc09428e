#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The libFuzzer targets of tests/fuzz: builds the clang fuzz build (its own folder, every project
# library compiled with -fsanitize=address,undefined and libFuzzer's coverage instrumentation) and
# runs each target, then prints one line per target: executions, executions per second, coverage
# (edges, features), corpus size, crashes.
#
#   scripts/fuzz.sh [--build DIR] [--runs N] [--time S] [--targets a,b] [--short] [--planted]
#
#   --runs N     inputs per target after the seeds (default 100000; `make fuzz FUZZ_RUNS=N`)
#   --time S     at most S seconds per target (default 3600; `make fuzz FUZZ_TIME=S`)
#   --short      the fixed run of `make test`: 3000 inputs per target from a fresh copy of the
#                seeds with a fixed seed, then the planted-crash check
#   --planted    only the planted-crash check: passes when the fuzzer catches the planted overflow
#   FUZZ_NICE=N  niceness of the fuzzer processes (default 10)
# Each target's corpus grows in BUILD/corpus/NAME (the seeds in tests/fuzz/corpus/NAME are read,
# never written); crash inputs go to BUILD/crashes/NAME. Exit status 1 when any target crashed,
# 77 (ctest's skip) when clang is not installed, 2 when the build failed.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FUZZ_BUILD:-$root/build/fuzz}"
runs=100000
max_time=3600
targets=""
short=0
planted_only=0
nice_level="${FUZZ_NICE:-10}"  # the long runs of a dedicated core may use FUZZ_NICE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --time) max_time="$2"; shift 2 ;;
    --targets) targets="${2//,/ }"; shift 2 ;;
    --short) short=1; runs=3000; max_time=20; shift ;;
    --planted) planted_only=1; shift ;;
    *) echo "fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done

configure_and_build() {
  if ! command -v clang++ >/dev/null; then
    echo "fuzz.sh: clang++ is not installed (scripts/deps.sh installs it); skipped" >&2
    exit 77
  fi
  # Only the base Highway target is compiled: the fuzzed code is parsing, not SIMD, and this
  # keeps the sanitized build of the stereo library short.
  local flags="-g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
  flags="$flags -fsanitize=fuzzer-no-link -DHWY_COMPILE_ONLY_STATIC=1"
  if [ ! -f "$build/build.ninja" ]; then
    CC=clang CXX=clang++ nice -n 10 cmake -S "$root" -B "$build" -G Ninja \
      -DCMAKE_BUILD_TYPE=Release -DGLASSES_FUZZ=ON -DGLASSES_RTL=OFF -DGLASSES_WERROR=OFF \
      "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" >"$build.configure.log" 2>&1 ||
      { cat "$build.configure.log" >&2; exit 2; }
  fi
  # Only what runs is built: one target's run does not wait for the others' libraries.
  local build_targets=(fuzz_targets)
  if [ -n "$targets" ] && [ $short -eq 0 ] && [ $planted_only -eq 0 ]; then
    build_targets=()
    for name in $targets; do build_targets+=("fuzz_$name"); done
  fi
  nice -n 10 cmake --build "$build" -j 2 --target "${build_targets[@]}" >"$build/fuzz-build.log" 2>&1 ||
    { tail -n 40 "$build/fuzz-build.log" >&2; exit 2; }
}

# One target: prints its summary line; returns 1 when it crashed.
run_target() {
  local name="$1" n="$2" t="$3" seed_args=()
  local work="$build/corpus/$name" crashes="$build/crashes/$name" log="$build/logs/$name.log"
  if [ $short -eq 1 ]; then
    rm -rf "$work"
    seed_args=(-seed=1)
  fi
  mkdir -p "$work" "$crashes" "$build/logs"
  local before
  before=$(find "$crashes" -type f | wc -l)
  local status=0
  # The first folder is where new inputs go; seeds and regressions are only read.
  # quarantine_size_mb=16 (ASan's default is 256): the loaders allocate at most about 0.2 MB per
  # input, so a freed block stays poisoned for dozens of inputs (every use after free inside one
  # input is still caught), and the parsers of files run 2-3 times faster without the page faults
  # of cycling 256 MB. The loaders that read a path get their temporary file in /dev/shm.
  local tmp="${TMPDIR:-/tmp}"
  if [ -d /dev/shm ] && [ -w /dev/shm ]; then tmp=/dev/shm; fi
  TMPDIR="$tmp" ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:quarantine_size_mb=16 \
    UBSAN_OPTIONS=print_stacktrace=1 \
    nice -n "$nice_level" "$build/bin/fuzz_$name" "${seed_args[@]}" -runs="$n" -max_total_time="$t" \
    -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="$crashes/" "$work" "$root/tests/fuzz/corpus/$name" \
    $( [ -d "$root/tests/fuzz/regressions/$name" ] && echo "$root/tests/fuzz/regressions/$name") \
    >"$log" 2>&1 || status=$?
  local after execs speed secs cov ft corp
  after=$(find "$crashes" -type f | wc -l)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  local crashed=$((after - before))
  if [ $status -ne 0 ] && [ $crashed -eq 0 ]; then crashed=1; fi
  printf '%-18s %12s %10s %8s %7s %7s %7s %8s\n' "$name" "${execs:--}" "${speed:--}" \
    "${secs:--}" "${cov:--}" "${ft:--}" "${corp:--}" "$crashed"
  if [ $crashed -ne 0 ]; then
    echo "fuzz.sh: $name crashed (exit $status); log $log, inputs in $crashes:" >&2
    grep -m 3 -E 'ERROR: |runtime error|SUMMARY' "$log" >&2 || true
    return 1
  fi
  return 0
}

# The planted overflow must be found, reported as a crash and its input written.
planted_check() {
  local crashes="$build/crashes/planted_crash" log="$build/logs/planted_crash.log" status=0
  rm -rf "$crashes" "$build/corpus/planted_crash"
  mkdir -p "$crashes" "$build/corpus/planted_crash" "$build/logs"
  nice -n 10 "$build/bin/fuzz_planted_crash" -seed=1 -runs=5000000 -max_total_time=60 \
    -artifact_prefix="$crashes/" "$build/corpus/planted_crash" >"$log" 2>&1 || status=$?
  if [ $status -ne 0 ] && grep -q 'heap-buffer-overflow' "$log" &&
    [ -n "$(find "$crashes" -name 'crash-*' -type f)" ]; then
    local inputs
    inputs=$(grep -o '^#[0-9]*' "$log" | tail -n 1 | tr -d '#')
    echo "planted crash: caught after ${inputs:-?} inputs (exit $status, heap-buffer-overflow, input written)"
    return 0
  fi
  echo "fuzz.sh: the planted crash was NOT caught (exit $status); see $log" >&2
  return 1
}

configure_and_build
if [ $planted_only -eq 1 ]; then
  planted_check
  exit $?
fi
if [ -z "$targets" ]; then
  targets=$(cd "$build/bin" && ls fuzz_* | sed 's/^fuzz_//' | grep -v '^planted_crash$' | tr '\n' ' ')
fi
printf '%-18s %12s %10s %8s %7s %7s %7s %8s\n' target executions exec/s seconds cov ft corpus crashes
failed=0
for name in $targets; do
  run_target "$name" "$runs" "$max_time" || failed=1
done
if [ $short -eq 1 ]; then
  planted_check || failed=1
fi
exit $failed
