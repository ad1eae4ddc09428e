# SPDX-License-Identifier: Apache-2.0
# Calibration tests. test_calib needs only the device library; test_calib_dev compares with
# OpenCV's calib3d (cv::initUndistortRectifyMap, cv::stereoRectify) and runs the calib tools.
set(calib_test_defs GLASSES_CALIB_DEFAULT_DIR="${PROJECT_SOURCE_DIR}/host/calib/default")

add_executable(test_calib calibration_file_test.cpp rect_build_test.cpp)
target_compile_definitions(test_calib PRIVATE ${calib_test_defs})
target_link_libraries(test_calib PRIVATE glasses_calib GTest::gtest_main glasses_warnings)
gtest_discover_tests(test_calib)

if(GLASSES_DEV)
  set(cmd_calib ${PROJECT_SOURCE_DIR}/host/app/src/cmd_calib.cpp)
  add_executable(test_calib_dev opencv_match_test.cpp defaults_test.cpp cmd_calib_test.cpp
    ${cmd_calib})
  target_compile_definitions(test_calib_dev PRIVATE ${calib_test_defs})
  target_link_libraries(test_calib_dev PRIVATE glasses_calib_dev opencv_calib3d opencv_imgproc
    CLI11::CLI11 GTest::gtest_main glasses_warnings)
  gtest_discover_tests(test_calib_dev)

  # Scratch driver of cmd_calib.cpp until it is part of `glasses` (and afterwards a quick way to
  # build only the calib tools): glasses_calib_tool calib check|rectify|make-default ...
  add_executable(glasses_calib_tool calib_tool_main.cpp ${cmd_calib})
  target_link_libraries(glasses_calib_tool PRIVATE glasses_calib_dev CLI11::CLI11 glasses_warnings)
endif()

# cmd_calib.cpp must also compile without the development part (device build of `glasses`).
add_library(calib_cmd_device_compile OBJECT ${PROJECT_SOURCE_DIR}/host/app/src/cmd_calib.cpp)
target_link_libraries(calib_cmd_device_compile PRIVATE glasses_calib CLI11::CLI11 glasses_warnings)
