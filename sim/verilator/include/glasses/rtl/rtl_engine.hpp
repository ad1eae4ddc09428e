// SPDX-License-Identifier: Apache-2.0
// The "rtl" engine: the Verilated stereo_top (rtl/) run clock by clock. Builds exist for
// D32 5x5, D64 9x7 and D128 9x7 up to 1280x512 (glasses::rtl::builds()).
#pragma once

namespace glasses::rtl {

/// Registers the "rtl" engine with glasses::stereo's registry; idempotent.
void register_rtl_engine();

}  // namespace glasses::rtl
