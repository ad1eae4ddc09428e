# SPDX-License-Identifier: Apache-2.0
# Ground stage: per-stage cost on 320x240 synthetic frames (Google Benchmark) and the RANSAC ablation.
add_executable(bench_ground ${CMAKE_CURRENT_LIST_DIR}/ground_bench.cpp)
target_link_libraries(bench_ground PRIVATE glasses_ground_synthetic benchmark::benchmark
  glasses_warnings)

add_executable(bench_ground_ablation ${CMAKE_CURRENT_LIST_DIR}/ground_ablation.cpp)
target_include_directories(bench_ground_ablation PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../ground)
target_link_libraries(bench_ground_ablation PRIVATE glasses_ground_synthetic glasses_warnings)
if(TARGET glasses_ground_realdata)
  target_link_libraries(bench_ground_ablation PRIVATE glasses_ground_realdata)
  target_compile_definitions(bench_ground_ablation PRIVATE GLASSES_GROUND_REAL_DATA=1)
endif()
