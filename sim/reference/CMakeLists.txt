# SPDX-License-Identifier: Apache-2.0
# The plainly written whole-image reference of the stereo pipeline (docs/stereo-pipeline.md),
# written from the specification only; registered as engine "reference".
add_library(glasses_reference
  src/reference.cpp
  src/engine.cpp)
target_include_directories(glasses_reference PUBLIC include)
target_link_libraries(glasses_reference PUBLIC glasses_stereo opencv_core opencv_imgproc
  PRIVATE glasses_warnings)
