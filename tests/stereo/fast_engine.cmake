# SPDX-License-Identifier: Apache-2.0
# The fast engine (host/stereo, Highway) against the bit-exact model: zero differing words for every
# SIMD target this CPU runs plus EMU128, over a parameter sweep, 1-3 threads, rectification tables
# and crops of the real scenes; buffer reuse without allocation; bad input.
if(TARGET glasses_model)
  add_executable(test_fast_engine ${CMAKE_CURRENT_LIST_DIR}/fast_engine_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/fast_alloc_counter.cpp)
  target_compile_definitions(test_fast_engine PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_fast_engine PRIVATE glasses_model glasses_stereo opencv_core
    opencv_imgproc hwy::hwy GTest::gtest_main PRIVATE glasses_warnings)
  if(TARGET opencv_imgcodecs)
    target_link_libraries(test_fast_engine PRIVATE opencv_imgcodecs)
    target_compile_definitions(test_fast_engine PRIVATE GLASSES_HAVE_IMGCODECS=1)
  endif()
  gtest_discover_tests(test_fast_engine)
endif()
