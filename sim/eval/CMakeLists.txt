# SPDX-License-Identifier: Apache-2.0
# Evaluation: the shared real stereo scenes and their metrics (later: end-to-end scoring of the aid).
add_library(glasses_eval src/stereo_scenes.cpp)
target_include_directories(glasses_eval PUBLIC include)
target_link_libraries(glasses_eval PUBLIC glasses_stereo opencv_core PRIVATE opencv_imgcodecs glasses_warnings)
