// SPDX-License-Identifier: Apache-2.0
// OpenCV StereoSGBM, MODE_SGBM_3WAY, wrapped as the engine "sgbm" for accuracy and speed
// comparisons. Parameters are the shared data README's: block 5, P1 = 8*25, P2 = 32*25, uniqueness
// 10, disp12MaxDiff 1, no speckle filter; the disparity range is the config's. Its output is
// converted to the pipeline's word (round(8 * d), 0 = invalid). The pipeline's own P1, P2, window,
// ... are ignored.
#pragma once

namespace glasses::sgbm {

/// Registers the "sgbm" engine; idempotent. OpenCV's thread count is set to EngineOptions::threads
/// (a process-wide OpenCV setting) before each compute().
void register_sgbm_engine();

}  // namespace glasses::sgbm
