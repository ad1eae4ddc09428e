// SPDX-License-Identifier: Apache-2.0
// The run-time choice of a Highway target for the project's SIMD kernels (the fast engine's
// host/stereo/src/fast_kernels.cpp, the ground stage's host/ground/src/ground_kernels.cpp):
// Highway's dynamic dispatch, plus the armv7 NEON that Debian's libhwy does not report.
// Include it in a kernel file's HWY_ONCE part, after <hwy/highway.h> and the HWY_EXPORTs:
// GLASSES_SIMD_DISPATCH names the kernel's N_NEON code.
#pragma once

#include <hwy/highway.h>

#include <cstdint>
#include <vector>

#if HWY_ARCH_ARM_V7 && (HWY_TARGETS & HWY_NEON)
#include <sys/auxv.h>
#endif

namespace glasses::simd {

/// armv7 (armhf, built with -mfpu=neon): Debian's libhwy 1.0.3 never reports NEON there. Its
/// detection tests HWCAP_NEON, which only <asm/hwcap.h> defines and its targets.cc does not
/// include (later Highway includes it, "see #1199"), so hwy::SupportedTargets() is its two
/// portable targets (SCALAR | EMU128) on every armv7 CPU. The kernels then take their compiled
/// NEON code themselves when the kernel reports NEON (AT_HWCAP & HWCAP_ARM_NEON), as the
/// Cortex-A9 does. They need no VFPv4 although Highway compiles them with +neon-vfpv4: integer
/// lanes only (tests/deploy/test_arm.sh fails if the armhf program's NEON code holds a VFPv4 or
/// half-precision instruction). A target a test forces (hwy::SetSupportedTargetsForTest: one
/// target) is taken as it is. Decided on every call, so that such a change counts at once: one
/// hwy::SupportedTargets() (an auxv scan) per call.
#if HWY_ARCH_ARM_V7 && (HWY_TARGETS & HWY_NEON)
inline bool neon_that_highway_missed() {
  static const bool cpu_has_neon = (getauxval(AT_HWCAP) & HWCAP_ARM_NEON) != 0;
  const std::int64_t targets = hwy::SupportedTargets();
  const std::int64_t portable = HWY_SCALAR | HWY_EMU128;
  return cpu_has_neon && (targets & HWY_NEON) == 0 && (targets & portable) == portable;
}
#else
constexpr bool neon_that_highway_missed() {
  return false;
}
#endif

/// The targets the kernels can run on this CPU: Highway's supported and compiled ones, with
/// NEON first where neon_that_highway_missed().
inline std::vector<std::int64_t> dispatch_targets() {
  std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
  if (neon_that_highway_missed()) targets.insert(targets.begin(), HWY_NEON);
  return targets;
}

}  // namespace glasses::simd

/// The kernel FUNC (a name given to HWY_EXPORT) for this CPU, as a function pointer.
#if HWY_ARCH_ARM_V7 && (HWY_TARGETS & HWY_NEON)
#define GLASSES_SIMD_DISPATCH(FUNC) \
  (::glasses::simd::neon_that_highway_missed() ? &N_NEON::FUNC : &HWY_DYNAMIC_DISPATCH(FUNC))
#else
#define GLASSES_SIMD_DISPATCH(FUNC) (&HWY_DYNAMIC_DISPATCH(FUNC))
#endif
