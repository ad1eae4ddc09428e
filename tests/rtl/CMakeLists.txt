# SPDX-License-Identifier: Apache-2.0
# RTL regression (ctest) and the Verilator speed benchmark.
if(TARGET glasses_rtl)
  add_executable(test_rtl test_rtl.cpp)
  target_compile_definitions(test_rtl PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GLASSES_BIN="$<TARGET_FILE:glasses>")
  target_link_libraries(test_rtl PRIVATE glasses_rtl glasses_calib opencv_imgcodecs opencv_imgproc
    GTest::gtest_main fmt::fmt glasses_warnings)
  add_dependencies(test_rtl glasses)
  gtest_discover_tests(test_rtl DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # The SVA properties of rtl/sva/ fail when the design is broken on purpose (d32_5x5 and a short
  # frame of each regression build: about a second).
  add_executable(test_rtl_sva test_rtl_sva.cpp)
  target_link_libraries(test_rtl_sva PRIVATE glasses_rtl glasses_link GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(test_rtl_sva DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # stereo_top's register block: reset values, the LATENCY register, the register map, the P2
  # clamp (one small frame per regression build against the model: a few seconds).
  add_executable(test_rtl_registers test_rtl_registers.cpp)
  target_compile_definitions(test_rtl_registers PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_rtl_registers PRIVATE glasses_rtl glasses_link GTest::gtest_main
    glasses_warnings)
  gtest_discover_tests(test_rtl_registers DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

  add_executable(bench_rtl_speed bench_rtl_speed.cpp)
  target_link_libraries(bench_rtl_speed PRIVATE glasses_rtl benchmark::benchmark glasses_warnings)
endif()
