#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages the project needs, by tier. Idempotent and quiet when all are
# present.
#   bash scripts/deps.sh                   everything `make test` needs (CI): test + fuzz + cross --arch arm64
#   bash scripts/deps.sh demo              what `make demo` builds and runs, nothing else
#   bash scripts/deps.sh test              demo + tests, benchmarks, RTL, firmware, package checks
#   bash scripts/deps.sh cross --arch A    Debian's cross compiler, qemu-user and the multiarch
#                                          libraries of the device build for A = arm64 | armhf
#   bash scripts/deps.sh fuzz              clang with libFuzzer and the sanitizers' runtimes
# Several tiers may be given (`deps.sh test cross --arch armhf`); --arch may be given twice.
set -euo pipefail

usage() {
  echo "usage: deps.sh [demo|test|cross|fuzz ...] [--arch arm64|armhf ...]" >&2
  exit 2
}

# The development build of `make demo`: the development program only (no tests, no RTL). OpenCV as
# the five modules the development program links (libopencv-dev would add contrib, VTK and the
# rest of OpenCV: 47 packages, 60 MB more); scripts/demo.sh then takes OpenCV's CMake configuration
# from cmake/cross/OpenCV, as the cross builds do.
DEMO=(
  build-essential cmake pkg-config ninja-build
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
  libopencv-videoio-dev libeigen3-dev libhwy-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libyaml-cpp-dev
  libusb-1.0-0-dev libserialport-dev libespeak-ng-dev espeak-ng-data libasound2-dev
  libspng-dev libsystemd-dev libsodium-dev
)
# Tests, benchmarks, the Verilated RTL, the firmware builds (bridge: sdcc; haptic: avr, arm-none-
# eabi) and the package's checks (lintian, dpkg-deb, systemd-analyze).
TEST=(
  "${DEMO[@]}" libopencv-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  umockdev libumockdev-dev sdcc sdcc-ucsim
  verilator iverilog yosys
  python3 clang-format git
  gcc-avr avr-libc binutils-avr gcc-arm-none-eabi libnewlib-arm-none-eabi avrdude bossa-cli
  openfpgaloader
  dpkg-dev fakeroot lintian systemd
)
FUZZ=(clang libclang-rt-14-dev llvm)
# The device build (-DGLASSES_DEV=OFF, tests on) for a foreign architecture: build-machine tools,
# then the target's libraries (Multi-Arch: same; Eigen, CLI11 and nlohmann-json are header-only
# and architecture-independent, yaml-cpp's -dev does not co-install: cmake/cross/ uses the target's
# libyaml-cpp0.7 with the build machine's headers, which need libyaml-cpp-dev).
CROSS_TOOLS=(qemu-user-static cmake ninja-build pkg-config libeigen3-dev libcli11-dev
  nlohmann-json3-dev libyaml-cpp-dev sdcc)
# libc6: qemu-user runs the tests with the target's own loader and libc (cmake/glasses-cross.cmake).
CROSS_TARGET_LIBS=(
  libc6 libopencv-core-dev libopencv-imgproc-dev libhwy-dev libfmt-dev libspdlog-dev libyaml-cpp0.7
  libusb-1.0-0-dev libserialport-dev libespeak-ng-dev libasound2-dev libspng-dev libsystemd-dev
  libsodium-dev libgtest-dev libgmock-dev libbenchmark-dev
)

tiers=()
arches=()
while [ $# -gt 0 ]; do
  case "$1" in
    demo | test | cross | fuzz) tiers+=("$1") ;;
    --arch)
      [ $# -ge 2 ] || usage
      case "$2" in arm64 | armhf) arches+=("$2") ;; *) usage ;; esac
      shift
      ;;
    *) usage ;;
  esac
  shift
