// SPDX-License-Identifier: Apache-2.0
// SIMD kernels of the fast engine, written once with Google Highway and compiled for every
// attainable target (x86 SSSE3 .. AVX-512/AVX3_DL, Arm NEON, and the portable scalar fallback,
// HWY_SCALAR or EMU128 depending on the compiler); the best target the CPU supports is chosen at
// run time. Bit-exact with docs/stereo-pipeline.md.
//
// Layout (see fast_internal.hpp): census codes are kept as byte planes (plane b of a row holds
// 8 of the N census bits of every pixel; which bits go to which plane does not matter for the
// Hamming distance as long as both images agree). The right image is mirrored, so that for left
// pixel x the right codes of d = 0 .. D-1 lie at ascending addresses W-1-x+d. Costs and path values
// are vectorised over d (u8 costs, u16 path values: 9 bits, sums: 11 bits).

// The targets compiled (every attainable one, AVX3_DL, no scalable vectors): simd_targets.hpp.
#include "glasses/stereo/simd_targets.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "fast_kernels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// Must come after foreach_target.h.
#include <hwy/highway.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <thread>
#include <type_traits>
#include <utility>

#include "fast_internal.hpp"

// Static analysis (docs/engine-cost.md, tests/bench/engine_mca.sh): compiled with -DGLASSES_MCA,
// the hot loops are bracketed by llvm-mca region markers and only the 9x7 census and D =
// GLASSES_MCA (32, 64 or 128) are instantiated; otherwise the markers are nothing.
#ifndef GLASSES_FAST_MCA_MARKERS
#define GLASSES_FAST_MCA_MARKERS
#if defined(GLASSES_MCA)
#define GLASSES_MCA_BEGIN(name) asm volatile("# LLVM-MCA-BEGIN " name)
#define GLASSES_MCA_END(name) asm volatile("# LLVM-MCA-END " name)
#else
#define GLASSES_MCA_BEGIN(name) static_cast<void>(0)
#define GLASSES_MCA_END(name) static_cast<void>(0)
#endif
#endif

// Lambdas of the hot loops are inlined early, so that the locals they capture by reference stay
// in registers (inlined late, GCC keeps every captured vector on the stack).
#ifndef GLASSES_LAMBDA_INLINE
#if defined(__GNUC__)
#define GLASSES_LAMBDA_INLINE __attribute__((always_inline))
#else
#define GLASSES_LAMBDA_INLINE
#endif
#endif

HWY_BEFORE_NAMESPACE();
namespace glasses::stereo::fast::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ------------------------------------------------------------------------------------- census

// stage: census (engine_stages.py attributes executed instructions by these markers)
// Neighbour k (raster order, centre skipped) of a kW x kH window: column offset.
template <int kW, int kH>
constexpr int NeighbourDx(int k) {
  const int idx = k < (kW * kH) / 2 ? k : k + 1;
  return idx % kW - kW / 2;
}
template <int kW, int kH>
constexpr int NeighbourDy(int k) {
  const int idx = k < (kW * kH) / 2 ? k : k + 1;
  return idx / kW - kH / 2;
}

// Byte plane kPlane (census bits 8*kPlane .. 8*kPlane+7) of row y for all columns; the loop over
// the plane's neighbours is unrolled at compile time. kMirror: the image is mirrored, so column
// offsets are negated.
template <int kW, int kH, bool kMirror, int kPlane>
HWY_INLINE void CensusPlane(const std::uint8_t* img, std::size_t stride, int width, int y,
                            std::uint8_t* out) {
  constexpr int kBits = kW * kH - 1;
  constexpr int k0 = kPlane * 8;
  constexpr int k1 = std::min(k0 + 8, kBits);
  const hn::ScalableTag<std::uint8_t> d8;
  const std::size_t n8 = hn::Lanes(d8);
  const auto one = hn::Set(d8, std::uint8_t{1});
  const std::ptrdiff_t st = static_cast<std::ptrdiff_t>(stride);
  const std::uint8_t* centre = img + static_cast<std::size_t>(y + kH / 2) * stride + kW / 2;
  for (int x = 0; x < width; x += static_cast<int>(n8)) {
    if constexpr (kPlane == 0 && !kMirror) GLASSES_MCA_BEGIN("census-plane0");
    const auto c = hn::LoadU(d8, centre + x);
    auto acc = hn::Zero(d8);
    auto bits = [&]<int... kI>(std::integer_sequence<int, kI...>) HWY_ATTR GLASSES_LAMBDA_INLINE {
      auto bit = [&](auto k_tag) HWY_ATTR GLASSES_LAMBDA_INLINE {
        constexpr int k = decltype(k_tag)::value;
        constexpr int dx = kMirror ? -NeighbourDx<kW, kH>(k) : NeighbourDx<kW, kH>(k);
        constexpr int dy = NeighbourDy<kW, kH>(k);
        const auto n = hn::LoadU(d8, centre + x + dy * st + dx);
        // 1 when the neighbour is darker than the centre (borders hold 255: never).
        acc = hn::Add(hn::Add(acc, acc), hn::Min(hn::SaturatedSub(c, n), one));
      };
      (bit(std::integral_constant<int, k0 + kI>()), ...);
    };
    bits(std::make_integer_sequence<int, k1 - k0>());
    hn::StoreU(acc, d8, out + x);
    if constexpr (kPlane == 0 && !kMirror) GLASSES_MCA_END("census-plane0");
  }
}

template <int kW, int kH, bool kMirror>
HWY_NOINLINE void CensusRowT(const Params& p, const std::uint8_t* img, int y,
                             std::uint8_t* planes) {
  constexpr int kPlanes = (kW * kH - 1 + 7) / 8;
  auto all = [&]<int... kB>(std::integer_sequence<int, kB...>) HWY_ATTR {
    (CensusPlane<kW, kH, kMirror, kB>(img, p.img_stride, p.width, y, planes + kB * p.plane_stride),
     ...);
  };
  all(std::make_integer_sequence<int, kPlanes>());
}

template <bool kMirror>
void CensusRow(const Params& p, const std::uint8_t* img, int y, std::uint8_t* planes) {
#if defined(GLASSES_MCA)
  CensusRowT<9, 7, kMirror>(p, img, y, planes);
  return;
#endif
  switch (p.window) {
    case 0:
      CensusRowT<5, 5, kMirror>(p, img, y, planes);
      break;
    case 1:
      CensusRowT<7, 7, kMirror>(p, img, y, planes);
      break;
    default:
      CensusRowT<9, 7, kMirror>(p, img, y, planes);
      break;
  }
}

// ---------------------------------------------------------------------------------- aggregate
//
// stage: helper
// Path values are kept un-normalised: the spec subtracts m = min_k L(q, k) at every step, which
// only shifts L(p, .) by a constant per pixel. Here V(p, d) = L(p, d) + m_V(q) with
// V(p, d) = C(p, d) + min(V(q, d), V(q, d -+ 1) + P1, m_V(q) + P2), saving one vector op per path,
// and the exact sum S(p, d) = sum_r V_r(p, d) - sum_r m_V,r(q_r) (in wrapping u16 arithmetic, exact
// because S < 2^11). V grows by at most N per step; before it could pass 2^16 (when a predecessor's
// minimum reaches Params::rebase_threshold) the step subtracts m as the spec does.

template <class D16, class V>
HWY_INLINE V PathStep(D16 d16, const std::uint16_t* prev, V cost, V p1, V m_p2) {
  const V lm = hn::LoadU(d16, prev - 1);
  const V l0 = hn::LoadU(d16, prev);
  const V lp = hn::LoadU(d16, prev + 1);
  // The sentinels next to d = 0 and d = D-1 are 0xFFFF: the saturating add keeps them largest.
  const V t = hn::Min(hn::Min(hn::SaturatedAdd(hn::Min(lm, lp), p1), m_p2), l0);
  return hn::Add(cost, t);
}

// The same step with the predecessor's values in registers: lm, l0, lp hold L(q, d-1), L(q, d),
// L(q, d+1).
template <class V>
HWY_INLINE V PathStepRegs(V lm, V l0, V lp, V cost, V p1, V m_p2) {
  const V t = hn::Min(hn::Min(hn::SaturatedAdd(hn::Min(lm, lp), p1), m_p2), l0);
  return hn::Add(cost, t);
}

// On the AVX-512 targets (32 u16 lanes: D64 is two vectors) the lane shifts below are cheaper
// than the stall they avoid; on 128/256-bit vectors they cost more instructions than they save and
// measured no faster (docs/engine-cost.md), so path A goes through memory there. The same targets
// load B, C and E as aligned whole vectors and shift them by the same permutes (the loads one
// element off cross a cache line every time on 64-byte vectors).
#undef GLASSES_FAST_PATH_A_IN_REGISTERS
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define GLASSES_FAST_PATH_A_IN_REGISTERS 1
#else
#define GLASSES_FAST_PATH_A_IN_REGISTERS 0
#endif

// Targets with native gathers vectorise the sub-pixel fit and the left-right check over pixels
// (the others keep the scalar loops: Highway emulates gathers lane by lane there).
#undef GLASSES_FAST_GATHER
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
#define GLASSES_FAST_GATHER 1
#else
#define GLASSES_FAST_GATHER 0
#endif

#if GLASSES_FAST_PATH_A_IN_REGISTERS
// Path A (x-1 -> x) keeps its previous pixel's values in registers, the vectors prev[0 .. kN-1]
// over d, because storing them and reloading them one lane off (d-1, d+1) would wait for the
// stores to commit (a load that straddles two stores is not forwarded). The one-lane shifts across
// two vectors are one two-table word permute each (AVX512BW vpermt2w; Highway 1.0.3 has no 16-bit
// TableLookupLanes, so the intrinsic is used on the target's raw vector): lanes beyond d = 0 and
// d = D-1 read 0xFFFF, like the memory sentinels.
template <class D16>
struct LaneShifter {
  using V = hn::Vec<D16>;
  V up;    ///< lane k <- (lo, hi)[31 + k]: lane 0 = lo's last lane, lane k = hi's lane k-1
  V down;  ///< lane k <- (lo, hi)[k + 1]: lane 31 = hi's lane 0, lane k = lo's lane k+1
  V ones;
  HWY_INLINE LaneShifter() {
    const D16 d16;
    up = hn::Iota(d16, 31);
    down = hn::Iota(d16, 1);
    ones = hn::Set(d16, std::uint16_t{0xFFFF});
  }
  /// Lanes (lo, hi) picked by idx: 0 .. 31 from lo, 32 .. 63 from hi.
  static HWY_INLINE V Pick(V lo, V idx, V hi) {
    return V{_mm512_permutex2var_epi16(lo.raw, idx.raw, hi.raw)};
  }
};
#endif

#if !(HWY_TARGET == HWY_SCALAR || HWY_HAVE_SCALABLE)
// v holds groups of four lanes (a, b, c, e); out[k] = min over the groups of field k.
template <class D16, class V>
HWY_INLINE void FoldGroups(D16 d16, V v, std::uint16_t* out) {
  if constexpr (hn::MaxLanes(d16) > 8) {
    const hn::Half<D16> dh;
    FoldGroups(dh, hn::Min(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v)), out);
  } else {
    const hn::Repartition<std::uint64_t, D16> d64;
    const V m = hn::Min(v, hn::BitCast(d16, hn::Shuffle01(hn::BitCast(d64, v))));
    out[0] = hn::ExtractLane(m, 0);
    out[1] = hn::ExtractLane(m, 1);
    out[2] = hn::ExtractLane(m, 2);
    out[3] = hn::ExtractLane(m, 3);
  }
}
#endif

// out[k] = minimum over the lanes of the k-th vector (u16).
template <class D16, class V>
HWY_INLINE void MinOf4(D16 d16, V a, V b, V c, V e, std::uint16_t* out) {
#if HWY_TARGET == HWY_SCALAR || HWY_HAVE_SCALABLE
  out[0] = hn::GetLane(hn::MinOfLanes(d16, a));
  out[1] = hn::GetLane(hn::MinOfLanes(d16, b));
  out[2] = hn::GetLane(hn::MinOfLanes(d16, c));
  out[3] = hn::GetLane(hn::MinOfLanes(d16, e));
#else
  // Interleave so that every group of four lanes holds (a, b, c, e), then fold the groups.
  const V ab = hn::Min(hn::InterleaveLower(d16, a, b), hn::InterleaveUpper(d16, a, b));
  const V ce = hn::Min(hn::InterleaveLower(d16, c, e), hn::InterleaveUpper(d16, c, e));
  const hn::Repartition<std::uint32_t, D16> d32;
  const V abce = hn::Min(
      hn::BitCast(d16, hn::InterleaveLower(d32, hn::BitCast(d32, ab), hn::BitCast(d32, ce))),
      hn::BitCast(d16, hn::InterleaveUpper(d32, hn::BitCast(d32, ab), hn::BitCast(d32, ce))));
  FoldGroups(d16, abce, out);
#endif
}

#if HWY_TARGET == HWY_SCALAR || HWY_HAVE_SCALABLE
inline constexpr bool kWinnerKey = false;
template <class D16>
HWY_INLINE void MinOf8(D16 d16, const std::uint16_t* in, std::uint16_t* out) {
  for (std::size_t k = 0; k < 8; ++k) {
    out[k] = hn::GetLane(hn::MinOfLanes(d16, hn::LoadU(d16, in + k * hn::Lanes(d16))));
  }
}
#else
// The per-lane winner is tracked as one u16 key S * 32 + chunk (chunk = d / lanes < 32).
inline constexpr bool kWinnerKey = true;
// Stores the lanes of v (u16) folded to one 128-bit block: out[j] = min over the blocks of lane j.
template <class D16, class V>
HWY_INLINE void StoreFoldedBlocks(D16 d16, V v, std::uint16_t* out) {
  if constexpr (hn::MaxLanes(d16) > 8) {
    const hn::Half<D16> dh;
    StoreFoldedBlocks(dh, hn::Min(hn::LowerHalf(dh, v), hn::UpperHalf(dh, v)), out);
  } else {
    hn::StoreU(v, d16, out);
  }
}

