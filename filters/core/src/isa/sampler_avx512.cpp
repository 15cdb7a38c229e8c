// Pass 3 of the fusion's colouring (bilinear colour from each point's source camera) with AVX-512 and VBMI, all
// cameras in one pass.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "../sampler.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {

using isa::SamplerTables;

// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
constexpr int kSampleBlock = 128;  ///< points per block of sampleAllAvx512 (a multiple of 16)

/// One block of sampleAllAvx512 between its steps: per point the weights, the camera's channel count and the
/// addresses of the two 8-byte runs (8 readable dummy bytes for unsampled points; for C ≠ 0, see prepareBlock,
/// only the weights and at0); per 16 points the masks of the sampled and of the in-range points.
struct alignas(64) SampleBlock {
  float w00[kSampleBlock], w01[kSampleBlock], w10[kSampleBlock], w11[kSampleBlock];
  std::int32_t chans[kSampleBlock];
  std::int64_t at0[kSampleBlock], at1[kSampleBlock];
  __mmask16 sampled[kSampleBlock / 16], in_range[kSampleBlock / 16];
  int m = 0;  // points in the block (a multiple of 16 but for the last block)
};

/** \brief Step 2 of sampleAllAvx512 for the 16 points 16g … 16g + 15 of a block: run0[j] = the 8 bytes at
 * address blk.at0[j], run1[j] = those at blk.at1[j]. Scalar 8-byte loads rather than 64-bit
 * gathers (the gathers are slower on current AVX-512 cores). Inline, so that the loads interleave with the
 * vector work of the caller. GCC's SLP vectorizer assembles the runs of 8 points in a vector register (vmovq,
 * vpinsrq from memory, vinserti) and stores them at once, so colourGroup's 64-byte loads can be forwarded from
 * those stores. */
/// C ≠ 0 (see prepareBlock): blk.at1[j] is not stored, but blk.at0[j] + down.
template <int C>
inline void fetchGroup(const SampleBlock& blk, int g, std::int64_t down, std::uint64_t* run0, std::uint64_t* run1) {
  if (!blk.sampled[g]) return;
#pragma GCC unroll 16
  for (int j = 16 * g; j < 16 * g + 16; ++j) {
    std::memcpy(run0 + j, reinterpret_cast<const void*>(blk.at0[j]), 8);
    std::memcpy(run1 + j, reinterpret_cast<const void*>(C ? blk.at0[j] + down : blk.at1[j]), 8);
  }
}

