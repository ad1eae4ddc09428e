# SPDX-License-Identifier: Apache-2.0
# bench_host: the host's cost per frame (everything after the stereo engine: roll, ground, obstacle
# map, feedback) and its stages, on one core at 320x240 and 752x480, with allocations counted.
if(TARGET glasses_sim_scene AND TARGET glasses_app_core)
  add_executable(bench_host ${CMAKE_CURRENT_LIST_DIR}/host_bench.cpp)
  target_compile_definitions(bench_host PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_host PRIVATE glasses_app_core glasses_sim_scene glasses_stereo
    glasses_feedback glasses_ground benchmark::benchmark glasses_warnings)
endif()
