// SPDX-License-Identifier: Apache-2.0
// Which SIMD target the ground stage's kernels run on (docs/ground.md, "Benchmarks / Per-stage
// cost"): the per-pixel loops of the confidence, the obstacle map's labels and depth, the
// rotation and the roll estimate's band are Google Highway kernels compiled for every attainable
// target, the best one the CPU supports chosen at run time, all bit-exact with the scalar loops.
#pragma once

#include <cstdint>
#include <vector>

namespace glasses::ground {

/// The Highway targets the kernels were compiled for that this CPU supports (best first), for
/// tests that run every one of them (hwy::SetSupportedTargetsForTest).
std::vector<std::int64_t> kernel_targets();

/// The target the kernels run on now, by Highway's name (e.g. "AVX3_DL", "NEON", "EMU128").
const char* kernel_target();

}  // namespace glasses::ground
