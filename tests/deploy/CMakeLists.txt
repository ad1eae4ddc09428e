# SPDX-License-Identifier: Apache-2.0
# Deployment: the fast engine against the model's golden words on every Highway target (native,
# and cross under qemu: make test-arm), the golden files' check against the model (development
# build), the arm64 cross build under qemu, and the Debian package and its service
# (packaging/; package.cmake).
find_package(PkgConfig REQUIRED)
pkg_check_modules(DEPLOY_SPNG REQUIRED IMPORTED_TARGET spng)

add_library(glasses_deploy_golden STATIC golden_cases.cpp)
target_include_directories(glasses_deploy_golden PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(glasses_deploy_golden PUBLIC glasses_stereo opencv_core
  PRIVATE PkgConfig::DEPLOY_SPNG fmt::fmt glasses_warnings)

add_executable(test_fast_golden fast_golden_test.cpp)
target_compile_definitions(test_fast_golden PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_fast_golden PRIVATE glasses_deploy_golden glasses_stereo hwy::hwy fmt::fmt
  GTest::gtest_main glasses_warnings)
gtest_discover_tests(test_fast_golden TEST_PREFIX Deploy.)

# The golden files are the model's words (development build, which has the model).
if(TARGET glasses_model AND TARGET opencv_imgcodecs)
  add_executable(make_fast_golden make_fast_golden.cpp)
  target_compile_definitions(make_fast_golden PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(make_fast_golden PRIVATE glasses_deploy_golden glasses_model
    opencv_imgcodecs fmt::fmt glasses_warnings)
  add_test(NAME Deploy.GoldenFilesFromModel
    COMMAND make_fast_golden --check ${PROJECT_SOURCE_DIR}/tests/data/fast_golden)
endif()

file(GLOB deploy_fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT deploy_fragments)
foreach(fragment ${deploy_fragments})
  include(${fragment})
endforeach()

# arm64 in `make test`: the development build's ctest configures and builds the arm64 device build
# and the x86 device build's test programs inside this build folder (cross-arm64/,
# device-x86-list/), compares their test lists and runs the arm64 tests under qemu (test_arm.sh;
# `make test-arm` does the same by hand; tests that start a target program themselves put
# GLASSES_TEST_EMULATOR in front of it, tests/common/test_emulator.hpp). armhf joins with
# -DGLASSES_TEST_ARMHF=ON (README, "Cross builds and tests under qemu": its time).
option(GLASSES_TEST_ARM64 "make test: the arm64 device build and its tests under qemu" ON)
option(GLASSES_TEST_ARMHF "make test: the armhf device build and its tests under qemu" OFF)
if(GLASSES_DEV AND NOT CMAKE_CROSSCOMPILING)
  set(deploy_arches)
  if(GLASSES_TEST_ARM64)
    list(APPEND deploy_arches arm64)
  endif()
  if(GLASSES_TEST_ARMHF)
    list(APPEND deploy_arches armhf)
  endif()
  foreach(arch IN LISTS deploy_arches)
    string(TOUPPER "${arch}" arch_name)
    string(SUBSTRING "${arch_name}" 0 1 first)
    string(SUBSTRING "${arch}" 1 -1 rest)
    add_test(NAME Deploy.Cross${first}${rest}UnderQemu
      COMMAND env JOBS=2 bash ${CMAKE_CURRENT_SOURCE_DIR}/test_arm.sh test ${arch}
              ${CMAKE_BINARY_DIR}/cross-${arch} ${CMAKE_BINARY_DIR}/device-x86-list)
    # Both passes list the same device-x86-list/ folder: one at a time. Every test inside has its
    # own time limit too (test_arm.sh).
    set_tests_properties(Deploy.Cross${first}${rest}UnderQemu PROPERTIES TIMEOUT 3600
      RESOURCE_LOCK deploy_device_x86)
  endforeach()
endif()
