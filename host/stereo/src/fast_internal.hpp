// SPDX-License-Identifier: Apache-2.0
// Private interface between the fast engine's scalar driver (fast_engine.cpp: buffers, threads,
// rectification) and its SIMD kernels (fast_kernels.cpp, compiled once per Highway target and
// chosen at run time). Nothing here allocates; all buffers are owned by the engine.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace glasses::stereo::fast {

/// u16 elements before and after each D-vector "slot" of path values; the elements at -1 and D
/// hold kSentinel so that the d-1 / d+1 neighbours of the first and last disparity never win.
inline constexpr int kSlotPad = 8;
inline constexpr std::uint16_t kSentinel = 0xFFFF;
/// Extra bytes at the end of every row buffer, so vector loads may run past the last pixel.
/// 256 bytes cover every Highway target up to 2048-bit vectors.
inline constexpr int kVecPadBytes = 256;
/// Pixels between two publications of a row's progress (the row wavefront's grain).
inline constexpr int kSyncChunk = 16;
/// Elements between the progress counters of two rows: one cache line each, so that the two
/// threads publishing neighbouring rows do not share a line.
inline constexpr int kProgressStride = 64 / sizeof(int);

/// Copies of the per-row left-right arrays: pixel x updates copy x % kLrCopies, so that the
/// read-modify-writes of consecutive pixels (one element apart) never wait for each other's stores.
inline constexpr int kLrCopies = 4;
/// Pixels whose selection (winner, uniqueness, sub-pixel) is done together, sharing reductions.
inline constexpr int kSelectBatch = 32;
/// Default Params::rebase_threshold: un-normalised path values stay below 2^16.
inline constexpr int kDefaultRebase = 60000;

/// Geometry and parameters of one engine, fixed at construction.
struct Params {
  int width = 0;
  int height = 0;
  int disparities = 0;
  int window = 0;  ///< 0 = 5x5, 1 = 7x7, 2 = 9x7 (CensusWindow)
  int win_w = 0;
  int win_h = 0;
  int bits = 0;    ///< census bits N
  int planes = 0;  ///< ceil(N / 8) byte planes of the census code
  int p1 = 0;
  int p2 = 0;
  int edge_threshold = 0;  ///< 0 = off; else P2 becomes p2_edge across a step >= this
  int p2_edge = 0;         ///< max(P1, P2 >> 1)
  int uniqueness = 0;
  int lr_tolerance = 0;
  bool parabola = false;
  bool median = false;
  std::size_t img_stride = 0;    ///< bytes per padded image row
  std::size_t plane_stride = 0;  ///< bytes per census byte plane (one row)
  std::size_t slot_stride = 0;   ///< u16 per path slot (D + 2 * kSlotPad, rounded up to 32)
  std::size_t lr_len = 0;        ///< entries of the per-row left-right arrays
  std::size_t sum_stride = 0;    ///< u16 per pixel in Scratch::sums
  /// A step subtracts its predecessors' minimum once that reaches this (see fast_kernels.cpp).
  int rebase_threshold = kDefaultRebase;
};

/// Buffers shared by all threads of one engine.
struct Shared {
  /// Padded 8-bit images: pixel (x, y) at [(y + ry) * img_stride + x + rx]; borders hold 255, so
  /// that a neighbour outside the image never sets a census bit. The right image is mirrored
  /// (column x holds right pixel W - 1 - x).
  const std::uint8_t* left = nullptr;
  const std::uint8_t* right = nullptr;
  /// Path values of B, C and E (data start of slot 0); the slot of pixel (x, y) is x - y + H - 1
  /// for B, x for C, x + y for E, so pixel (x, y) reads its predecessor's values from the very slot
  /// it then overwrites.
  std::uint16_t* path_b = nullptr;
  std::uint16_t* path_c = nullptr;
  std::uint16_t* path_e = nullptr;
  std::uint16_t* min_b = nullptr;  ///< per-slot minimum over d, same indexing
  std::uint16_t* min_c = nullptr;
  std::uint16_t* min_e = nullptr;
  const std::uint16_t* iota = nullptr;    ///< 0, 1, ..., D-1 (+ padding)
  const std::uint16_t* iota_q = nullptr;  ///< d >> 2 for d = 0, 1, ... (left-right keys)
  std::atomic<int>* progress = nullptr;   ///< row y at [y * kProgressStride]: pixels whose path
                                          ///< values are final
  std::uint16_t* out = nullptr;           ///< output rows (before the median when it is on)
  std::size_t out_stride = 0;             ///< u16 per output row
};

/// Per-thread scratch.
struct Scratch {
  std::uint8_t* census_left = nullptr;   ///< planes x plane_stride
  std::uint8_t* census_right = nullptr;  ///< mirrored: column W-1-xr holds right pixel xr
  std::uint8_t* cost = nullptr;          ///< D (+ padding)
  std::uint16_t* path_a = nullptr;       ///< one slot (data start), sentinels around it
  std::uint16_t* sums = nullptr;         ///< kSelectBatch x sum_stride: S of the batch's pixels
  std::uint16_t* batch_min = nullptr;    ///< kSelectBatch vectors: per-lane minimum of S
  std::uint16_t* batch_arg = nullptr;    ///< kSelectBatch vectors: per-lane first d reaching it
  std::uint16_t* lr_best = nullptr;      ///< kLrCopies x lr_len; index W-1-xr: min S*32 + (d>>2)
  std::uint16_t* lr_arg = nullptr;       ///< lr_len: merged right winner dR(xr) at W-1-xr
  std::uint8_t* p2_row = nullptr;        ///< 4 x plane_stride: P2 of paths A, B, C, E per pixel
  std::uint16_t* winner = nullptr;       ///< W
  std::uint16_t* value = nullptr;        ///< W
};

/// Zeroes the path values and minima of B, C and E slots [s0, s1) (of W + H - 1; C has W):
/// before a frame, every predecessor outside the image must read as zeros.
void clear_paths(const Params& p, const Shared& sh, std::size_t s0, std::size_t s1);
/// Census, costs, aggregation of row y, selection and left-right check; writes output row y.
/// Rows must be started in order y = 0, 1, ...; a row waits for row y - 1's progress.
void process_row(const Params& p, const Shared& sh, Scratch& s, int y);
/// 3x3 median of rows [y0, y1) of src into dst (first/last row and column copied).
void median_rows(const Params& p, const std::uint16_t* src, std::size_t src_stride,
                 std::uint16_t* dst, std::size_t dst_stride, int y0, int y1);
/// Name of the Highway target the dispatcher currently selects (e.g. "AVX3_DL", "EMU128").
const char* active_target_name();
/// The targets compiled into the kernels that this CPU supports (HWY_* bits).
std::vector<std::int64_t> compiled_targets();

}  // namespace glasses::stereo::fast