// out[k] = minimum over the lanes of the vector at in + k * n16, k = 0 .. 7: a transposing
// reduction (three interleave levels leave every 128-bit block holding the eight partial minima).
template <class D16>
HWY_INLINE void MinOf8(D16 d16, const std::uint16_t* in, std::uint16_t* out) {
  using V = hn::Vec<D16>;
  const std::size_t n = hn::Lanes(d16);
  const hn::Repartition<std::uint32_t, D16> d32;
  const hn::Repartition<std::uint64_t, D16> d64;
  auto pair = [&](std::size_t k) HWY_ATTR GLASSES_LAMBDA_INLINE {
    const V a = hn::LoadU(d16, in + k * n);
    const V b = hn::LoadU(d16, in + (k + 1) * n);
    return hn::Min(hn::InterleaveLower(d16, a, b), hn::InterleaveUpper(d16, a, b));
  };
  auto quad = [&](V ab, V cd) HWY_ATTR GLASSES_LAMBDA_INLINE {
    const auto a32 = hn::BitCast(d32, ab);
    const auto c32 = hn::BitCast(d32, cd);
    return hn::Min(hn::BitCast(d16, hn::InterleaveLower(d32, a32, c32)),
                   hn::BitCast(d16, hn::InterleaveUpper(d32, a32, c32)));
  };
  const V q0 = quad(pair(0), pair(2));
  const V q1 = quad(pair(4), pair(6));
  const auto a64 = hn::BitCast(d64, q0);
  const auto e64 = hn::BitCast(d64, q1);
  const V all = hn::Min(hn::BitCast(d16, hn::InterleaveLower(d64, a64, e64)),
                        hn::BitCast(d16, hn::InterleaveUpper(d64, a64, e64)));
  StoreFoldedBlocks(d16, all, out);
}
#endif

// stage: sync
// Spins a little, yields a little, then sleeps until the row above publishes again (the publisher
// calls notify_all(), which costs no system call while nobody waits): on a machine with more
// runnable threads than cores a waiting row must not keep the core from the row it waits for.
void WaitFor(const std::atomic<int>& progress, int need) {
  int tries = 0;
  for (int seen = progress.load(std::memory_order_acquire); seen < need;
       seen = progress.load(std::memory_order_acquire)) {
    ++tries;
    if (tries <= 32) continue;
    if (tries <= 96) {
      std::this_thread::yield();
      continue;
    }
    progress.wait(seen, std::memory_order_acquire);
  }
}

// stage: subpixel
// The spec's f = sign(n) * ((16 |n| + q) / (2 q)) without a division: Sm, Sp >= S0 give
// |n| <= q / 2 for both fits, so the quotient is 0 .. 4, the number of t = 1 .. 4 with
// 2 q t <= 16 |n| + q, i.e. (2 t - 1) q <= 16 |n|.
inline std::uint16_t SubpixelValue(bool parabola, int D, int dstar, int sm, int s0, int sp) {
  if (dstar <= 0 || dstar >= D - 1) return static_cast<std::uint16_t>(8 * dstar);
  const int n = sm - sp;
  const int q = parabola ? 2 * (sm + sp - 2 * s0) : 2 * (std::max(sm, sp) - s0);
  const int a16 = 16 * (n < 0 ? -n : n);
  const int mag = static_cast<int>(a16 >= q) + static_cast<int>(a16 >= 3 * q) +
                  static_cast<int>(a16 >= 5 * q) + static_cast<int>(a16 >= 7 * q);
  const int f = n < 0 ? -mag : mag;
  return static_cast<std::uint16_t>(8 * dstar + f);
}

