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
# builds only (the speed build, yosys and iverilog never see them). d32_5x5 and d32_5x5_f4 (the
# "plant" kinds) also make the signals of rtl/sva/stereo_plant.vlt writable for the fault-planting
# tests (tests/rtl/test_rtl_sva.cpp), at F = 1 and folded.
set(GLASSES_RTL_SVA_SOURCES
  ${GLASSES_RTL_DIR}/sva/stereo_sva.vlt
  ${GLASSES_RTL_DIR}/sva/stereo_top_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_output_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_pos_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_tok_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_select_sva.sv
  ${GLASSES_RTL_DIR}/sva/stereo_sva_bind.sv)
set(GLASSES_RTL_EXTRA_d32_5x5 ${GLASSES_RTL_SVA_SOURCES} ${GLASSES_RTL_DIR}/sva/stereo_plant.vlt)
set(GLASSES_RTL_EXTRA_d32_5x5_f4 ${GLASSES_RTL_EXTRA_d32_5x5})

# All models live in one library so that the Verilator runtime is compiled once.
add_library(glasses_rtl_models STATIC)
# Rectify ring and node memories: 48 raw rows (the 752x480 glasses calibration needs 41) and grids
# of 8 to 64 pixels.
set(GLASSES_RTL_SIZE -GMAX_W=1280 -GMAX_H=512 -GRROWS=48 -GMIN_GS=3)
set(GLASSES_RTL_CHECK --assert -Wno-fatal -O3 --x-assign unique --x-initial unique)

# Every build is also listed in the generated dut_builds.inc (name, D, window, F, kind), which
# sim/verilator/src/dut_models.cpp includes: builds() and make_dut() know exactly what is Verilated.
set(GLASSES_RTL_BUILD_LIST "")
set(GLASSES_RTL_BUILD_HEADERS "")
function(glasses_verilate name d cw ch f kind)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/V${name})
  set(extra ${GLASSES_RTL_EXTRA_${name}})
  if(NOT kind STREQUAL "fast" AND NOT extra)
    set(extra ${GLASSES_RTL_SVA_SOURCES})
  endif()
  verilate(glasses_rtl_models ${ARGN}
    PREFIX Vstereo_${name} TOP_MODULE stereo_top DIRECTORY ${dir} THREADS 1
    INCLUDE_DIRS ${GLASSES_RTL_DIR}
    SOURCES ${GLASSES_RTL_SOURCES} ${extra})
  set(GLASSES_RTL_INCLUDES ${GLASSES_RTL_INCLUDES} ${dir} PARENT_SCOPE)
  set(headers "${GLASSES_RTL_BUILD_HEADERS}#include \"Vstereo_${name}.h\"\n")
  if(kind MATCHES "^plant")
    # Dut::plant writes the model's root signals.
    set(headers "${headers}#include \"Vstereo_${name}___024root.h\"\n")
  endif()
  set(GLASSES_RTL_BUILD_HEADERS "${headers}" PARENT_SCOPE)
  set(GLASSES_RTL_BUILD_LIST
    "${GLASSES_RTL_BUILD_LIST}GLASSES_RTL_BUILD(${name}, ${d}, ${cw}, ${ch}, ${f}, ${kind})\n"
    PARENT_SCOPE)
endfunction()

# A regression build (assertions, SVA, FST tracing, C++ at -O0) of D, window and F; kind "check",
# or "plant_check" for a build with the writable signals (GLASSES_RTL_EXTRA_<name>).
macro(glasses_verilate_check name d cw ch f)
  set(check_kind check)
  if(DEFINED GLASSES_RTL_EXTRA_${name})
    set(check_kind plant_check)
  endif()
  glasses_verilate(${name} ${d} ${cw} ${ch} ${f} ${check_kind} TRACE_FST OPT_FAST -O0 OPT_SLOW -O0
    VERILATOR_ARGS ${GLASSES_RTL_CHECK} ${GLASSES_RTL_SIZE} -GD=${d} -GCWIN=${cw} -GCHIN=${ch}
    -GF=${f})
endmacro()

glasses_verilate(d32_5x5 32 5 5 1 plant TRACE_FST OPT_FAST -O0 OPT_SLOW -O0
  VERILATOR_ARGS ${GLASSES_RTL_CHECK} --coverage-line ${GLASSES_RTL_SIZE} -GD=32 -GCWIN=5 -GCHIN=5)