/// Step 1 of sampleAllAvx512 for the points [b0, b0 + kSampleBlock) ∩ [0, n) (see there). C = 3 or 4: all
/// sampled cameras have C channels and the size and row step of cams[0] (their constants are broadcast, not
/// permuted, and only at0 is stored); C = 0: any 3- and 4-channel cameras.
template <int C>
TRICAM_TARGET_AVX512_VBMI void prepareBlock(const SamplerTables& t, const int* cams, int ncams,
                                            const float* const* cu, const float* const* cv, const std::uint8_t* src,
                                            std::size_t n, std::size_t b0, SampleBlock& blk) {
  const __m512i xmax_t = _mm512_load_si512(t.xmax), ymax_t = _mm512_load_si512(t.ymax);
  const __m512i step_t = _mm512_load_si512(t.step), chans_t = _mm512_load_si512(t.chans);
  const int c0 = cams[0];
  const __m512i xmax0 = _mm512_set1_epi32(t.xmax[c0]), ymax0 = _mm512_set1_epi32(t.ymax[c0]);
  const __m512i step0 = _mm512_set1_epi32(t.step[c0]), base0 = _mm512_set1_epi64(t.base[c0]);
  const __m512i base_t = _mm512_load_si512(t.base), down_t = _mm512_load_si512(t.down);
  const __m512i dummy = _mm512_set1_epi64(t.dummy);
  const __m128i sampled = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t.sampled));
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512i ones = _mm512_set1_epi32(1);
  blk.m = static_cast<int>(std::min<std::size_t>(kSampleBlock, n - b0));
  for (int j0 = 0; j0 < blk.m; j0 += 16) {
    const std::size_t i0 = b0 + static_cast<std::size_t>(j0);
    const std::size_t left = n - i0;
    const __mmask16 in_range = left >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << left) - 1);
    const __m128i s = _mm_maskz_loadu_epi8(in_range, src + i0);  // source ≤ 8, a valid pshufb index
    const __m128i sel = _mm_shuffle_epi8(sampled, s);
    const __mmask16 k = _mm_test_epi8_mask(sel, sel);
    blk.in_range[j0 / 16] = in_range;
    blk.sampled[j0 / 16] = k;
    if (!k) continue;  // fetchGroup and colourGroup look at nothing else
    __m512 u = _mm512_setzero_ps(), v = _mm512_setzero_ps();
    const __mmask16 k0 = _mm_mask_cmpeq_epi8_mask(k, s, _mm_set1_epi8(static_cast<char>(c0 + 1)));
    if (k0 == k) {  // all from the first camera: the usual case
      u = _mm512_maskz_loadu_ps(k, cu[c0] + i0);
      v = _mm512_maskz_loadu_ps(k, cv[c0] + i0);
    } else {
      for (int j = 0; j < ncams; ++j) {
        const int c = cams[j];
        const __mmask16 kc = _mm_mask_cmpeq_epi8_mask(k, s, _mm_set1_epi8(static_cast<char>(c + 1)));
        u = _mm512_mask_loadu_ps(u, kc, cu[c] + i0);
        v = _mm512_mask_loadu_ps(v, kc, cv[c] + i0);
      }
    }
    // Camera per lane (source − 1; lanes not in k get table entry 15 or 7, unused).
    const __m512i cam = _mm512_sub_epi32(_mm512_cvtepu8_epi32(s), ones);
    const __m512i x0 = _mm512_min_epi32(_mm512_cvttps_epi32(u), C ? xmax0 : _mm512_permutexvar_epi32(cam, xmax_t));
    const __m512i y0 = _mm512_min_epi32(_mm512_cvttps_epi32(v), C ? ymax0 : _mm512_permutexvar_epi32(cam, ymax_t));
    const __m512 fx = _mm512_sub_ps(u, _mm512_cvtepi32_ps(x0)), fy = _mm512_sub_ps(v, _mm512_cvtepi32_ps(y0));
    const __m512 gx = _mm512_sub_ps(one, fx), gy = _mm512_sub_ps(one, fy);
    _mm512_store_ps(blk.w00 + j0, _mm512_mul_ps(gx, gy));
    _mm512_store_ps(blk.w01 + j0, _mm512_mul_ps(fx, gy));
    _mm512_store_ps(blk.w10 + j0, _mm512_mul_ps(gx, fy));
    _mm512_store_ps(blk.w11 + j0, _mm512_mul_ps(fx, fy));
    if (C) {  // one address per point: row y0 + 1's run is t.down[c0] bytes on (fetchGroup adds it)
      const __m512i xc = C == 4 ? _mm512_slli_epi32(x0, 2) : _mm512_add_epi32(_mm512_add_epi32(x0, x0), x0);
      const __m512i off = _mm512_add_epi32(_mm512_mullo_epi32(y0, step0), xc);
      for (int h = 0; h < 2; ++h) {  // lanes 0..7, 8..15: 64-bit addresses
        const __m256i cam8 = h ? _mm512_extracti64x4_epi64(cam, 1) : _mm512_castsi512_si256(cam);
        const __m256i off8 = h ? _mm512_extracti64x4_epi64(off, 1) : _mm512_castsi512_si256(off);
        const auto k8 = static_cast<__mmask8>(h ? k >> 8 : k);
        const __m512i base = k0 == k ? base0 : _mm512_permutexvar_epi64(_mm512_cvtepu32_epi64(cam8), base_t);
        _mm512_store_si512(blk.at0 + j0 + 8 * h, _mm512_mask_add_epi64(dummy, k8, base, _mm512_cvtepi32_epi64(off8)));
      }
      continue;
    }
    const __m512i chans = _mm512_permutexvar_epi32(cam, chans_t);
    _mm512_store_si512(blk.chans + j0, chans);
    const __m512i off = _mm512_add_epi32(_mm512_mullo_epi32(y0, _mm512_permutexvar_epi32(cam, step_t)),
                                         _mm512_mullo_epi32(x0, chans));
    for (int h = 0; h < 2; ++h) {  // lanes 0..7, 8..15: 64-bit addresses
      const __m256i cam8 = h ? _mm512_extracti64x4_epi64(cam, 1) : _mm512_castsi512_si256(cam);
      const __m256i off8 = h ? _mm512_extracti64x4_epi64(off, 1) : _mm512_castsi512_si256(off);
      const __m512i cam64 = _mm512_cvtepu32_epi64(cam8);
      const auto k8 = static_cast<__mmask8>(h ? k >> 8 : k);
      const __m512i a0 = _mm512_add_epi64(_mm512_permutexvar_epi64(cam64, base_t), _mm512_cvtepi32_epi64(off8));
      const __m512i a1 = _mm512_add_epi64(a0, _mm512_permutexvar_epi64(cam64, down_t));
      const int j = j0 + 8 * h;
      _mm512_store_si512(blk.at0 + j, _mm512_mask_mov_epi64(dummy, k8, a0));
      _mm512_store_si512(blk.at1 + j, _mm512_mask_mov_epi64(dummy, k8, a1));
    }
  }
}

