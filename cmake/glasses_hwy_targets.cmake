# SPDX-License-Identifier: Apache-2.0
# Prints the Highway targets the fast engine's kernels are compiled for (HWY_TARGETS under the
# same definitions as host/stereo/src/fast_kernels.cpp) with this build's compiler and flags, so
# that a cross build says whether it has NEON. Nothing is run: the set is read back from an object
# file, which works the same for the build machine and a cross target.
set(_glasses_hwy_probe_dir ${CMAKE_BINARY_DIR}/CMakeFiles/glasses_hwy_targets)
set(_glasses_hwy_disabled "HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV")

# `make demo` only (scripts/demo.sh): the kernels for the best x86 target of the machine that builds
# and SCALAR instead of all six, which cuts that file (the longest compilation of the demo's build)
# from 59 s to 23 s of CPU. On the building machine the program runs the same kernels as a full
# build; elsewhere it may fall back to SCALAR. Off by default and in every other build; ignored
# when cross compiling and on Arm (NEON and SCALAR are all there is).
option(GLASSES_HWY_NATIVE_ONLY "Fast engine kernels for this machine's best Highway target and SCALAR only (make demo)" OFF)
if(GLASSES_HWY_NATIVE_ONLY AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|i.86)$")
  file(WRITE ${_glasses_hwy_probe_dir}/best.cpp "
#define HWY_COMPILE_ALL_ATTAINABLE
#define HWY_WANT_AVX3_DL
#define HWY_DISABLED_TARGETS (${_glasses_hwy_disabled})
#include <hwy/highway.h>
#include <hwy/targets.h>
#include <cstdint>
#include <cstdio>
int main() {
  const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  std::printf(\"GLASSES_HWY_BEST[%s]\\n\", hwy::TargetName(usable & -usable));
}
")
  try_run(_glasses_hwy_best_run _glasses_hwy_best_built ${_glasses_hwy_probe_dir}/best
    ${_glasses_hwy_probe_dir}/best.cpp
    LINK_LIBRARIES hwy::hwy
    CXX_STANDARD 20
    COMPILE_OUTPUT_VARIABLE _glasses_hwy_best_log
    RUN_OUTPUT_VARIABLE _glasses_hwy_best_out)
  string(REGEX MATCH "GLASSES_HWY_BEST\\[([A-Z0-9_]+)\\]" _glasses_hwy_best_line "${_glasses_hwy_best_out}")
  set(_glasses_hwy_best "${CMAKE_MATCH_1}")
  if(_glasses_hwy_best_built AND _glasses_hwy_best_run EQUAL 0 AND _glasses_hwy_best)
    foreach(_glasses_hwy_x86 AVX3_DL AVX3 AVX2 SSE4 SSSE3)
      if(NOT _glasses_hwy_x86 STREQUAL _glasses_hwy_best)
        string(APPEND _glasses_hwy_disabled " | HWY_${_glasses_hwy_x86}")
      endif()
    endforeach()
    # Every file of the build (only fast_kernels.cpp dispatches; tests are off in make demo).
    add_compile_definitions("HWY_DISABLED_TARGETS=(${_glasses_hwy_disabled})")
    message(STATUS "GLASSES_HWY_NATIVE_ONLY: fast engine kernels for ${_glasses_hwy_best} (this machine's best) and SCALAR only")
  else()
    message(WARNING "GLASSES_HWY_NATIVE_ONLY: could not determine this machine's best Highway target;"
      " compiling every attainable one:\n${_glasses_hwy_best_log}${_glasses_hwy_best_out}")
  endif()
endif()

set(_glasses_hwy_bits "")
foreach(_bit RANGE 63 0 -1)
  string(APPEND _glasses_hwy_bits "BIT(${_bit}), ")
endforeach()
file(WRITE ${_glasses_hwy_probe_dir}/probe.cpp "
#define HWY_COMPILE_ALL_ATTAINABLE
#define HWY_WANT_AVX3_DL
#define HWY_DISABLED_TARGETS (${_glasses_hwy_disabled})
#include <hwy/highway.h>
#define BIT(n) static_cast<char>('0' + ((static_cast<unsigned long long>(HWY_TARGETS) >> (n)) & 1u))
extern const char glasses_hwy_targets[];
const char glasses_hwy_targets[] = {'H','W','Y','_','T','A','R','G','E','T','S','[',
  ${_glasses_hwy_bits} ']', '\\0'};
")
set(_glasses_hwy_saved_type ${CMAKE_TRY_COMPILE_TARGET_TYPE})
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
get_target_property(_glasses_hwy_includes hwy::hwy INTERFACE_INCLUDE_DIRECTORIES)
try_compile(_glasses_hwy_probe_ok ${_glasses_hwy_probe_dir}/build
  SOURCES ${_glasses_hwy_probe_dir}/probe.cpp
  CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${_glasses_hwy_includes}"
  CXX_STANDARD 20
  COPY_FILE ${_glasses_hwy_probe_dir}/probe.a
  OUTPUT_VARIABLE _glasses_hwy_probe_log
  NO_CACHE)
set(CMAKE_TRY_COMPILE_TARGET_TYPE ${_glasses_hwy_saved_type})
set(GLASSES_HWY_TARGETS "")
if(_glasses_hwy_probe_ok)
  file(STRINGS ${_glasses_hwy_probe_dir}/probe.a _glasses_hwy_line REGEX "HWY_TARGETS\\[[01]+\\]")
  string(REGEX MATCH "[01]+" _glasses_hwy_mask "${_glasses_hwy_line}")
  # Bit numbers of Highway 1.0's targets (hwy/detect_targets.h).
  set(_glasses_hwy_names 7 AVX3_DL 8 AVX3 9 AVX2 11 SSE4 12 SSSE3 24 SVE2_128 25 SVE_256 26 SVE2
    27 SVE 28 NEON 37 RVV 49 PPC8 58 WASM_EMU256 59 WASM 61 EMU128 62 SCALAR)
  string(LENGTH "${_glasses_hwy_mask}" _glasses_hwy_len)
  if(_glasses_hwy_len EQUAL 64)
    foreach(_bit RANGE 0 63)
      math(EXPR _glasses_hwy_pos "63 - ${_bit}")
      string(SUBSTRING "${_glasses_hwy_mask}" ${_glasses_hwy_pos} 1 _glasses_hwy_set)
      if(_glasses_hwy_set STREQUAL "1")
        list(FIND _glasses_hwy_names ${_bit} _glasses_hwy_at)
        if(_glasses_hwy_at GREATER_EQUAL 0)
          math(EXPR _glasses_hwy_at "${_glasses_hwy_at} + 1")
          list(GET _glasses_hwy_names ${_glasses_hwy_at} _glasses_hwy_name)
        else()
          set(_glasses_hwy_name "bit${_bit}")
        endif()
        list(APPEND GLASSES_HWY_TARGETS ${_glasses_hwy_name})
      endif()
    endforeach()
  endif()
endif()
if(GLASSES_HWY_TARGETS)
  list(JOIN GLASSES_HWY_TARGETS " " _glasses_hwy_text)
  message(STATUS "Highway targets of the fast engine (${CMAKE_SYSTEM_PROCESSOR}): ${_glasses_hwy_text}")
else()
  message(WARNING "Could not determine the Highway targets of the fast engine:\n${_glasses_hwy_probe_log}")
endif()