// stage: row-setup
// kPlanes: census byte planes; kD: disparities (compile-time, so that the loops over d unroll and
// everything per pixel stays in registers); D8: u8 descriptor of the cost vectors, either twice
// the lanes of the u16 path vectors (split into two halves) or the same number of lanes.
template <int kPlanes, int kD, class D8>
HWY_NOINLINE void ProcessRowT(D8 d8, const Params& p, const Shared& sh, Scratch& s, int y) {
  const hn::ScalableTag<std::uint16_t> d16;
  using V = hn::Vec<decltype(d16)>;
  using V8 = hn::Vec<D8>;
  [[maybe_unused]] constexpr bool kSplit = hn::MaxLanes(D8()) == 2 * hn::MaxLanes(decltype(d16)());
  // Everything the loops need, in locals: stores through uint8_t pointers may alias anything, so
  // fields read through references would be reloaded after every store.
  const int W = p.width;
  const int H = p.height;
  constexpr int D = kD;
  // Compile-time lane counts (no scalable targets are compiled): with Lanes() GCC kept n16 as a
  // run-time value, so that d0 / n16 was a division in every pixel at D128 on AVX-512.
  constexpr int n16 = static_cast<int>(hn::MaxLanes(decltype(d16)()));
  constexpr int n8 = static_cast<int>(hn::MaxLanes(D8()));
  const std::size_t ss = p.slot_stride;
  const std::size_t lr_len = p.lr_len;
  const std::size_t sum_stride = p.sum_stride;
  const int p2 = p.p2;
  const int p2_edge = p.p2_edge;
  const int edge = p.edge_threshold;
  const int uniqueness = p.uniqueness;
  const int tolerance = p.lr_tolerance;
  const int rebase = p.rebase_threshold;
  const bool parabola = p.parabola;
  std::uint16_t* const path_b = sh.path_b;
  std::uint16_t* const path_c = sh.path_c;
  std::uint16_t* const path_e = sh.path_e;
  std::uint16_t* const min_b = sh.min_b;
  std::uint16_t* const min_c = sh.min_c;
  std::uint16_t* const min_e = sh.min_e;
  const std::uint16_t* const iota = sh.iota;
  const std::uint16_t* const iota_q = sh.iota_q;
  std::uint16_t* const path_a = s.path_a;
  std::uint16_t* const sums0 = s.sums;
  std::uint16_t* const batch_min = s.batch_min;
  std::uint16_t* const batch_arg = s.batch_arg;
  std::uint16_t* const lr_best0 = s.lr_best;
  std::uint16_t* const lr_arg0 = s.lr_arg;
  std::uint16_t* const winner = s.winner;
  std::uint16_t* const value = s.value;
  const std::uint8_t* const cl0 = s.census_left;
  const std::uint8_t* const cr0 = s.census_right;
  const std::size_t ps = p.plane_stride;
  const std::uint8_t* const row_here =
      sh.left + static_cast<std::size_t>(y + p.win_h / 2) * p.img_stride + p.win_w / 2;
  const std::uint8_t* const row_above = row_here - p.img_stride;

  CensusRow<false>(p, sh.left, y, s.census_left);
  CensusRow<true>(p, sh.right, y, s.census_right);
  const V vmax = hn::Set(d16, std::uint16_t{0xFFFF});
  for (std::size_t i = 0; i < kLrCopies * lr_len; i += static_cast<std::size_t>(n16)) {
    hn::StoreU(vmax, d16, lr_best0 + i);
  }

  // P2 of the four paths for every pixel of the row: lowered across an intensity edge of the
  // left image between p and its predecessor (A: x-1; B, C, E: x-1, x, x+1 of the row above).
  std::uint8_t* const p2_row = s.p2_row;
  {
    const hn::ScalableTag<std::uint8_t> du8;
    const int nu8 = static_cast<int>(hn::Lanes(du8));
    const auto vp2 = hn::Set(du8, static_cast<std::uint8_t>(p2));
    const auto vp2e = hn::Set(du8, static_cast<std::uint8_t>(p2_edge));
    const auto below = hn::Set(du8, static_cast<std::uint8_t>(edge > 0 ? edge - 1 : 0));
    const auto zero8 = hn::Zero(du8);
    for (int x = 0; x < W; x += nu8) {
      const auto here = hn::LoadU(du8, row_here + x);
      const std::uint8_t* const preds[4] = {row_here + x - 1, row_above + x - 1, row_above + x,
                                            row_above + x + 1};
      for (int r = 0; r < 4; ++r) {
        const auto q = hn::LoadU(du8, preds[r]);
        const auto step = hn::Or(hn::SaturatedSub(here, q), hn::SaturatedSub(q, here));
        // step >= E  <=>  step - (E - 1) > 0
        const auto is_edge = hn::Ne(hn::SaturatedSub(step, below), zero8);
        hn::StoreU(edge > 0 ? hn::IfThenElse(is_edge, vp2e, vp2) : vp2, du8, p2_row + r * ps + x);
      }
    }
  }
  for (int d0 = 0; d0 < D; d0 += n16) hn::StoreU(hn::Zero(d16), d16, path_a + d0);

  const V p1v = hn::Set(d16, static_cast<std::uint16_t>(p.p1));
  const V8 bits8 = hn::Set(d8, static_cast<std::uint8_t>(p.bits));
  const hn::RebindToSigned<D8> di8;
  const auto iota8 = hn::Iota(di8, 0);
  const std::atomic<int>* above =
      y > 0 ? &sh.progress[static_cast<std::size_t>(y - 1) * kProgressStride] : nullptr;
  std::atomic<int>& mine = sh.progress[static_cast<std::size_t>(y) * kProgressStride];
  std::uint16_t min_a = 0;
#if GLASSES_FAST_PATH_A_IN_REGISTERS
  constexpr bool kRegA = true;
  const LaneShifter<decltype(d16)> shifter;
#else
  constexpr bool kRegA = false;
#endif
  // kRegA: path A's values of the previous pixel, D / lanes vectors (zero before x = 0).
  constexpr int kVecA = kRegA ? static_cast<int>(kD / hn::MaxLanes(d16)) : 1;
  V prev_a[kVecA];
  // Path values of B, C, E stored as soon as they are computed (else one chunk late).
  constexpr bool kStoreNow = kRegA && kVecA > 2;
  for (int j = 0; j < kVecA; ++j) prev_a[j] = hn::Zero(d16);

  // stage: select
  // Select for pixels x0 .. x0+count-1 (count <= 4): winner, uniqueness, sub-pixel. Their
  // per-lane minima and first arguments of S are in batch_min / batch_arg, S in sums.
  auto select4 = [&](int x0, int count) HWY_ATTR {
    const int j0 = x0 % kSelectBatch;
    const std::uint16_t* const bm = batch_min + j0 * n16;
    const std::uint16_t* const ba = batch_arg + j0 * n16;
    const V a0 = hn::LoadU(d16, bm);
    const V a1 = hn::LoadU(d16, bm + n16);
    const V a2 = hn::LoadU(d16, bm + 2 * n16);
    const V a3 = hn::LoadU(d16, bm + 3 * n16);
    std::uint16_t smin[4], dstar[4], s2[4] = {0, 0, 0, 0};
    MinOf4(d16, a0, a1, a2, a3, smin);
    // The smallest d reaching the minimum: per lane the first d reaching the lane's minimum.
    MinOf4(d16, hn::IfThenElse(hn::Eq(a0, hn::Set(d16, smin[0])), hn::LoadU(d16, ba), vmax),
           hn::IfThenElse(hn::Eq(a1, hn::Set(d16, smin[1])), hn::LoadU(d16, ba + n16), vmax),
           hn::IfThenElse(hn::Eq(a2, hn::Set(d16, smin[2])), hn::LoadU(d16, ba + 2 * n16), vmax),
           hn::IfThenElse(hn::Eq(a3, hn::Set(d16, smin[3])), hn::LoadU(d16, ba + 3 * n16), vmax),
           dstar);
    if (uniqueness > 0) {
      // S2 = min over |d - d*| >= 2: hide the winner and its neighbours.
      const V three = hn::Set(d16, std::uint16_t{3});
      auto rival = [&](int k) HWY_ATTR {
        const V lo = hn::Set(d16, static_cast<std::uint16_t>(dstar[k] - 1));  // wraps: fine
        const std::uint16_t* row = sums0 + (j0 + k) * sum_stride;
        V m2 = vmax;
        for (int d0 = 0; d0 < D; d0 += n16) {
          const auto near = hn::Lt(hn::Sub(hn::LoadU(d16, iota + d0), lo), three);
          m2 = hn::Min(m2, hn::IfThenElse(near, vmax, hn::LoadU(d16, row + d0)));
        }
        return m2;
      };
      MinOf4(d16, rival(0), count > 1 ? rival(1) : vmax, count > 2 ? rival(2) : vmax,
             count > 3 ? rival(3) : vmax, s2);
    }
    for (int k = 0; k < count; ++k) {
      const std::uint16_t* row = sums0 + (j0 + k) * sum_stride;
      const int ds = dstar[k];
      const int s0 = smin[k];
      const int sm = ds > 0 ? row[ds - 1] : 0;
      const int sp = ds < D - 1 ? row[ds + 1] : 0;
      std::uint16_t v = SubpixelValue(parabola, D, ds, sm, s0, sp);
      if (uniqueness > 0 && 100 * s0 > (100 - uniqueness) * s2[k]) v = 0;
      winner[x0 + k] = static_cast<std::uint16_t>(ds);
      value[x0 + k] = v;
    }
  };
  // kWinnerKey: the same for pixels x0 .. x0+count-1 (count <= 8), whose per-lane minima of
  // S * 32 + chunk are in batch_min.
  auto select8 = [&](int x0, int count) HWY_ATTR {
    const int j0 = x0 % kSelectBatch;
    const std::uint16_t* const bm = batch_min + j0 * n16;
    HWY_ALIGN std::uint16_t kmin[8];
    HWY_ALIGN std::uint16_t dstar[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    HWY_ALIGN std::uint16_t s2[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    GLASSES_MCA_BEGIN("select8-reduce");
    MinOf8(d16, bm, kmin);
    GLASSES_MCA_END("select8-reduce");
    for (int k = 0; k < count; ++k) {
      GLASSES_MCA_BEGIN("select-winner");
      // The smallest d reaching the minimum: the smallest chunk (in the key), then the first lane.
      const std::intptr_t lane =
          hn::FindFirstTrue(d16, hn::Eq(hn::LoadU(d16, bm + k * n16), hn::Set(d16, kmin[k])));
      dstar[k] = static_cast<std::uint16_t>((kmin[k] & 31) * n16 + static_cast<int>(lane));
      GLASSES_MCA_END("select-winner");
    }
    if (uniqueness > 0) {
      const V three = hn::Set(d16, std::uint16_t{3});
      auto rival = [&](int k) HWY_ATTR {
        if (k >= count) return vmax;
        const V lo = hn::Set(d16, static_cast<std::uint16_t>(dstar[k] - 1));  // wraps: fine
        const std::uint16_t* row = sums0 + (j0 + k) * sum_stride;
        V m2 = vmax;
        for (int d0 = 0; d0 < D; d0 += n16) {
          const auto near = hn::Lt(hn::Sub(hn::LoadU(d16, iota + d0), lo), three);
          m2 = hn::Min(m2, hn::IfThenElse(near, vmax, hn::LoadU(d16, row + d0)));
        }
        return m2;
      };
      MinOf4(d16, rival(0), rival(1), rival(2), rival(3), s2);
      if (count > 4) MinOf4(d16, rival(4), rival(5), rival(6), rival(7), s2 + 4);
    }
#if GLASSES_FAST_GATHER
    {
      // stage: subpixel
      // SubpixelValue() for the 8 pixels at once, in i32 lanes: S(d* -+ 1) by gathers (32-bit
      // loads at any u16 element, the low half taken). Lanes >= count have d* = 0 and are not
      // stored; d* - 1 is clamped to 0 (unused at d* = 0), d* + 2 <= D < sum_stride.
      GLASSES_MCA_BEGIN("subpixel8");
      const hn::CappedTag<std::int32_t, 8> di;
      const hn::Rebind<std::uint16_t, decltype(di)> du;
      const auto zero = hn::Zero(di);
      const auto one = hn::Set(di, 1);
      const auto low16 = hn::Set(di, 0xFFFF);
      const auto ds = hn::PromoteTo(di, hn::Load(du, dstar));
      const auto s0 = hn::ShiftRight<5>(hn::PromoteTo(di, hn::Load(du, kmin)));
      const auto row = hn::Mul(hn::Iota(di, j0), hn::Set(di, static_cast<int>(sum_stride)));
      const std::int32_t* const base = reinterpret_cast<const std::int32_t*>(sums0);
      const auto sm =
          hn::And(hn::GatherOffset(di, base,
                                   hn::ShiftLeft<1>(hn::Add(row, hn::Max(hn::Sub(ds, one), zero)))),
                  low16);
      const auto sp = hn::And(
          hn::GatherOffset(di, base, hn::ShiftLeft<1>(hn::Add(row, hn::Add(ds, one)))), low16);
      const auto n = hn::Sub(sm, sp);
      const auto q = parabola ? hn::ShiftLeft<1>(hn::Sub(hn::Add(sm, sp), hn::ShiftLeft<1>(s0)))
                              : hn::ShiftLeft<1>(hn::Sub(hn::Max(sm, sp), s0));
      const auto a16 = hn::ShiftLeft<4>(hn::Abs(n));
      // -1 per t = 1 .. 4 with a16 >= (2t - 1) q, i.e. a16 > (2t - 1) q - 1.
      auto at_least = [&](decltype(q) tq) HWY_ATTR GLASSES_LAMBDA_INLINE {
        return hn::VecFromMask(di, hn::Gt(a16, hn::Sub(tq, one)));
      };
      const auto q2 = hn::ShiftLeft<1>(q);
      const auto neg_mag = hn::Add(hn::Add(at_least(q), at_least(hn::Add(q2, q))),
                                   hn::Add(at_least(hn::Add(hn::ShiftLeft<2>(q), q)),
                                           at_least(hn::Sub(hn::ShiftLeft<3>(q), q))));
      const auto f = hn::IfThenElse(hn::Lt(n, zero), neg_mag, hn::Neg(neg_mag));
      const auto ds8 = hn::ShiftLeft<3>(ds);
      const auto inside = hn::And(hn::Gt(ds, zero), hn::Lt(ds, hn::Set(di, D - 1)));
      auto v = hn::IfThenElse(inside, hn::Add(ds8, f), ds8);
      if (uniqueness > 0) {
        const auto rival = hn::PromoteTo(di, hn::Load(du, s2));
        v = hn::IfThenZeroElse(
            hn::Gt(hn::Mul(s0, hn::Set(di, 100)), hn::Mul(rival, hn::Set(di, 100 - uniqueness))),
            v);
      }
      if (count == 8) {
        hn::StoreU(hn::DemoteTo(du, v), du, value + x0);
        std::memcpy(winner + x0, dstar, sizeof(dstar));
      } else {
        HWY_ALIGN std::uint16_t vs[8];
        hn::Store(hn::DemoteTo(du, v), du, vs);
        std::memcpy(winner + x0, dstar, static_cast<std::size_t>(count) * sizeof(std::uint16_t));
        std::memcpy(value + x0, vs, static_cast<std::size_t>(count) * sizeof(std::uint16_t));
      }
      GLASSES_MCA_END("subpixel8");
      return;
    }
#endif
    for (int k = 0; k < count; ++k) {
      // stage: subpixel
      GLASSES_MCA_BEGIN("subpixel");
      const std::uint16_t* row = sums0 + (j0 + k) * sum_stride;
      const int ds = dstar[k];
      const int s0 = kmin[k] >> 5;
      const int sm = ds > 0 ? row[ds - 1] : 0;
      const int sp = ds < D - 1 ? row[ds + 1] : 0;
      std::uint16_t v = SubpixelValue(parabola, D, ds, sm, s0, sp);
      if (uniqueness > 0 && 100 * s0 > (100 - uniqueness) * s2[k]) v = 0;
      winner[x0 + k] = static_cast<std::uint16_t>(ds);
      value[x0 + k] = v;
      GLASSES_MCA_END("subpixel");
    }
  };
  // stage: pixel-fixed
  // Selection runs on batches of pixels after their aggregation, so that its chains of
  // reductions overlap each other instead of stalling the aggregation.
  auto select_batch = [&](int x0, int count) HWY_ATTR {
    if constexpr (kWinnerKey) {
      for (int i = 0; i < count; i += 8) select8(x0 + i, std::min(8, count - i));
    } else {
      for (int i = 0; i < count; i += 4) select4(x0 + i, std::min(4, count - i));
    }
  };

  for (int x = 0; x < W; ++x) {
    if (above != nullptr && x % kSyncChunk == 0) WaitFor(*above, std::min(x + kSyncChunk + 1, W));
    GLASSES_MCA_BEGIN("pixel-head");

    const std::size_t slot_b = static_cast<std::size_t>(x - y + H - 1);
    const std::size_t slot_c = static_cast<std::size_t>(x);
    const std::size_t slot_e = static_cast<std::size_t>(x + y);
    std::uint16_t* const wa = path_a;
    std::uint16_t* const wb = path_b + slot_b * ss;
    std::uint16_t* const wc = path_c + slot_c * ss;
    std::uint16_t* const we = path_e + slot_e * ss;
    // Predecessors outside the image read zeros (see clear_paths()): L = C, as the spec says.
    const std::uint16_t* const ra = wa;
    const std::uint16_t* const rb = wb;
    const std::uint16_t* const rc = wc;
    const std::uint16_t* const re = we;
    const int ma = min_a;
    const int mb = min_b[slot_b];
    const int mc = min_c[slot_c];
    const int me = min_e[slot_e];
    const int p2a = p2_row[x];
    const int p2b = p2_row[x + ps];
    const int p2c = p2_row[x + 2 * ps];
    const int p2e = p2_row[x + 3 * ps];
    const V pa2 = hn::Set(d16, static_cast<std::uint16_t>(ma + p2a));
    const V pb2 = hn::Set(d16, static_cast<std::uint16_t>(mb + p2b));
    const V pc2 = hn::Set(d16, static_cast<std::uint16_t>(mc + p2c));
    const V pe2 = hn::Set(d16, static_cast<std::uint16_t>(me + p2e));

    const int k = x % kSelectBatch;
    std::uint16_t* const sums = sums0 + k * sum_stride;
    const int copy = x % kLrCopies;
    std::uint16_t* const lr_best = lr_best0 + copy * lr_len + (W - 1 - x);
    const std::uint8_t* const rp = cr0 + static_cast<std::size_t>(W - 1 - x);
    const std::uint8_t* const left_codes = cl0 + x;

    V acc_a = vmax, acc_b = vmax, acc_c = vmax, acc_e = vmax, acc_s = vmax;
    V arg_s = vmax;  // !kWinnerKey, per lane: the first d reaching the lane's minimum
    // Left census code of pixel x, broadcast once per pixel.
    V8 lcode[kPlanes];
    for (int b = 0; b < kPlanes; ++b) lcode[b] = hn::Set(d8, left_codes[b * ps]);

    // kRebase: subtract the predecessors' minima (as the spec does) instead of carrying them.
    auto run = [&](auto rebase_tag) HWY_ATTR GLASSES_LAMBDA_INLINE {
      constexpr bool kRebase = decltype(rebase_tag)::value;
      if constexpr (!kRebase) GLASSES_MCA_BEGIN("d-sweep");
      const V voff = hn::Set(d16, static_cast<std::uint16_t>(kRebase ? 0 : ma + mb + mc + me));
      V pend_a = hn::Zero(d16), pend_b = pend_a, pend_c = pend_a, pend_e = pend_a;
#if GLASSES_FAST_PATH_A_IN_REGISTERS
      V a_lo = shifter.ones;  // the previous chunk's old prev_a vector (d-1 of lane 0)
      // B, C, E: the previous chunk's old values and this chunk's.
      V b_lo = shifter.ones, c_lo = shifter.ones, e_lo = shifter.ones;
      V b_cur = hn::Load(d16, rb), c_cur = hn::Load(d16, rc), e_cur = hn::Load(d16, re);
#endif
      auto chunk = [&](int d0, V c) HWY_ATTR GLASSES_LAMBDA_INLINE {
        // stage: path-A
        V la;
        if constexpr (kRegA) {
#if GLASSES_FAST_PATH_A_IN_REGISTERS
          const int j = d0 / n16;
          // prev_a[j - 1] already holds this pixel's values: its old ones are in a_lo.
          const V old = prev_a[j];
          const V lm = shifter.Pick(a_lo, shifter.up, old);
          const V lp = shifter.Pick(
              old, shifter.down, j + 1 < kVecA ? prev_a[j + 1 < kVecA ? j + 1 : j] : shifter.ones);
          a_lo = old;
          la = PathStepRegs(lm, old, lp, c, p1v, pa2);
#endif
        } else {
          la = PathStep(d16, ra + d0, c, p1v, pa2);
        }
#if GLASSES_FAST_PATH_A_IN_REGISTERS
        // B, C, E: aligned loads of whole vectors, the d-1 / d+1 neighbours by permutes (the
        // loads one element off would cross a cache line each, two load slots every time).
        const int jj = d0 / n16;
        auto step = [&](const std::uint16_t* r, V& lo, V& cur,
                        V m_p2) HWY_ATTR GLASSES_LAMBDA_INLINE {
          const V next = jj + 1 < kVecA ? hn::Load(d16, r + d0 + n16) : shifter.ones;
          const V l = PathStepRegs(shifter.Pick(lo, shifter.up, cur), cur,
                                   shifter.Pick(cur, shifter.down, next), c, p1v, m_p2);
          lo = cur;
          cur = next;
          return l;
        };
        // stage: path-B
        V lb = step(rb, b_lo, b_cur, pb2);
        // stage: path-C
        V lc = step(rc, c_lo, c_cur, pc2);
        // stage: path-E
        V le = step(re, e_lo, e_cur, pe2);
#else
        // stage: path-B
        V lb = PathStep(d16, rb + d0, c, p1v, pb2);
        // stage: path-C
        V lc = PathStep(d16, rc + d0, c, p1v, pc2);
        // stage: path-E
        V le = PathStep(d16, re + d0, c, p1v, pe2);
#endif
        // stage: path-store+min
        if constexpr (kRebase) {
          la = hn::Sub(la, hn::Set(d16, static_cast<std::uint16_t>(ma)));
          lb = hn::Sub(lb, hn::Set(d16, static_cast<std::uint16_t>(mb)));
          lc = hn::Sub(lc, hn::Set(d16, static_cast<std::uint16_t>(mc)));
          le = hn::Sub(le, hn::Set(d16, static_cast<std::uint16_t>(me)));
        }
        if constexpr (kStoreNow) {
          // This chunk's old values are in registers and no longer read: stored now, there are
          // fewer live vectors (D128 on AVX-512 spilled; at D64 the late store measured faster).
          prev_a[d0 / n16] = la;
          hn::Store(lb, d16, wb + d0);
          hn::Store(lc, d16, wc + d0);
          hn::Store(le, d16, we + d0);
        } else {
          // The previous chunk is stored only now: its last element was this chunk's d-1
          // neighbour.
          if (d0 > 0) {
            if constexpr (!kRegA) hn::StoreU(pend_a, d16, wa + d0 - n16);
            hn::StoreU(pend_b, d16, wb + d0 - n16);
            hn::StoreU(pend_c, d16, wc + d0 - n16);
            hn::StoreU(pend_e, d16, we + d0 - n16);
          }
          if constexpr (kRegA) {
            prev_a[d0 / n16] = la;
          } else {
            pend_a = la;
          }
          pend_b = lb;
          pend_c = lc;
          pend_e = le;
        }
        acc_a = hn::Min(acc_a, la);
        acc_b = hn::Min(acc_b, lb);
        acc_c = hn::Min(acc_c, lc);
        acc_e = hn::Min(acc_e, le);
        // stage: sum+winner
        V sum = hn::Add(hn::Add(la, lb), hn::Add(lc, le));
        if constexpr (!kRebase) sum = hn::Sub(sum, voff);
        hn::StoreU(sum, d16, sums + d0);
        const V sum32 = hn::ShiftLeft<5>(sum);
        if constexpr (kWinnerKey) {
          // Per lane: the minimum of S * 32 + chunk, i.e. smallest S, then its first chunk.
          acc_s = hn::Min(
              acc_s,
              d0 == 0 ? sum32 : hn::Or(sum32, hn::Set(d16, static_cast<std::uint16_t>(d0 / n16))));
        } else {
          const V dv = hn::LoadU(d16, iota + d0);
          arg_s = hn::IfThenElse(hn::Lt(sum, acc_s), dv, arg_s);
          acc_s = hn::Min(acc_s, sum);
        }
        // stage: lr
        // Right winner along the diagonal xr = x - d, as one u16 key S * 32 + (d >> 2): copy
        // x % 4 only sees d = x - xr of one residue mod 4, so the key orders by S, then by d.
        const V key = hn::Add(sum32, hn::LoadU(d16, iota_q + d0));
        hn::StoreU(hn::Min(key, hn::LoadU(d16, lr_best + d0)), d16, lr_best + d0);
      };
      // One vector of costs (n8 disparities from d0) and the path steps over them.
      auto costs_at = [&](int d0) HWY_ATTR GLASSES_LAMBDA_INLINE {
        // stage: cost
        // Costs: Hamming distance of the census codes, byte plane by byte plane.
        V8 cost = hn::Zero(d8);
        for (int b = 0; b < kPlanes; ++b) {
          cost = hn::Add(cost,
                         hn::PopulationCount(hn::Xor(hn::LoadU(d8, rp + b * ps + d0), lcode[b])));
        }
#if defined(GLASSES_MCA)
        // Static counts are of an interior pixel: the border branch below is left out.
        if (false) {
#else
        if (x < D - 1) {  // lanes with d > x have no right pixel: worst cost N
#endif
          const auto dv = hn::Add(iota8, hn::Set(di8, static_cast<std::int8_t>(d0)));
          const auto outside =
              hn::RebindMask(d8, hn::Gt(dv, hn::Set(di8, static_cast<std::int8_t>(x))));
          cost = hn::IfThenElse(outside, bits8, cost);
        }
        return cost;
      };
      auto paths_at = [&](int d0, V8 cost) HWY_ATTR GLASSES_LAMBDA_INLINE {
#if HWY_TARGET != HWY_SCALAR
        if constexpr (kSplit) {
          const hn::Half<D8> d8h;
          chunk(d0, hn::PromoteTo(d16, hn::LowerHalf(d8h, cost)));
          chunk(d0 + n16, hn::PromoteTo(d16, hn::UpperHalf(d8h, cost)));
        } else  // NOLINT(readability/braces)
#endif
        {
          chunk(d0, hn::PromoteTo(d16, cost));
        }
      };
      // stage: pixel-fixed
      // Unrolled at compile time (a fold over the steps), so that d0 is a constant in every
      // step and path A's prev_a[] stays in registers; a run-time loop (even one GCC unrolls
      // later) leaves the array on the stack, indexed (D128 on AVX-512 did so: 4 vectors).
      // Up to 4 steps, all costs first: the left code's kPlanes broadcasts are dead before the
      // path steps (GCC keeps the source order; D128 on AVX-512 and AVX2's 16 registers
      // spilled). With 8 steps (NEON D128) the costs would hold 8 vectors: interleaved there.
      constexpr int kSteps = kD / n8;
      if constexpr (HWY_TARGET != HWY_SCALAR && kSteps <= 4) {
        [&]<int... kI>(std::integer_sequence<int, kI...>) HWY_ATTR GLASSES_LAMBDA_INLINE {
          V8 costs[kSteps];
          ((costs[kI] = costs_at(kI * n8)), ...);
          (paths_at(kI * n8, costs[kI]), ...);
        }
        (std::make_integer_sequence<int, kSteps>());
      } else if constexpr (HWY_TARGET != HWY_SCALAR && kSteps <= 8) {
        [&]<int... kI>(std::integer_sequence<int, kI...>) HWY_ATTR GLASSES_LAMBDA_INLINE {
          (paths_at(kI * n8, costs_at(kI * n8)), ...);
        }
        (std::make_integer_sequence<int, kSteps>());
      } else {
        for (int d0 = 0; d0 < D; d0 += n8) paths_at(d0, costs_at(d0));
      }
      // stage: path-store+min
      if constexpr (!kStoreNow) {
        if constexpr (!kRegA) hn::StoreU(pend_a, d16, wa + D - n16);
        hn::StoreU(pend_b, d16, wb + D - n16);
        hn::StoreU(pend_c, d16, wc + D - n16);
        hn::StoreU(pend_e, d16, we + D - n16);
      }
      if constexpr (!kRebase) GLASSES_MCA_END("d-sweep");
    };
    GLASSES_MCA_END("pixel-head");
    // stage: pixel-fixed
    // (ma | mb | mc | me) >= max(ma, mb, mc, me): rebasing a little early is exact too.
    if ((ma | mb | mc | me) < rebase) {
      run(std::false_type());
    } else {
      run(std::true_type());
    }
    GLASSES_MCA_BEGIN("pixel-tail");
    // stage: path-store+min
    std::uint16_t mins[4];
    MinOf4(d16, acc_a, acc_b, acc_c, acc_e, mins);
    // stage: pixel-fixed
    min_a = mins[0];
    min_b[slot_b] = mins[1];
    min_c[slot_c] = mins[2];
    min_e[slot_e] = mins[3];
    if ((x + 1) % kSyncChunk == 0) {
      mine.store(x + 1, std::memory_order_release);
      mine.notify_all();
    }
    hn::StoreU(acc_s, d16, batch_min + k * n16);
    if constexpr (!kWinnerKey) hn::StoreU(arg_s, d16, batch_arg + k * n16);
    GLASSES_MCA_END("pixel-tail");
    if (k == kSelectBatch - 1 || x == W - 1) select_batch(x - k, k + 1);
  }
  mine.store(W, std::memory_order_release);
  mine.notify_all();

  // stage: lr
  std::uint16_t* out = sh.out + static_cast<std::size_t>(y) * sh.out_stride;
  if (tolerance < 0) {
    std::memcpy(out, value, static_cast<std::size_t>(W) * sizeof(std::uint16_t));
    return;
  }
  // Merge the copies of the right winners (smallest S, then smallest d) into lr_arg0[W-1-xr].
  static_assert(kLrCopies == 4, "the left-right keys hold d >> 2");
  const V thirty_one = hn::Set(d16, std::uint16_t{31});
  const V three = hn::Set(d16, std::uint16_t{3});
  for (int i = 0; i < W; i += n16) {
    GLASSES_MCA_BEGIN("lr-merge");
    V best_s = vmax;
    V best_d = vmax;
    for (int c = 0; c < kLrCopies; ++c) {
      const V key = hn::LoadU(d16, lr_best0 + c * lr_len + i);
      // Entry i is xr = W-1-i; copy c holds d = x - xr with x = c (mod 4).
      const V low = hn::And(hn::Add(hn::LoadU(d16, iota + 0),
                                    hn::Set(d16, static_cast<std::uint16_t>(i + c - W + 1))),
                            three);
      const V ds = hn::Or(hn::ShiftLeft<2>(hn::And(key, thirty_one)), low);
      const V ss2 = hn::ShiftRight<5>(key);
      const auto take =
          hn::Or(hn::Lt(ss2, best_s), hn::And(hn::Eq(ss2, best_s), hn::Lt(ds, best_d)));
      best_s = hn::IfThenElse(take, ss2, best_s);
      best_d = hn::IfThenElse(take, ds, best_d);
    }
    hn::StoreU(best_d, d16, lr_arg0 + i);
    GLASSES_MCA_END("lr-merge");
  }
  // Branch-free: for x - d* < 0 the index W-1-xr lies in the padding (< W + D), and is rejected.
  int x_lr = 0;
#if GLASSES_FAST_GATHER
  {
    // 8 pixels at once: dR(xr) by a gather (32-bit loads at u16 elements W-1-xr <= W+D-2, the
    // low half taken).
    const hn::CappedTag<std::int32_t, 8> di;
    const hn::Rebind<std::uint16_t, decltype(di)> du;
    const std::int32_t* const base = reinterpret_cast<const std::int32_t*>(lr_arg0);
    const auto low16 = hn::Set(di, 0xFFFF);
    const auto last = hn::Set(di, W - 1);
    const auto below = hn::Set(di, -1);
    const auto limit = hn::Set(di, tolerance + 1);
    for (; x_lr + 8 <= W; x_lr += 8) {
      GLASSES_MCA_BEGIN("lr-check8");
      const auto ds = hn::PromoteTo(di, hn::LoadU(du, winner + x_lr));
      const auto xr = hn::Sub(hn::Iota(di, x_lr), ds);
      const auto dr =
          hn::And(hn::GatherOffset(di, base, hn::ShiftLeft<1>(hn::Sub(last, xr))), low16);
      const auto ok = hn::And(hn::Gt(xr, below), hn::Lt(hn::Abs(hn::Sub(dr, ds)), limit));
      const auto v = hn::IfThenElseZero(ok, hn::PromoteTo(di, hn::LoadU(du, value + x_lr)));
      hn::StoreU(hn::DemoteTo(du, v), du, out + x_lr);
      GLASSES_MCA_END("lr-check8");
    }
  }
#endif
  for (int x = x_lr; x < W; ++x) {
#if !GLASSES_FAST_GATHER  // (there, only the last W % 8 pixels)
    GLASSES_MCA_BEGIN("lr-check");
#endif
    const int ds = winner[x];
    const int xr = x - ds;
    const int dr = lr_arg0[W - 1 - xr];
    const int diff = dr > ds ? dr - ds : ds - dr;
    out[x] = (xr >= 0 && diff <= tolerance) ? value[x] : std::uint16_t{0};
#if !GLASSES_FAST_GATHER
    GLASSES_MCA_END("lr-check");
#endif
  }
}

// stage: clear
void ClearPaths(const Params& p, const Shared& sh, std::size_t s0, std::size_t s1) {
  const hn::ScalableTag<std::uint16_t> d16;
  const std::size_t n16 = hn::Lanes(d16);
  const auto z = hn::Zero(d16);
  const std::size_t D = static_cast<std::size_t>(p.disparities);
  for (std::size_t i = s0; i < s1; ++i) {
    const bool c = i < static_cast<std::size_t>(p.width);
    for (std::size_t d0 = 0; d0 < D; d0 += n16) {
      hn::StoreU(z, d16, sh.path_b + i * p.slot_stride + d0);
      hn::StoreU(z, d16, sh.path_e + i * p.slot_stride + d0);
      if (c) hn::StoreU(z, d16, sh.path_c + i * p.slot_stride + d0);
    }
    sh.min_b[i] = 0;
    sh.min_e[i] = 0;
    if (c) sh.min_c[i] = 0;
  }
}

// stage: other
template <int kPlanes, int kD>
void ProcessRowP(const Params& p, const Shared& sh, Scratch& s, int y) {
  const hn::ScalableTag<std::uint16_t> d16;
  const hn::ScalableTag<std::uint8_t> d8;
  const hn::Rebind<std::uint8_t, decltype(d16)> d8h;
  using D8 = decltype(d8);
  using D16 = decltype(d16);
  if constexpr (hn::MaxLanes(D8()) == 2 * hn::MaxLanes(D16()) && kD % hn::MaxLanes(D8()) == 0) {
    ProcessRowT<kPlanes, kD>(d8, p, sh, s, y);
  } else {
    ProcessRowT<kPlanes, kD>(d8h, p, sh, s, y);
  }
}

template <int kPlanes>
void ProcessRowD(const Params& p, const Shared& sh, Scratch& s, int y) {
#if defined(GLASSES_MCA)
  ProcessRowP<kPlanes, GLASSES_MCA>(p, sh, s, y);
  return;
#endif
  switch (p.disparities) {
    case 32:
      ProcessRowP<kPlanes, 32>(p, sh, s, y);
      break;
    case 64:
      ProcessRowP<kPlanes, 64>(p, sh, s, y);
      break;
    default:
      ProcessRowP<kPlanes, 128>(p, sh, s, y);
      break;
  }
}

void ProcessRow(const Params& p, const Shared& sh, Scratch& s, int y) {
#if defined(GLASSES_MCA)
  ProcessRowD<8>(p, sh, s, y);
  return;
#endif
  switch (p.planes) {
    case 3:
      ProcessRowD<3>(p, sh, s, y);
      break;
    case 6:
      ProcessRowD<6>(p, sh, s, y);
      break;
    default:
      ProcessRowD<8>(p, sh, s, y);
      break;
  }
}

// ------------------------------------------------------------------------------------- median

// stage: median
template <class V>
HWY_INLINE void Sort2(V& a, V& b) {
  const V lo = hn::Min(a, b);
  b = hn::Max(a, b);
  a = lo;
}

inline void Sort2s(int& a, int& b) {
  const int lo = std::min(a, b);
  b = std::max(a, b);
  a = lo;
}

// The 19-exchange median-of-9 network (Paeth / Devillard opt_med9); returns p4.
template <class V, class S>
HWY_INLINE V Median9(V p0, V p1, V p2, V p3, V p4, V p5, V p6, V p7, V p8, S sort2) {
  sort2(p1, p2);
  sort2(p4, p5);
  sort2(p7, p8);
  sort2(p0, p1);
  sort2(p3, p4);
  sort2(p6, p7);
  sort2(p1, p2);
  sort2(p4, p5);
  sort2(p7, p8);
  sort2(p0, p3);
  sort2(p5, p8);
  sort2(p4, p7);
  sort2(p3, p6);
  sort2(p1, p4);
  sort2(p2, p5);
  sort2(p4, p7);
  sort2(p4, p2);
  sort2(p6, p4);
  sort2(p4, p2);
  return p4;
}

void MedianRows(const Params& p, const std::uint16_t* src, std::size_t src_stride,
                std::uint16_t* dst, std::size_t dst_stride, int y0, int y1) {
  const hn::ScalableTag<std::uint16_t> d16;
  using V = hn::Vec<decltype(d16)>;
  const int W = p.width;
  const int n16 = static_cast<int>(hn::Lanes(d16));
  const auto vsort = [](V& a, V& b) { Sort2(a, b); };
  for (int y = y0; y < y1; ++y) {
    const std::uint16_t* r1 = src + static_cast<std::size_t>(y) * src_stride;
    std::uint16_t* o = dst + static_cast<std::size_t>(y) * dst_stride;
    if (y == 0 || y == p.height - 1) {
      std::memcpy(o, r1, static_cast<std::size_t>(W) * sizeof(std::uint16_t));
      continue;
    }
    const std::uint16_t* r0 = r1 - src_stride;
    const std::uint16_t* r2 = r1 + src_stride;
    o[0] = r1[0];
    o[W - 1] = r1[W - 1];
    int x = 1;
    for (; x + n16 <= W - 1; x += n16) {
      GLASSES_MCA_BEGIN("median");
      const V m = Median9(
          hn::LoadU(d16, r0 + x - 1), hn::LoadU(d16, r0 + x), hn::LoadU(d16, r0 + x + 1),
          hn::LoadU(d16, r1 + x - 1), hn::LoadU(d16, r1 + x), hn::LoadU(d16, r1 + x + 1),
          hn::LoadU(d16, r2 + x - 1), hn::LoadU(d16, r2 + x), hn::LoadU(d16, r2 + x + 1), vsort);
      hn::StoreU(m, d16, o + x);
      GLASSES_MCA_END("median");
    }
    for (; x < W - 1; ++x) {
      o[x] =
          static_cast<std::uint16_t>(Median9<int>(r0[x - 1], r0[x], r0[x + 1], r1[x - 1], r1[x],
                                                  r1[x + 1], r2[x - 1], r2[x], r2[x + 1], Sort2s));
    }
  }
}

// stage: other
const char* TargetName() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace glasses::stereo::fast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include "glasses/stereo/simd_dispatch.hpp"

namespace glasses::stereo::fast {

HWY_EXPORT(ProcessRow);
HWY_EXPORT(MedianRows);
HWY_EXPORT(ClearPaths);
HWY_EXPORT(TargetName);

// stage: dispatch
// Each kernel through GLASSES_SIMD_DISPATCH (glasses/stereo/simd_dispatch.hpp): Highway's
// dynamic dispatch, and on armv7 the NEON code that Debian's libhwy does not report.

void process_row(const Params& p, const Shared& sh, Scratch& s, int y) {
  (*GLASSES_SIMD_DISPATCH(ProcessRow))(p, sh, s, y);
}

void median_rows(const Params& p, const std::uint16_t* src, std::size_t src_stride,
                 std::uint16_t* dst, std::size_t dst_stride, int y0, int y1) {
  (*GLASSES_SIMD_DISPATCH(MedianRows))(p, src, src_stride, dst, dst_stride, y0, y1);
}

void clear_paths(const Params& p, const Shared& sh, std::size_t s0, std::size_t s1) {
  (*GLASSES_SIMD_DISPATCH(ClearPaths))(p, sh, s0, s1);
}

const char* active_target_name() {
  return (*GLASSES_SIMD_DISPATCH(TargetName))();
}

std::vector<std::int64_t> compiled_targets() {
  return simd::dispatch_targets();
}

}  // namespace glasses::stereo::fast
#endif  // HWY_ONCE
