# SPDX-License-Identifier: Apache-2.0
# Simulator: ms per rendered 320x240 frame (both images and all truth) on one core.
if(TARGET glasses_sim_scene)
  add_executable(bench_sim_render ${CMAKE_CURRENT_LIST_DIR}/sim_render_bench.cpp)
  target_compile_definitions(bench_sim_render PRIVATE
    GLASSES_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
  target_link_libraries(bench_sim_render PRIVATE glasses_sim_scene benchmark::benchmark
    glasses_warnings)
endif()