/// Step 3 of sampleAllAvx512 for the 16 points 16g … 16g + 15 of a block whose runs are in run0, run1 (see there).
/// C ≠ 0 (see prepareBlock): the byte positions are constants.
template <int C>
TRICAM_TARGET_AVX512_VBMI inline void colourGroup(const SampleBlock& blk, int g, const std::uint64_t* run0,
                                                  const std::uint64_t* run1, std::uint32_t* rgba) {
  const int j0 = 16 * g;
  const __mmask16 k = blk.sampled[g], in_range = blk.in_range[g];
  if (!k) {
    _mm512_mask_storeu_epi32(rgba + j0, in_range, _mm512_setzero_si512());
    return;
  }
  const __m512 half = _mm512_set1_ps(0.5f);
  const __m512i alpha = _mm512_set1_epi32(0xff00);  // R | 0xff00, shifted by 16: R and alpha 255
  const __m512i eight = _mm512_set1_epi32(8);
  // Byte k of lane j's run (runs of lanes 0..7 in the first table, 8..15 in the second): j·8 + k.
  const __m512i run = _mm512_set_epi32(120, 112, 104, 96, 88, 80, 72, 64, 56, 48, 40, 32, 24, 16, 8, 0);
  const __mmask64 low_bytes = 0x1111111111111111ull;  // byte 0 of each 32-bit lane, the others zeroed
  const __m512i r00 = _mm512_load_si512(run0 + j0), r01 = _mm512_load_si512(run0 + j0 + 8);
  const __m512i r10 = _mm512_load_si512(run1 + j0), r11 = _mm512_load_si512(run1 + j0 + 8);
  const __m512 w00 = _mm512_load_ps(blk.w00 + j0), w01 = _mm512_load_ps(blk.w01 + j0);
  const __m512 w10 = _mm512_load_ps(blk.w10 + j0), w11 = _mm512_load_ps(blk.w11 + j0);
  const __m512i chans = C ? _mm512_set1_epi32(C) : _mm512_load_si512(blk.chans + j0);
  // 8 − 2c: 2 or 0 bytes
  const __m512i early = C ? _mm512_set1_epi32(8 - 2 * C) : _mm512_sub_epi32(eight, _mm512_add_epi32(chans, chans));
  __m512i q[3];
  for (int ch = 0; ch < 3; ++ch) {  // B, G, R: bytes ch and c + ch of row y0's run, early more of row y0 + 1's
    const __m512i ia = _mm512_add_epi32(run, _mm512_set1_epi32(ch)), ib = _mm512_add_epi32(ia, chans);
    const __m512i id = _mm512_add_epi32(ia, early), ie = _mm512_add_epi32(ib, early);
    const __m512 a = _mm512_cvtepi32_ps(_mm512_maskz_permutex2var_epi8(low_bytes, r00, ia, r01));
    const __m512 b = _mm512_cvtepi32_ps(_mm512_maskz_permutex2var_epi8(low_bytes, r00, ib, r01));
    const __m512 d = _mm512_cvtepi32_ps(_mm512_maskz_permutex2var_epi8(low_bytes, r10, id, r11));
    const __m512 e = _mm512_cvtepi32_ps(_mm512_maskz_permutex2var_epi8(low_bytes, r10, ie, r11));
    __m512 acc = _mm512_mul_ps(w00, a);
    acc = _mm512_add_ps(acc, _mm512_mul_ps(w01, b));
    acc = _mm512_add_ps(acc, _mm512_mul_ps(w10, d));
    acc = _mm512_add_ps(acc, _mm512_mul_ps(w11, e));
    acc = _mm512_add_ps(acc, half);
    q[ch] = _mm512_cvttps_epi32(acc);  // in [0, 255]: the weights sum to 1 within a few ulp
  }
  // B → bits 0..7, G → 8..15, R → 16..23, alpha 255 → 24..31; 0 for the points not sampled here.
  const __m512i out = _mm512_maskz_ternarylogic_epi32(k, q[0], _mm512_slli_epi32(q[1], 8),
                                                      _mm512_slli_epi32(_mm512_or_si512(q[2], alpha), 16), 0xfe);
  _mm512_mask_storeu_epi32(rgba + j0, in_range, out);
}

