// SPDX-License-Identifier: Apache-2.0
// The Highway targets the project's SIMD kernels are compiled for (the fast engine's
// host/stereo/src/fast_kernels.cpp, the ground stage's host/ground/src/ground_kernels.cpp). Include
// it first in a kernel file, before <hwy/foreach_target.h>; the run-time choice among them is
// glasses/stereo/simd_dispatch.hpp's.
//
// Every attainable target (this includes the scalar one, which tests use as the portable
// reference), plus AVX3_DL for its native byte popcount. Scalable vectors (SVE, RVV) are left out:
// the kernels keep vectors in lambdas' captures and use compile-time lane counts. Each definition
// yields to one given on the command line (`make demo`'s GLASSES_HWY_NATIVE_ONLY, the sanitizer
// build); cmake/glasses_hwy_targets.cmake's configure-time probes repeat the set.
#pragma once

#ifndef HWY_COMPILE_ALL_ATTAINABLE
#define HWY_COMPILE_ALL_ATTAINABLE
#endif
#ifndef HWY_WANT_AVX3_DL
#define HWY_WANT_AVX3_DL
#endif
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif
