# SPDX-License-Identifier: Apache-2.0
# Verilated builds of rtl/stereo_top.sv, the cycle-accurate harness and the "rtl" engine.
# Regression builds keep assertions and FST tracing (d32_5x5 also line coverage) and are compiled
# without optimisation: the generated C++ is large (D128: 44 MB) and the regression runs only a few
# million clocks, so -O0 builds in a third of the time of -O1 and still runs the whole regression in
# well under a minute. The speed build is -O3 --x-assign fast --x-initial fast --noassert with
# OPT_FAST=-O2 (its once-only construction code OPT_SLOW=-O0). One thread each.
find_package(verilator HINTS $ENV{VERILATOR_ROOT})
if(NOT verilator_FOUND)
  message(FATAL_ERROR "verilator not found: run scripts/deps.sh, or configure with -DGLASSES_RTL=OFF")
endif()

set(GLASSES_RTL_DIR ${PROJECT_SOURCE_DIR}/rtl)
set(GLASSES_RTL_SOURCES
  ${GLASSES_RTL_DIR}/stereo.vlt
  ${GLASSES_RTL_DIR}/stereo_pkg.sv
  ${GLASSES_RTL_DIR}/stereo_min_tree.sv
  ${GLASSES_RTL_DIR}/stereo_delay.sv
  ${GLASSES_RTL_DIR}/stereo_rectify.sv
  ${GLASSES_RTL_DIR}/stereo_sgm_step.sv
  ${GLASSES_RTL_DIR}/stereo_census.sv
  ${GLASSES_RTL_DIR}/stereo_costs.sv
  ${GLASSES_RTL_DIR}/stereo_aggregate.sv
  ${GLASSES_RTL_DIR}/stereo_select.sv
  ${GLASSES_RTL_DIR}/stereo_subpixel.sv
  ${GLASSES_RTL_DIR}/stereo_median.sv
  ${GLASSES_RTL_DIR}/stereo_output.sv
  ${GLASSES_RTL_DIR}/stereo_top.sv)
set(GLASSES_RTL_HEADERS ${GLASSES_RTL_DIR}/stereo_local.svh)
# Concurrent SVA checkers, bound to their stages (rtl/README.md, "Assertions"): the regression
# builds only (the speed build, yosys and iverilog never see them). d32_5x5 also makes the signals
# of rtl/sva/stereo_plant.vlt writable for the fault-planting tests (tests/rtl/test_rtl_sva.cpp).
set(GLASSES_RTL_SVA_SOURCES
  ${GLASSES_RTL_DIR}/sva/stereo_sva.vlt
  ${GLASSES_RTL_DIR}/sva/stereo_top_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_output_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_pos_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_select_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_sva_bind.sv)
set(GLASSES_RTL_EXTRA_d32_5x5 ${GLASSES_RTL_SVA_SOURCES} ${GLASSES_RTL_DIR}/sva/stereo_plant.vlt)
set(GLASSES_RTL_EXTRA_d64_9x7 ${GLASSES_RTL_SVA_SOURCES})
set(GLASSES_RTL_EXTRA_d128_9x7 ${GLASSES_RTL_SVA_SOURCES})

# All models live in one library so that the Verilator runtime is compiled once.
add_library(glasses_rtl_models STATIC)
# Rectify ring and node memories: 48 raw rows (the 752x480 glasses calibration needs 41) and grids
# of 8 to 64 pixels.
set(GLASSES_RTL_SIZE -GMAX_W=1280 -GMAX_H=512 -GRROWS=48 -GMIN_GS=3)
set(GLASSES_RTL_CHECK --assert -Wno-fatal -O3 --x-assign unique --x-initial unique)

function(glasses_verilate name d cw ch)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/V${name})
  verilate(glasses_rtl_models ${ARGN}
    PREFIX Vstereo_${name} TOP_MODULE stereo_top DIRECTORY ${dir} THREADS 1
    INCLUDE_DIRS ${GLASSES_RTL_DIR}
    SOURCES ${GLASSES_RTL_SOURCES} ${GLASSES_RTL_EXTRA_${name}})
  set(GLASSES_RTL_INCLUDES ${GLASSES_RTL_INCLUDES} ${dir} PARENT_SCOPE)
endfunction()

glasses_verilate(d32_5x5 32 5 5 TRACE_FST OPT_FAST -O0 OPT_SLOW -O0
  VERILATOR_ARGS ${GLASSES_RTL_CHECK} --coverage-line ${GLASSES_RTL_SIZE} -GD=32 -GCWIN=5 -GCHIN=5)
glasses_verilate(d64_9x7 64 9 7 TRACE_FST OPT_FAST -O0 OPT_SLOW -O0
  VERILATOR_ARGS ${GLASSES_RTL_CHECK} ${GLASSES_RTL_SIZE} -GD=64 -GCWIN=9 -GCHIN=7)
glasses_verilate(d128_9x7 128 9 7 TRACE_FST OPT_FAST -O0 OPT_SLOW -O0
  VERILATOR_ARGS ${GLASSES_RTL_CHECK} ${GLASSES_RTL_SIZE} -GD=128 -GCWIN=9 -GCHIN=7)
glasses_verilate(d64_9x7_fast 64 9 7 OPT_FAST -O2 OPT_SLOW -O0
  VERILATOR_ARGS -O3 --x-assign fast --x-initial fast --noassert -Wno-fatal ${GLASSES_RTL_SIZE}
  -GD=64 -GCWIN=9 -GCHIN=7)
# The coverage runtime is needed once any model has coverage points.
set_property(TARGET glasses_rtl_models PROPERTY VERILATOR_COVERAGE ON)
set_property(TARGET glasses_rtl_models PROPERTY POSITION_INDEPENDENT_CODE ON)

# The harness (register writes, schedules, the session checker) needs no Verilated model: the board
# system test (sim/board) links it without the four stereo_top builds.
add_library(glasses_rtl_harness src/harness.cpp)
target_include_directories(glasses_rtl_harness PUBLIC include)
target_link_libraries(glasses_rtl_harness PUBLIC glasses_stereo glasses_model opencv_core
  PRIVATE glasses_calib glasses_link glasses_warnings)

add_library(glasses_rtl
  src/dut_models.cpp
  src/rtl_engine.cpp)
target_include_directories(glasses_rtl PUBLIC include)
# Verilator's runtime and the generated headers are third-party code for our warning flags.
target_include_directories(glasses_rtl SYSTEM PRIVATE ${GLASSES_RTL_INCLUDES}
  ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_link_libraries(glasses_rtl PUBLIC glasses_rtl_harness glasses_stereo glasses_model opencv_core
  PRIVATE glasses_calib glasses_rtl_models glasses_warnings)
