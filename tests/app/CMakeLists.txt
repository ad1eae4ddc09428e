# SPDX-License-Identifier: Apache-2.0
# The `glasses` command line, run as a user would: outputs, bad inputs, exit codes.
if(GLASSES_DEV AND TARGET glasses)
  foreach(name cli_test run_test)
    add_executable(${name} ${name}.cpp)
    target_compile_definitions(${name} PRIVATE GLASSES_BIN="$<TARGET_FILE:glasses>"
      GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(${name} PRIVATE opencv_imgcodecs opencv_core GTest::gtest_main fmt::fmt
      glasses_warnings)
    add_dependencies(${name} glasses)
    gtest_discover_tests(${name})
  endforeach()
  target_link_libraries(run_test PRIVATE glasses_calib glasses_ground_synthetic nlohmann_json::nlohmann_json)
endif()

add_executable(frame_queue_test frame_queue_test.cpp)
target_link_libraries(frame_queue_test PRIVATE glasses_app_core GTest::gtest_main Threads::Threads
  glasses_warnings)
gtest_discover_tests(frame_queue_test)
