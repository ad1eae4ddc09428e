# SPDX-License-Identifier: Apache-2.0
# bench_accuracy: every engine on every shared real scene (make bench-accuracy).
if(GLASSES_DEV)
  add_executable(bench_accuracy ${CMAKE_CURRENT_LIST_DIR}/bench_accuracy.cpp)
  target_link_libraries(bench_accuracy PRIVATE glasses_eval glasses_model glasses_sgbm glasses_app_core
    glasses_stereo nlohmann_json::nlohmann_json fmt::fmt glasses_warnings)
endif()