/** \brief Pass 3 with AVX-512 for all cameras at once: rgba[i] = sampleBilinearScalar(img[c], u_c[i], v_c[i])
 * for every i whose source src[i] = c + 1 names a camera with t.sampled[src[i]] set; 0 for every other i (the
 * caller then samples the points of the remaining cameras, if any).
 *
 * Each point is sampled once, from its own camera: its u, v are loaded under the mask of its source, and
 * lane permutes pick that camera's constants out of `t` — unless C ≠ 0: then all sampled cameras have C
 * channels and the size and row step of cams[0] (identical cameras, the usual rig), the constants are
 * broadcast and the permute indices of step 3 are constants. The same float operations as the reference, in
 * the same order, one point per lane and one channel at a time. Blocks of kSampleBlock points, in three steps:
 *  1. (prepareBlock; vector, 16 points at a time) the weights as in the reference: x0 = min(⌊u⌋, w − 2),
 *     fx = u − x0, w00 = (1 − fx)(1 − fy), …; and the addresses of the two 8-byte runs that hold the four
 *     neighbours, pixels x0 and x0 + 1 of rows y0 and y0 + 1 (for C ≠ 0 only row y0's: row y0 + 1's is
 *     t.down bytes on). Neither run reads a byte outside the image:
 *     row y0's [y0·step + x0·c, +8) ends at most 2 bytes into row y0 + 1; for 3 channels row y0 + 1's run
 *     starts 2 bytes early, so it ends with pixel x0 + 1's last byte even at the image's last pixel (and,
 *     row y0 + 1 being ≥ 1, never starts before the buffer); 4 channels need no such offset.
 *  2. (fetchGroup) the 2 loads of 8 bytes per point (scalar loads rather than vpgatherqq).
 *  3. (colourGroup; vector) vpermt2b (VBMI), zero-masked to the low byte of each 32-bit lane, spreads
 *     channel k of pixel x0 (byte k of row y0's run, 8 − 2c + k of row y0 + 1's) and of pixel x0 + 1 (c more)
 *     of 16 points into 16 lanes, which are converted to float; then w00·a + w01·b + w10·d + w11·e + 0.5 per
 *     channel, truncated, packed as 0xffRRGGBB.
 * Step 1 runs for block b + 1 before steps 2 and 3 of block b; within a block, step 2 of group g + 1 (16
 * points) is issued before step 3 of group g (and step 2 of the next block's first group before the last
 * group's step 3), so that the loads overlap the vector work of step 3.
 *
 * The pixel runs are fetched with scalar loads, not as byte windows of whole colour-row segments permuted
 * into place: the loads run on the load ports beside the vector work, which is the bottleneck here.
 * Needs t filled by the caller for every camera it marks sampled (see isa::vectorSampling). */
template <int C>
TRICAM_TARGET_AVX512_VBMI void sampleAllAvx512(const SamplerTables& t, const int* cams, int ncams,
                                               const float* const* cu, const float* const* cv,
                                               const std::uint8_t* src, std::size_t n, std::uint32_t* rgba) {
  SampleBlock blk[2];
  alignas(64) std::uint64_t run0[2][kSampleBlock], run1[2][kSampleBlock];
  if (n == 0) return;
  const std::size_t K = kSampleBlock;
  const std::int64_t down = t.down[cams[0]];
  prepareBlock<C>(t, cams, ncams, cu, cv, src, n, 0, blk[0]);
  fetchGroup<C>(blk[0], 0, down, run0[0], run1[0]);
  for (std::size_t b0 = 0, b = 0; b0 < n; b0 += K, ++b) {
    const int p = static_cast<int>(b & 1);
    const SampleBlock& cur = blk[p];
    SampleBlock& next = blk[p ^ 1];
    const bool more = b0 + K < n;
    if (more) prepareBlock<C>(t, cams, ncams, cu, cv, src, n, b0 + K, next);
    const int groups = (cur.m + 15) / 16;
    for (int g = 0; g < groups; ++g) {
      // The loads of the next group are issued before the colours of this one: they overlap.
      if (g + 1 < groups)
        fetchGroup<C>(cur, g + 1, down, run0[p], run1[p]);
      else if (more)
        fetchGroup<C>(next, 0, down, run0[p ^ 1], run1[p ^ 1]);
      colourGroup<C>(cur, g, run0[p], run1[p], rgba + b0);
    }
  }
}
#pragma GCC diagnostic pop

bool sampleAvx512(int uniform_channels, const SamplerTables& t, const int* cams, int ncams, const float* const* cu,
                  const float* const* cv, const std::uint8_t* src, std::size_t n, std::uint32_t* rgba) {
  if (uniform_channels == 3)
    sampleAllAvx512<3>(t, cams, ncams, cu, cv, src, n, rgba);
  else if (uniform_channels == 4)
    sampleAllAvx512<4>(t, cams, ncams, cu, cv, src, n, rgba);
  else
    sampleAllAvx512<0>(t, cams, ncams, cu, cv, src, n, rgba);
  return true;
}

}  // namespace

namespace isa {
void addSamplerAvx512Vbmi(Kernels& k) { k.sample_all = sampleAvx512; }
}  // namespace isa
}  // namespace tricam
#endif
