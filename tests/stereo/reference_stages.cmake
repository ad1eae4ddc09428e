# SPDX-License-Identifier: Apache-2.0
# The reference's stages on hand-computed and constructed cases (no model needed).
if(TARGET glasses_reference)
  add_executable(test_reference_stages ${CMAKE_CURRENT_LIST_DIR}/reference_stages_test.cpp)
  target_compile_definitions(test_reference_stages PRIVATE
    GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_reference_stages PRIVATE glasses_reference glasses_stereo
    opencv_core opencv_imgproc GTest::gtest_main PRIVATE glasses_warnings)
  gtest_discover_tests(test_reference_stages PROPERTIES LABELS reference)
endif()