done
if [ ${#tiers[@]} -eq 0 ] && [ ${#arches[@]} -eq 0 ]; then
  tiers=(test fuzz cross)  # everything make test needs, its arm64 pass under qemu included
  arches=(arm64)
fi
if [ ${#arches[@]} -gt 0 ] && [ ${#tiers[@]} -eq 0 ]; then
  tiers=(cross)
fi

wanted=()
foreign=()
for tier in "${tiers[@]}"; do
  case "$tier" in
    demo) wanted+=("${DEMO[@]}") ;;
    test) wanted+=("${TEST[@]}") ;;
    fuzz) wanted+=("${FUZZ[@]}") ;;
    cross)
      [ ${#arches[@]} -gt 0 ] || { echo "deps.sh: cross needs --arch arm64|armhf" >&2; exit 2; }
      wanted+=("${CROSS_TOOLS[@]}")
      for arch in "${arches[@]}"; do
        case "$arch" in
          arm64) wanted+=(g++-aarch64-linux-gnu) ;;
          armhf) wanted+=(g++-arm-linux-gnueabihf) ;;
        esac
        foreign+=("$arch")
        for p in "${CROSS_TARGET_LIBS[@]}"; do wanted+=("$p:$arch"); done
      done
      ;;
  esac
done

# Installed packages as NAME:ARCH, read once (one dpkg-query per package is slow).
native=$(dpkg --print-architecture)
declare -A have=()
while read -r name state; do
  [ "$state" = "installed" ] && have["$name"]=1
done < <(dpkg-query -W -f='${Package}:${Architecture} ${db:Status-Status}\n' 2>/dev/null)
installed() {
  case "$1" in
    *:*) [ -n "${have[$1]:-}" ] ;;
    *) [ -n "${have[$1:$native]:-}" ] || [ -n "${have[$1:all]:-}" ] ;;
  esac
}

missing=()
for p in "${wanted[@]}"; do
  installed "$p" || missing+=("$p")
done
new_arch=()
for arch in "${foreign[@]}"; do
  dpkg --print-foreign-architectures | grep -qx "$arch" || new_arch+=("$arch")
done

if [ ${#missing[@]} -eq 0 ] && [ ${#new_arch[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
for arch in "${new_arch[@]}"; do
  echo "deps.sh: adding the Debian architecture $arch (multiarch)"
  $SUDO dpkg --add-architecture "$arch"
done
if [ ${#missing[@]} -eq 0 ]; then
  $SUDO apt-get update -qq
  exit 0
fi
# One name per package, as apt wants it (sorted, duplicates dropped).
mapfile -t missing < <(printf '%s\n' "${missing[@]}" | sort -u)
echo "deps.sh: installing ${#missing[@]} packages (${tiers[*]}${foreign:+ for ${foreign[*]}}): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# The demo tier alone (make demo, a newcomer's first command): dpkg without an fsync per unpacked
# file (--force-unsafe-io, as Debian's container images install); a power cut during that install
# may leave a package to reinstall. Measured: 271 s instead of about 370 s for unpacking and setting
# up the 431 packages of libopencv-dev's demo tier on the loaded 2-core machine (README).
unsafe_io=()
[ "${tiers[*]}" = demo ] && unsafe_io=(-o Dpkg::Options::=--force-unsafe-io)
$SUDO apt-get update -qq
# One line per 25 packages set up, so that a long install shows that it moves (apt's own output
# and errors stay in the log named on failure).
log="$(mktemp /tmp/glasses-deps.XXXXXX.log)"
set +e
$SUDO apt-get install -y --no-install-recommends "${unsafe_io[@]}" "${missing[@]}" 2>&1 |
  tee "$log" | awk '/^Get:/ { g++; if (g % 50 == 0) { printf "deps.sh:   %d packages downloaded\n", g; fflush() } }
    /^Setting up / { n++; if (n % 25 == 0) { printf "deps.sh:   %d packages set up\n", n; fflush() } }'
status=${PIPESTATUS[0]}
set -e
if [ "$status" -ne 0 ]; then
  tail -15 "$log" >&2
  echo "deps.sh: apt-get install failed (exit $status); its whole output: $log" >&2
  exit 1
fi
rm -f "$log"
echo "deps.sh: done"
