# SPDX-License-Identifier: Apache-2.0
# Calibration: reading/writing the stereo calibration and building the compressed rectification
# table. The device library uses OpenCV core only; glasses_calib_dev (development build) adds
# calib3d for cv::stereoRectify, OpenCV's full maps and the table error measurement.
add_library(glasses_calib
  src/calibration.cpp
  src/rect_build.cpp)
target_include_directories(glasses_calib PUBLIC include)
target_link_libraries(glasses_calib PUBLIC glasses_stereo opencv_core fmt::fmt PRIVATE glasses_warnings)

# Directory of the shipped default calibrations, for tests and tools.
set(GLASSES_CALIB_DEFAULT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/default CACHE INTERNAL "")

if(GLASSES_DEV)
  add_library(glasses_calib_dev
    src/dev/rectify.cpp
    src/dev/measure.cpp
    src/dev/defaults.cpp)
  target_link_libraries(glasses_calib_dev
    PUBLIC glasses_calib opencv_core
    PRIVATE opencv_calib3d opencv_imgproc opencv_imgcodecs glasses_warnings)
  # Code that links the dev part may offer its features (e.g. `glasses calib rectify`).
  target_compile_definitions(glasses_calib_dev INTERFACE GLASSES_CALIB_DEV=1)
endif()
