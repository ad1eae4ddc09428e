# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(glasses VERSION 0.1.0 LANGUAGES C CXX)

option(GLASSES_DEV "Development build: model, reference, sgbm and rtl engines, image/video I/O, simulator" ON)
option(GLASSES_WERROR "Treat warnings in project code as errors" ON)
option(GLASSES_TESTS "Build the tests and benchmarks" ON)
# The Verilated builds (rtl engine, RTL regression in `make test`) add a few minutes to a clean build.
option(GLASSES_RTL "Verilate the RTL: the rtl engine and the RTL regression (development build)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(THREADS_PREFER_PTHREAD_FLAG ON)

find_package(Threads REQUIRED)
# Device libraries use OpenCV core and imgproc only; the rest is for the development build.
set(GLASSES_OPENCV_COMPONENTS core imgproc)
if(GLASSES_DEV)
  list(APPEND GLASSES_OPENCV_COMPONENTS imgcodecs calib3d videoio)
endif()
find_package(OpenCV REQUIRED COMPONENTS ${GLASSES_OPENCV_COMPONENTS})
find_package(hwy REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/glasses_hwy_targets.cmake)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)

# Warnings (as errors) for project code; third-party headers are included as SYSTEM by their targets.
add_library(glasses_warnings INTERFACE)
target_compile_options(glasses_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wimplicit-fallthrough $<$<BOOL:${GLASSES_WERROR}>:-Werror>)

# Each area has one concern; areas are added when they exist.
macro(glasses_add_areas parent)
  foreach(area ${ARGN})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${parent}/${area}/CMakeLists.txt)
      add_subdirectory(${parent}/${area})
    endif()
  endforeach()
endmacro()

glasses_add_areas(host stereo calib ground feedback link flash)
glasses_add_areas(hw haptic bridge)
if(GLASSES_DEV)
  glasses_add_areas(sim model reference sgbm scene eval flash)
  if(GLASSES_RTL)
    glasses_add_areas(sim verilator board)
  endif()
endif()
glasses_add_areas(host app)
# The development program (bin/glasses of the development build) links host/app's commands.
if(GLASSES_DEV)
  glasses_add_areas(sim app)
endif()
# The Debian package of the device program and its service (make package).
glasses_add_areas(. packaging)

if(GLASSES_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  include(GoogleTest)
  glasses_add_areas(tests stereo calib ground feedback link link_usb bridge haptic rtl board sim app flash flash_device flash_model flash_rtl bench fuzz deploy synth)
  glasses_add_areas(hw glasses)
endif()
