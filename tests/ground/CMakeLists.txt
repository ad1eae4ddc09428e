# SPDX-License-Identifier: Apache-2.0
add_executable(test_ground test_confidence.cpp test_detector.cpp test_far_region.cpp test_kernels.cpp
  test_parts.cpp test_robust.cpp test_size_filter.cpp)
# test_kernels.cpp calls the internal SIMD kernels (host/ground/src/ground_kernels.hpp) directly
# and switches Highway's targets (hwy::SetSupportedTargetsForTest).
target_include_directories(test_ground PRIVATE ${PROJECT_SOURCE_DIR}/host/ground/src)
target_link_libraries(test_ground PRIVATE glasses_ground_synthetic hwy::hwy GTest::gtest_main
  glasses_warnings)
gtest_discover_tests(test_ground)

# Separate executable: it interposes malloc & co. to count allocations per frame.
add_executable(test_ground_alloc test_alloc.cpp)
target_link_libraries(test_ground_alloc PRIVATE glasses_ground_synthetic GTest::gtest_main
  glasses_warnings)
gtest_discover_tests(test_ground_alloc)

# Real scenes need PNG decoding (OpenCV imgcodecs: development build only, the device build and its
# cross builds have core and imgproc alone); the tests skip when the data is absent.
# With the bit-exact stereo model (development build) they also run on the engine's disparity.
if(GLASSES_DEV AND TARGET opencv_imgcodecs)
  add_library(glasses_ground_realdata STATIC real_data.cpp)
  target_include_directories(glasses_ground_realdata PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(glasses_ground_realdata PRIVATE
    GLASSES_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
  target_link_libraries(glasses_ground_realdata PUBLIC glasses_ground opencv_imgcodecs
    opencv_imgproc PRIVATE glasses_warnings)
  if(TARGET glasses_model)
    target_link_libraries(glasses_ground_realdata PRIVATE glasses_model)
    target_compile_definitions(glasses_ground_realdata PRIVATE GLASSES_GROUND_MODEL=1)
  endif()
  add_executable(test_ground_real test_real_scenes.cpp)
  target_link_libraries(test_ground_real PRIVATE glasses_ground_realdata GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(test_ground_real)
endif()

# rig_visibility: the ground range, hanging clearances and visible heights of the rig from the
# geometry (docs/rig-geometry.md); a tool, not a test (the functions are tested in test_ground).
if(TARGET glasses_calib AND TARGET CLI11::CLI11)
  add_executable(rig_visibility rig_visibility.cpp)
  target_compile_definitions(rig_visibility PRIVATE
    GLASSES_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
  target_link_libraries(rig_visibility PRIVATE glasses_ground glasses_calib CLI11::CLI11
    glasses_warnings)
endif()
