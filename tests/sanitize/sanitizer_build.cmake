# SPDX-License-Identifier: Apache-2.0
# Included by scripts/sanitize.sh's ASan + UBSan build (CMAKE_PROJECT_glasses_INCLUDE), nowhere else.
# Highway compiles host/stereo/src/fast_kernels.cpp once per target (six on x86: AVX3_DL AVX3 AVX2
# SSE4 SSSE3 SCALAR), and under ASan + UBSan at -O3 that one file took about 40 min on the loaded
# 2-core machine. This build is at -O1 (the level ASan's documentation recommends; sanitize.sh
# sets it) and compiles it for three targets only: AVX3_DL (the best on the development machine),
# AVX2 (the best of x86 machines without AVX-512, e.g. a CI runner) and SCALAR (the portable
# reference the tests compare with). The tests sweep every compiled target the CPU has, so those three run
# instrumented; AVX3, SSE4 and SSSE3 are checked by `make test` only (bit-exact, not instrumented).
set(GLASSES_SANITIZE_FAST_KERNELS_TARGETS
    "HWY_DISABLED_TARGETS=(HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128|HWY_RVV|HWY_AVX3|HWY_SSE4|HWY_SSSE3)")
function(glasses_sanitize_fast_kernels)
  set(_kernels ${CMAKE_SOURCE_DIR}/host/stereo/src/fast_kernels.cpp)
  if(NOT EXISTS ${_kernels})
    message(FATAL_ERROR "sanitizer_build.cmake: ${_kernels} is gone; update tests/sanitize/")
  endif()
  set_source_files_properties(${_kernels} DIRECTORY ${CMAKE_SOURCE_DIR}/host/stereo
    PROPERTIES COMPILE_DEFINITIONS "${GLASSES_SANITIZE_FAST_KERNELS_TARGETS}")
  message(STATUS "Sanitizer build: fast_kernels.cpp for AVX3_DL AVX2 SCALAR (x86) only")
  # gcc 12 at -O1 with -fsanitize=address warns -Wmaybe-uninitialized inside libstdc++'s std::regex
  # (std::function in _State, instantiated by this test): a false positive of the sanitizer
  # build only (gcc's manual: the warning depends on optimisation and instrumentation).
  if(TARGET test_bridge_firmware_sim)
    set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/bridge/test_bridge_firmware_sim.cpp
      DIRECTORY ${CMAKE_SOURCE_DIR}/tests/bridge PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
  endif()
endfunction()
# Deferred to the end of the top-level CMakeLists.txt, when host/stereo's targets exist.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL glasses_sanitize_fast_kernels)
endif()
