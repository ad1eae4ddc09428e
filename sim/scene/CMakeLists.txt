# SPDX-License-Identifier: Apache-2.0
# The simulator's scene renderer: scenario files ray-cast into rectified stereo pairs of the virtual
# glasses rig with exact per-frame truth (docs/simulator.md). No image file I/O (the app writes PNGs).
add_library(glasses_sim_scene src/scenario.cpp src/renderer.cpp src/texture.cpp)
target_include_directories(glasses_sim_scene PUBLIC include)
target_link_libraries(glasses_sim_scene
  PUBLIC glasses_calib glasses_ground glasses_feedback opencv_core
  PRIVATE opencv_imgproc yaml-cpp fmt::fmt glasses_warnings)
