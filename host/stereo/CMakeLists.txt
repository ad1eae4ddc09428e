# SPDX-License-Identifier: Apache-2.0
# Device library: pipeline parameters, output format, rectification table, Engine registry and the
# fast (Highway) engine. OpenCV core/imgproc only.
add_library(glasses_stereo
  src/config.cpp
  src/engine.cpp
  src/rect_table.cpp
  src/fast_engine.cpp
  src/fast_kernels.cpp)
target_include_directories(glasses_stereo PUBLIC include PRIVATE src)
target_link_libraries(glasses_stereo PUBLIC opencv_core fmt::fmt PRIVATE hwy::hwy Threads::Threads
  glasses_warnings)
