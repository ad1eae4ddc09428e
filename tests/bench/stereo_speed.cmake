# SPDX-License-Identifier: Apache-2.0
# bench_stereo_speed: the fast engine (1 and 2 threads) against OpenCV StereoSGBM MODE_SGBM_3WAY on
# one thread, on the Middlebury teddy pair resized to 320x240 and 640x480. Prints the ratios.
if(TARGET opencv_calib3d AND TARGET opencv_imgcodecs)
  add_executable(bench_stereo_speed ${CMAKE_CURRENT_LIST_DIR}/stereo_speed_bench.cpp)
  target_compile_definitions(bench_stereo_speed PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_stereo_speed PRIVATE glasses_stereo opencv_core opencv_imgproc
    opencv_imgcodecs opencv_calib3d benchmark::benchmark fmt::fmt PRIVATE glasses_warnings)
endif()
