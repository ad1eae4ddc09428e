# SPDX-License-Identifier: Apache-2.0
# Haptic controller firmware. The portable core (framing, CRC, COBS, watchdog, motor patterns) is
# built here as a host library for the tests and for the host's sender; the board layer for the
# ATmega32u4 is cross-built by board/avr/build.sh (target haptic_firmware, test haptic_firmware_build).
add_library(glasses_haptic_core STATIC
  core/src/cobs.cpp
  core/src/controller.cpp
  core/src/crc16.cpp
  core/src/protocol.cpp)
target_include_directories(glasses_haptic_core PUBLIC core/include)
target_link_libraries(glasses_haptic_core PRIVATE glasses_warnings)

# The core on the host with a pseudo-terminal as its "board" (end-to-end tests, simulator).
add_executable(haptic_emulator emulator/main.cpp)
target_link_libraries(haptic_emulator PRIVATE glasses_haptic_core glasses_warnings)

set(GLASSES_HAPTIC_AVR_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/board/avr/build.sh CACHE INTERNAL "")
set(GLASSES_HAPTIC_AVR_OUT ${CMAKE_BINARY_DIR}/haptic-avr CACHE INTERNAL "")
add_custom_target(haptic_firmware
  COMMAND ${GLASSES_HAPTIC_AVR_SCRIPT} ${GLASSES_HAPTIC_AVR_OUT} --check
  COMMENT "Cross-building the ATmega32u4 haptic firmware"
  VERBATIM)
