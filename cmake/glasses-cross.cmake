# SPDX-License-Identifier: Apache-2.0
# Shared part of the cross toolchain files (toolchain-*.cmake): Debian's cross compilers with the
# target's libraries from Debian multiarch (/usr/lib/<triplet>, `bash scripts/deps.sh --arch ARCH`),
# tests run under qemu-user (qemu-user-static). The including file sets GLASSES_CROSS_TRIPLET,
# GLASSES_CROSS_PROCESSOR, GLASSES_CROSS_QEMU and GLASSES_CROSS_QEMU_CPU (and flags, if any).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${GLASSES_CROSS_PROCESSOR})
set(CMAKE_C_COMPILER ${GLASSES_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${GLASSES_CROSS_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${GLASSES_CROSS_TRIPLET})

# Multiarch: the target's libraries live in the build machine's own root, in /usr/lib/<triplet>;
# the build machine's own ones (/usr/lib/x86_64-linux-gnu) must never be picked up.
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake
  /lib/x86_64-linux-gnu)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${GLASSES_CROSS_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# OpenCV's and yaml-cpp's CMake configurations come with -dev packages that do not co-install with
# the build machine's (libopencv-dev pulls the whole of OpenCV; libyaml-cpp-dev is not Multi-Arch:
# same). cmake/cross/ describes the same imported targets over the target's shared libraries
# (libopencv-{core,imgproc}-dev:ARCH, libyaml-cpp0.7:ARCH) and the architecture-independent headers.
set(OpenCV_DIR ${CMAKE_CURRENT_LIST_DIR}/cross/OpenCV CACHE PATH "" FORCE)
set(yaml-cpp_DIR ${CMAKE_CURRENT_LIST_DIR}/cross/yaml-cpp CACHE PATH "" FORCE)

# Tests and gtest_discover_tests() run the target's programs through qemu-user with a CPU model.
# No `-L /usr/<triplet>`: the program must run with the dynamic loader of the libc it loads, and
# both come from multiarch (libc6:ARCH, /lib/<triplet>), like every other library. With `-L` qemu
# took the loader from the cross sysroot (libc6-ARCH-cross, an older 2.36 build) and libc.so.6 from
# multiarch (2.36-9+deb12uN): a loader and a libc of two different builds share private state, and
# pthread_create then never returned (the guest spun at 100 % CPU: README, "Cross builds").
find_program(GLASSES_QEMU ${GLASSES_CROSS_QEMU})
if(NOT GLASSES_QEMU)
  message(FATAL_ERROR "${GLASSES_CROSS_QEMU} not found: bash scripts/deps.sh --arch "
    "${GLASSES_CROSS_DEBIAN_ARCH} installs qemu-user-static")
endif()
if(NOT EXISTS /usr/lib/${GLASSES_CROSS_TRIPLET}/libc.so.6)
  message(FATAL_ERROR "/usr/lib/${GLASSES_CROSS_TRIPLET}/libc.so.6 missing (libc6:"
    "${GLASSES_CROSS_DEBIAN_ARCH}, the loader and libc qemu runs the tests with): bash "
    "scripts/deps.sh cross --arch ${GLASSES_CROSS_DEBIAN_ARCH}")
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR ${GLASSES_QEMU};-cpu;${GLASSES_CROSS_QEMU_CPU}
  CACHE STRING "Runs the target's programs on the build machine" FORCE)
set(GLASSES_CROSS_DEBIAN_ARCH ${GLASSES_CROSS_DEBIAN_ARCH} CACHE INTERNAL "Debian architecture")
# Listing a test program's tests under qemu on a busy machine can take longer than the 5 s default.
set(CMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_TIMEOUT 60)
