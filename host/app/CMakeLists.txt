# SPDX-License-Identifier: Apache-2.0
# host/app: the aid's per-frame path (glasses_app_core), the device commands as a library
# (glasses_app_commands: run, link, calib check, flash when built) and the device program.
# The device build (-DGLASSES_DEV=OFF) makes it bin/glasses; the development build makes it
# bin/glasses-device, and bin/glasses is the development program (next to the simulator), which
# links the development variant of the commands (glasses_app_commands_dev: calibration files are
# rectified with OpenCV's calib3d, `calib check` compares with OpenCV's maps). Nothing here
# includes the simulator.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(glasses_app_core STATIC src/stereo_options.cpp src/colorize.cpp src/annotate.cpp
  src/run_config.cpp src/aid.cpp)
target_include_directories(glasses_app_core PUBLIC src)
target_link_libraries(glasses_app_core PUBLIC glasses_stereo glasses_calib glasses_ground
  glasses_feedback CLI11::CLI11 opencv_imgproc fmt::fmt yaml-cpp
  PRIVATE nlohmann_json::nlohmann_json glasses_warnings)

# Sources (disparity PNGs through libspng, link recordings, the glasses over USB), the systemd
# notifications and journal, the shared main().
add_library(glasses_app_device STATIC src/frame_source.cpp src/png16.cpp src/link_source.cpp
  src/service.cpp src/program.cpp)
target_link_libraries(glasses_app_device PUBLIC glasses_app_core glasses_link opencv_core
  CLI11::CLI11 fmt::fmt PRIVATE PkgConfig::SPNG PkgConfig::SYSTEMD glasses_warnings)

# The commands, in a device and (development build) a development variant.
function(glasses_app_command_library name)
  add_library(${name} STATIC src/cmd_run.cpp src/cmd_link.cpp src/cmd_calib.cpp)
  target_compile_definitions(${name} PRIVATE
    GLASSES_PACKAGED_CALIB_DIR="${PROJECT_SOURCE_DIR}/host/calib/default"
    GLASSES_INSTALLED_CALIB_DIR="/usr/share/glasses/calib")  # packaging/CMakeLists.txt
  target_link_libraries(${name} PUBLIC glasses_app_device glasses_haptic_core ${ARGN}
    PRIVATE nlohmann_json::nlohmann_json Threads::Threads glasses_warnings)
endfunction()
glasses_app_command_library(glasses_app_commands)
if(GLASSES_DEV)
  glasses_app_command_library(glasses_app_commands_dev glasses_calib_dev)
endif()

# `glasses flash haptic` (the haptic controller's firmware through avrdude / bossac); cmd_flash.cpp
# joins it to `glasses flash` when GLASSES_HAVE_HAPTIC_FLASH. Default images: the ones built here.
add_library(glasses_app_flash_haptic STATIC src/cmd_flash_haptic.cpp)
target_link_libraries(glasses_app_flash_haptic PUBLIC glasses_app_core glasses_feedback CLI11::CLI11
  PRIVATE fmt::fmt glasses_warnings)
target_compile_definitions(glasses_app_flash_haptic
  PRIVATE GLASSES_HAPTIC_FIRMWARE_AVR="${GLASSES_HAPTIC_AVR_OUT}/haptic_avr.hex"
          GLASSES_HAPTIC_FIRMWARE_SAM3X="${GLASSES_HAPTIC_SAM3X_OUT}/haptic_sam3x.bin"
  INTERFACE GLASSES_HAVE_HAPTIC_FLASH=1)

# `glasses flash` (host/flash) when it is built.
if(TARGET glasses_flash AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_flash.cpp)
  add_library(glasses_app_flash STATIC src/cmd_flash.cpp)
  target_link_libraries(glasses_app_flash PUBLIC glasses_flash CLI11::CLI11
    PRIVATE glasses_app_core glasses_link nlohmann_json::nlohmann_json fmt::fmt glasses_warnings)
  target_compile_definitions(glasses_app_flash INTERFACE GLASSES_HAVE_FLASH=1)
  target_link_libraries(glasses_app_flash PUBLIC glasses_app_flash_haptic)
endif()

# The device program: bin/glasses in the device build, bin/glasses-device in the development one.
if(GLASSES_DEV)
  set(glasses_device_target glasses_device)
else()
  set(glasses_device_target glasses)
endif()
add_executable(${glasses_device_target} src/main.cpp)
target_link_libraries(${glasses_device_target} PRIVATE glasses_app_commands glasses_warnings)
if(TARGET glasses_app_flash)
  target_link_libraries(${glasses_device_target} PRIVATE glasses_app_flash)
endif()
if(GLASSES_DEV)
  set_target_properties(glasses_device PROPERTIES OUTPUT_NAME glasses-device)
endif()
set(GLASSES_DEVICE_TARGET ${glasses_device_target} CACHE INTERNAL "The device program's target")
