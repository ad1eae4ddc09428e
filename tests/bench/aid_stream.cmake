# SPDX-License-Identifier: Apache-2.0
# bench_aid_stream: the whole aid (fast engine -> ground -> feedback) on a stream of simulator frames
# at 320x240 and 752x480: one thread, two threads on each frame (compute(): latency) and two
# frames in flight (FastEngine::submit/collect: throughput), each with its one-frame latency.
if(TARGET glasses_sim_scene AND TARGET glasses_app_core)
  add_executable(bench_aid_stream ${CMAKE_CURRENT_LIST_DIR}/aid_stream_bench.cpp)
  target_compile_definitions(bench_aid_stream PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_aid_stream PRIVATE glasses_app_core glasses_sim_scene glasses_stereo
    benchmark::benchmark fmt::fmt glasses_warnings)
endif()