glasses_verilate_check(d64_9x7 64 9 7 1)
glasses_verilate_check(d128_9x7 128 9 7 1)
# Folding (rtl/README.md, "Folding", "Running it"): make test's reduced matrix has D32 5x5 at F = 2
# and F = 4 (the cheapest folded builds: about a minute of Verilator and compiler time together;
# d32_5x5_f4 also plants faults); -DGLASSES_RTL_FOLD=ON adds D64 9x7 at F = 4.
glasses_verilate_check(d32_5x5_f2 32 5 5 2)
glasses_verilate_check(d32_5x5_f4 32 5 5 4)
option(GLASSES_RTL_FOLD "Also Verilate the folded D64 9x7 F = 4 regression build" OFF)
if(GLASSES_RTL_FOLD)
  glasses_verilate_check(d64_9x7_f4 64 9 7 4)
endif()
# The speed builds (make bench-rtl): D64 9x7 at F = 1 and at F = 4 (a configuration the glasses run).
glasses_verilate(d64_9x7_fast 64 9 7 1 fast OPT_FAST -O2 OPT_SLOW -O0
  VERILATOR_ARGS -O3 --x-assign fast --x-initial fast --noassert -Wno-fatal ${GLASSES_RTL_SIZE}
  -GD=64 -GCWIN=9 -GCHIN=7)
glasses_verilate(d64_9x7_f4_fast 64 9 7 4 fast OPT_FAST -O2 OPT_SLOW -O0
  VERILATOR_ARGS -O3 --x-assign fast --x-initial fast --noassert -Wno-fatal ${GLASSES_RTL_SIZE}
  -GD=64 -GCWIN=9 -GCHIN=7 -GF=4)
# Single points of the full matrix, e.g. -DGLASSES_RTL_SELECT="d64_9x7_f2;d128_9x7_f4": regression
# builds named d<D>_<w>x<h>[_f<F>] beside the default ones (the RtlFold tests take every folded one).
set(GLASSES_RTL_SELECT "" CACHE STRING "Extra regression builds d<D>_<w>x<h>[_f<F>] (; separated)")
foreach(name IN LISTS GLASSES_RTL_SELECT)
  if(NOT name MATCHES "^d(32|64|128)_(5x5|7x7|9x7)(_f(2|4|8))?$")
    message(FATAL_ERROR "GLASSES_RTL_SELECT: '${name}' is not d<32|64|128>_<5x5|7x7|9x7>[_f<2|4|8>]")
  endif()
  set(sel_d ${CMAKE_MATCH_1})
  string(REPLACE "x" ";" sel_wh ${CMAKE_MATCH_2})
  set(sel_f 1)
  if(CMAKE_MATCH_4)
    set(sel_f ${CMAKE_MATCH_4})
  endif()
  list(GET sel_wh 0 sel_cw)
  list(GET sel_wh 1 sel_ch)
  if(GLASSES_RTL_FULL OR name MATCHES "^(d32_5x5|d64_9x7|d128_9x7|d32_5x5_f2|d32_5x5_f4)$" OR
     (GLASSES_RTL_FOLD AND name STREQUAL "d64_9x7_f4"))
    continue()  # built anyway
  endif()
  glasses_verilate_check(${name} ${sel_d} ${sel_cw} ${sel_ch} ${sel_f})
endforeach()
# The full matrix (make test-rtl-full: GLASSES_RTL_FULL=ON in its own build folder): every F of
# 1, 2, 4, 8 for D32, D64, D128 and every census window.
option(GLASSES_RTL_FULL "Verilate every F x D x window (make test-rtl-full; slow)" OFF)
if(GLASSES_RTL_FULL)
  foreach(d 32 64 128)
    foreach(win 5x5 7x7 9x7)
      string(REPLACE "x" ";" wh ${win})
      list(GET wh 0 cw)
      list(GET wh 1 ch)
      foreach(f 1 2 4 8)
        set(name d${d}_${win})
        if(NOT f EQUAL 1)
          set(name ${name}_f${f})
        endif()
        if(NOT name MATCHES "^(d32_5x5|d64_9x7|d128_9x7|d32_5x5_f2|d32_5x5_f4)$" AND
           NOT (GLASSES_RTL_FOLD AND name STREQUAL "d64_9x7_f4"))
          glasses_verilate_check(${name} ${d} ${cw} ${ch} ${f})
        endif()
      endforeach()
    endforeach()
  endforeach()
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/dut_builds.inc
  "// Generated by sim/verilator/CMakeLists.txt: the Verilated builds.\n"
  "${GLASSES_RTL_BUILD_HEADERS}#ifdef GLASSES_RTL_BUILD\n${GLASSES_RTL_BUILD_LIST}#endif\n")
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
target_include_directories(glasses_rtl SYSTEM PRIVATE ${GLASSES_RTL_INCLUDES} ${CMAKE_CURRENT_BINARY_DIR}
  ${VERILATOR_ROOT}/include ${VERILATOR_ROOT}/include/vltstd)
target_link_libraries(glasses_rtl PUBLIC glasses_rtl_harness glasses_stereo glasses_model opencv_core
  PRIVATE glasses_calib glasses_rtl_models glasses_warnings)
