# SPDX-License-Identifier: Apache-2.0
# The simulator: the scene renderer against closed forms and its scenario files (test_sim_scene),
# and `glasses sim render` run as a user would (test_sim_render_cli).
if(TARGET glasses_sim_scene)
  add_executable(test_sim_scene scene_test.cpp)
  target_compile_definitions(test_sim_scene PRIVATE
    GLASSES_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios"
    GLASSES_CALIB_DEFAULT_DIR="${GLASSES_CALIB_DEFAULT_DIR}")
  target_link_libraries(test_sim_scene PRIVATE glasses_sim_scene glasses_ground GTest::gtest_main
    fmt::fmt glasses_warnings)
  gtest_discover_tests(test_sim_scene)
  # The rig at the glasses' two sensor sizes (sim::set_rig_size, rig.size) against the shipped
  # calibrations.
  add_executable(test_sim_rig_size rig_size_test.cpp)
  target_compile_definitions(test_sim_rig_size PRIVATE
    GLASSES_CALIB_DEFAULT_DIR="${GLASSES_CALIB_DEFAULT_DIR}")
  target_link_libraries(test_sim_rig_size PRIVATE glasses_sim_scene glasses_calib GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(test_sim_rig_size)

  if(TARGET glasses)
    add_executable(test_sim_render_cli render_cli_test.cpp)
    target_compile_definitions(test_sim_render_cli PRIVATE GLASSES_BIN="$<TARGET_FILE:glasses>")
    target_link_libraries(test_sim_render_cli PRIVATE glasses_sim_scene glasses_calib
      opencv_imgcodecs nlohmann_json::nlohmann_json GTest::gtest_main fmt::fmt glasses_warnings)
    add_dependencies(test_sim_render_cli glasses)
    gtest_discover_tests(test_sim_render_cli)
  endif()
endif()

# `glasses sim evaluate` / `glasses run --source sim:` end to end (evaluate_test), and the
# evaluation's bookkeeping on hand-made frames (evaluate_metrics_test).
if(TARGET glasses_sim_eval)
  add_executable(evaluate_metrics_test evaluate_metrics_test.cpp)
  target_link_libraries(evaluate_metrics_test PRIVATE glasses_sim_eval GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(evaluate_metrics_test)
  add_executable(evaluate_distance_test evaluate_distance_test.cpp)
  target_link_libraries(evaluate_distance_test PRIVATE glasses_sim_eval GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(evaluate_distance_test)
  if(TARGET glasses)
    add_executable(evaluate_test evaluate_test.cpp)
    target_compile_definitions(evaluate_test PRIVATE GLASSES_BIN="$<TARGET_FILE:glasses>"
      GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(evaluate_test PRIVATE GTest::gtest_main fmt::fmt
      nlohmann_json::nlohmann_json glasses_warnings)
    add_dependencies(evaluate_test glasses)
    gtest_discover_tests(evaluate_test PROPERTIES TIMEOUT 300)
    # The `make test` subset of `make eval-sweep`: --sweep quick on 50 frames of each base walk.
    add_executable(evaluate_sweep_test evaluate_sweep_test.cpp)
    target_compile_definitions(evaluate_sweep_test PRIVATE GLASSES_BIN="$<TARGET_FILE:glasses>"
      GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(evaluate_sweep_test PRIVATE GTest::gtest_main fmt::fmt
      nlohmann_json::nlohmann_json glasses_warnings)
    add_dependencies(evaluate_sweep_test glasses)
    gtest_discover_tests(evaluate_sweep_test PROPERTIES TIMEOUT 120)
    # `glasses sim evaluate --size 752x480`: a 3 s walk at the sensor's native size.
    add_executable(evaluate_native_test evaluate_native_test.cpp)
    target_compile_definitions(evaluate_native_test PRIVATE GLASSES_BIN="$<TARGET_FILE:glasses>")
    target_link_libraries(evaluate_native_test PRIVATE GTest::gtest_main fmt::fmt
      nlohmann_json::nlohmann_json glasses_warnings)
    add_dependencies(evaluate_native_test glasses)
    gtest_discover_tests(evaluate_native_test PROPERTIES TIMEOUT 120)
  endif()
endif()
