# SPDX-License-Identifier: Apache-2.0
# scripts/synth_timing.py (the logic-level count and clock estimate of `make synth`) against a probe
# with known levels; needs yosys and python3 (test tier of scripts/deps.sh).
find_program(GLASSES_YOSYS yosys)
find_package(Python3 COMPONENTS Interpreter)
if(GLASSES_YOSYS AND Python3_FOUND)
  add_test(NAME SynthTiming.LevelsOfAProbe COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/synth_timing_test.sh)
endif()
