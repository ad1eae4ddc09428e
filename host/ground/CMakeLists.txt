# SPDX-License-Identifier: Apache-2.0
# Device library: v-disparity ground detection, robust estimation, roll compensation and the obstacle
# map (docs/ground.md). Eigen + OpenCV core/imgproc only.
add_library(glasses_ground
  src/confidence.cpp
  src/detector.cpp
  src/geometry.cpp
  src/ground_kernels.cpp
  src/obstacle.cpp
  src/roll.cpp
  src/vdisparity.cpp)
# Only the header-only parts of glasses_stereo are used (error.hpp, disparity.hpp,
# simd_dispatch.hpp): take its include directories without linking its compiled code.
# src: ground_kernels.cpp includes itself once per Highway target (HWY_TARGET_INCLUDE), as
# host/stereo's fast_kernels.cpp does; the kernels dispatch at run time (docs/ground.md, "Cost").
target_include_directories(glasses_ground PUBLIC include
  $<TARGET_PROPERTY:glasses_stereo,INTERFACE_INCLUDE_DIRECTORIES> PRIVATE src)
target_link_libraries(glasses_ground PUBLIC opencv_core Eigen3::Eigen PRIVATE hwy::hwy
  glasses_warnings)

# Synthetic frames for tests, benchmarks and the simulator (not needed on the device).
add_library(glasses_ground_synthetic src/synthetic.cpp)
target_link_libraries(glasses_ground_synthetic PUBLIC glasses_ground PRIVATE glasses_warnings)
