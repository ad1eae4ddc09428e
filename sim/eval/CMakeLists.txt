# SPDX-License-Identifier: Apache-2.0
# Evaluation: the shared real stereo scenes and their metrics, and the end-to-end scoring of the aid
# on simulated scenarios (glasses_sim_eval, needs the renderer glasses_sim_scene) with its sweep of
# walks over a fixed grid (glasses/eval/sweep.hpp: the grid, the table; it is part of the scoring).
add_library(glasses_eval src/stereo_scenes.cpp)
target_include_directories(glasses_eval PUBLIC include)
target_link_libraries(glasses_eval PUBLIC glasses_stereo opencv_core PRIVATE opencv_imgcodecs glasses_warnings)

if(TARGET glasses_sim_scene)
  add_library(glasses_sim_eval src/aid_eval.cpp src/sweep.cpp)
  target_include_directories(glasses_sim_eval PUBLIC include)
  target_link_libraries(glasses_sim_eval PUBLIC glasses_sim_scene glasses_ground glasses_feedback
    opencv_core PRIVATE fmt::fmt nlohmann_json::nlohmann_json glasses_warnings)
endif()
