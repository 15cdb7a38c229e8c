#include <tricam/fusion.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "bilinear_impl.h"

namespace tricam {

CompensationPolicy parseCompensationPolicy(const std::string& name) {
  if (name == "primary") return CompensationPolicy::kPrimary;
  if (name == "most-direct" || name == "most_direct") return CompensationPolicy::kMostDirect;
  throw std::invalid_argument("unknown compensation policy '" + name + "': expected primary or most-direct");
}

const char* toString(CompensationPolicy p) { return p == CompensationPolicy::kPrimary ? "primary" : "most-direct"; }

Fuser::Fuser(const Rig& rig, const FusionOptions& options) : rig_(rig) {
  rig_.validate("rig");
  if (rig_.cameras.size() > 8) throw ConfigError("rig: cameras: at most 8 colour cameras are supported");
  n_ = static_cast<std::size_t>(rig_.tof.width) * rig_.tof.height;
  rays_ = RayTable(rig_.tof);
  for (const ColorCamera& cc : rig_.cameras) cams_.emplace_back(cc.model, cc.pose, rig_.tof.fx);
  nx_.resize(n_);
  ny_.resize(n_);
  nz_.resize(n_);
  setOptions(options);
}

void Fuser::setOptions(const FusionOptions& options) {
  validate(options.occlusion);
  const int nc = static_cast<int>(rig_.cameras.size());
  std::vector<int> order;
  if (options.priority.empty()) {
    for (int c = 0; c < nc; ++c) order.push_back(c);
  } else {
    for (int c : options.priority) {
      if (c < 0 || c >= nc)
        throw std::invalid_argument("fusion options: priority names camera " + std::to_string(c) + ", the rig has " +
                                    std::to_string(nc));
      order.push_back(c);
    }
  }
  if (!options.use_camera.empty()) {
    if (options.use_camera.size() != static_cast<std::size_t>(nc))
      throw std::invalid_argument("fusion options: use_camera has " + std::to_string(options.use_camera.size()) +
                                  " entries, the rig has " + std::to_string(nc) + " cameras");
    std::vector<int> kept;
    for (int c : order)
      if (options.use_camera[c]) kept.push_back(c);
    order.swap(kept);
  }
  if (options.band_rows < 0)
    throw std::invalid_argument("fusion options: band_rows is " + std::to_string(options.band_rows) +
                                "; expected 0 (automatic) or a number of rows");
  options_ = options;
  order_ = order;
  band_rows_ = bandRows(rig_.tof.height);
  for (CameraVisibility& cam : cams_) cam.reserve(n_, options_.occlusion);
}

void Fuser::allocate(FusedFrame& out) const {
  out.rgba.assign(n_, 0);
  out.visible.assign(n_, 0);
  out.occluded.assign(n_, 0);
  out.source.assign(n_, 0);
}

void Fuser::checkInputs(const XyzView& xyz, const std::vector<ImageView>& images) const {
  if (xyz.width != rig_.tof.width || xyz.height != rig_.tof.height)
    throw ConfigError("ToF frame is " + std::to_string(xyz.width) + "x" + std::to_string(xyz.height) +
                      " but the calibration of '" + rig_.tof_name + "' expects " + std::to_string(rig_.tof.width) +
                      "x" + std::to_string(rig_.tof.height));
  if (images.size() != cams_.size())
    throw ConfigError("got " + std::to_string(images.size()) + " colour images, the rig has " +
                      std::to_string(cams_.size()) + " cameras");
  for (std::size_t c = 0; c < images.size(); ++c) {
    const ImageView& im = images[c];
    if (!im.data) continue;
    const CameraModel& m = rig_.cameras[c].model;
    if (im.width != m.width || im.height != m.height)
      throw ConfigError("colour image of camera '" + rig_.cameras[c].name + "' is " + std::to_string(im.width) + "x" +
                        std::to_string(im.height) + " but its calibration expects " + std::to_string(m.width) + "x" +
                        std::to_string(m.height));
    if (im.channels != 1 && im.channels != 3 && im.channels != 4)
      throw ConfigError("colour image of camera '" + rig_.cameras[c].name + "' has " + std::to_string(im.channels) +
                        " channels; expected 1, 3 (BGR) or 4 (BGRA)");
    if (im.step < static_cast<std::size_t>(im.width) * im.channels)
      throw ConfigError("colour image of camera '" + rig_.cameras[c].name + "' has a row step shorter than a row");
  }
}

void Fuser::computeNormals(const XyzView& xyz) {
  const int w = xyz.width, h = xyz.height;
  const std::ptrdiff_t s = xyz.stride;
  auto P = [&](int r, int c, float o[3]) {
    const std::ptrdiff_t k = (static_cast<std::ptrdiff_t>(r) * w + c) * s;
    o[0] = xyz.x[k];
    o[1] = xyz.y[k];
    o[2] = xyz.z[k];
    return std::isfinite(o[2]) && o[2] > 0.0f;
  };
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      float a[3], b[3], d[3], e[3];
      const bool ok = c > 0 && c + 1 < w && r > 0 && r + 1 < h && P(r, c - 1, a) && P(r, c + 1, b) &&
                      P(r - 1, c, d) && P(r + 1, c, e);
      if (!ok) {
        nx_[i] = ny_[i] = nz_[i] = 0.0f;
        continue;
      }
      const float gx[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const float gy[3] = {e[0] - d[0], e[1] - d[1], e[2] - d[2]};
      float n[3] = {gx[1] * gy[2] - gx[2] * gy[1], gx[2] * gy[0] - gx[0] * gy[2], gx[0] * gy[1] - gx[1] * gy[0]};
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const float il = len > 0.0f ? 1.0f / len : 0.0f;
      nx_[i] = n[0] * il;
      ny_[i] = n[1] * il;
      nz_[i] = n[2] * il;
    }
}

namespace {

#if defined(__x86_64__) && defined(__GNUC__)
#define TRICAM_TARGET_AVX512_VBMI \
  __attribute__((target("avx2,avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi,prefer-vector-width=512")))

/// Per-camera constants of sampleAllAvx512, indexed by camera number c (its points have source c + 1);
/// the kernel picks each point's entries with lane permutes, so all cameras share one pass.
struct alignas(64) SamplerTables {
  std::int32_t xmax[16] = {}, ymax[16] = {};  // width − 2, height − 2
  std::int32_t step[16] = {}, chans[16] = {};
  std::int64_t base[8] = {};   // address of the image's first byte
  std::int64_t down[8] = {};   // from a point's row-y0 run to its row-(y0 + 1) run: step − early
  std::uint8_t sampled[16] = {};  // by source: 1 = the kernel colours these points (index 0: uncoloured)
  std::int64_t dummy = 0;         // address of 8 readable bytes, fetched for the lanes that sample nothing
};

/// True when sampleAllAvx512 may sample this image: 3 or 4 channels, at least 2 × 2 pixels, and byte offsets
/// (up to the last row's start plus a row) that fit in int32.
bool avx512Sampling(const ImageView& img) {
  if (!img.data || (img.channels != 3 && img.channels != 4) || img.width < 2 || img.height < 2) return false;
  return static_cast<double>(img.step) * img.height + 8.0 < 2147483647.0;
}

/// True when the CPU (and TRICAM_SIMD) allow sampleAllAvx512: AVX-512 F/VL/BW/DQ and VBMI.
bool avx512SamplerAvailable() {
  static const bool ok = detail::simdLevel() >= 2 && __builtin_cpu_supports("avx512vbmi");
  return ok;
}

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
 * address blk.at0[j], run1[j] = those at blk.at1[j]. 8-byte loads: on Zen 4 they beat 64-bit gathers. Inline,
 * so that the loads interleave with the vector work of the caller. GCC's SLP vectorizer assembles the runs of
 * 8 points in a vector register (vmovq, vpinsrq from memory, vinserti) and stores them at once; that measured
 * better than forcing them through general-purpose registers (8-byte stores; colourGroup's 64-byte loads then
 * cannot be forwarded from the stores): sampler share of BM_Fuse 29-30 % against 32-33 %. */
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

// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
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
 *  2. (fetchGroup) the 2 loads of 8 bytes per point (on Zen 4, faster than vpgatherqq).
 *  3. (colourGroup; vector) vpermt2b (VBMI), zero-masked to the low byte of each 32-bit lane, spreads
 *     channel k of pixel x0 (byte k of row y0's run, 8 − 2c + k of row y0 + 1's) and of pixel x0 + 1 (c more)
 *     of 16 points into 16 lanes, which are converted to float; then w00·a + w01·b + w10·d + w11·e + 0.5 per
 *     channel, truncated, packed as 0xffRRGGBB.
 * Step 1 runs for block b + 1 before steps 2 and 3 of block b; within a block, step 2 of group g + 1 (16
 * points) is issued before step 3 of group g (and step 2 of the next block's first group before the last
 * group's step 3), so that the loads overlap the vector work of step 3.
 *
 * Tried and dropped (BM_Fuse/176x144 on the EPYC VM: ~150 us against ~120 us for this path): fetching, per
 * group of 16 points of one camera on one colour row, two 128-byte windows (one per 8 points) of rows y0 and
 * y0 + 1 (8 × 64-byte loads) and picking the bytes with two vpermt2b per channel and neighbour, instead of the
 * 32 scalar loads. Only ~30 % of the groups qualify (their 16 points span ~70 pixels, and the colour rows are
 * slanted and curved in the ToF view, so about half of the groups straddle two rows; ~20 % mix both cameras),
 * and forced on every group (wrong colours) it was still slower, ~127 us even with all windows in L1: it
 * moves the loads' work onto the vector ports, the bottleneck here, while the scalar loads run beside them.
 * Needs t filled by the caller for every camera it marks sampled (see avx512Sampling). */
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
/// One group of 8 points of sampleAllAvx2 between its steps: weights (in step 3's lane order), the 8-byte runs
/// of rows y0 and y0 + 1 (points 0–3 and 4–7), which points are sampled, and how many are in range.
struct Avx2Group {
  __m256 w00, w01, w10, w11;
  __m256i r0a, r0b, r1a, r1b;
  unsigned sampled;
  int m;
};

/// Steps 1 and 2 of sampleAllAvx2 for points i0 … i0 + 7 (see there).
template <int C>
__attribute__((target("avx2"), always_inline)) inline void fetchAvx2(const SamplerTables& t, int c0,
                                                                     const float* const* cu, const float* const* cv,
                                                                     const std::uint8_t* src, std::size_t n,
                                                                     std::size_t i0, Avx2Group& g) {
  const __m256i order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const __m256 one = _mm256_set1_ps(1.0f);
  g.m = static_cast<int>(std::min<std::size_t>(8, n - i0));
  std::uint64_t s8 = 0;  // the sources of the 8 points (0 past the end)
  if (g.m == 8)
    std::memcpy(&s8, src + i0, 8);  // (a constant size: one load, not a library call)
  else
    std::memcpy(&s8, src + i0, static_cast<std::size_t>(g.m));
  const std::uint8_t* base[8];
  unsigned sampled = 0;
  __m256 u, v;
  const std::uint64_t first = s8 & 0xff;
  if (g.m == 8 && first != 0 && t.sampled[first] && s8 == first * 0x0101010101010101ull) {  // one camera: usual
    const int c = static_cast<int>(first) - 1;
    u = _mm256_loadu_ps(cu[c] + i0);
    v = _mm256_loadu_ps(cv[c] + i0);
    for (int j = 0; j < 8; ++j) base[j] = reinterpret_cast<const std::uint8_t*>(t.base[c]);
    sampled = 0xff;
  } else {
    float us[8], vs[8];
    for (int j = 0; j < 8; ++j) {
      const int s = static_cast<int>((s8 >> (8 * j)) & 0xff);  // source ≤ 8
      us[j] = vs[j] = 0.0f;
      base[j] = reinterpret_cast<const std::uint8_t*>(t.dummy);
      if (s != 0 && t.sampled[s]) {
        us[j] = cu[s - 1][i0 + j];
        vs[j] = cv[s - 1][i0 + j];
        base[j] = reinterpret_cast<const std::uint8_t*>(t.base[s - 1]);
        sampled |= 1u << j;
      }
    }
    u = _mm256_setr_ps(us[0], us[1], us[2], us[3], us[4], us[5], us[6], us[7]);
    v = _mm256_setr_ps(vs[0], vs[1], vs[2], vs[3], vs[4], vs[5], vs[6], vs[7]);
  }
  g.sampled = sampled;
  const __m256i x0 = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(t.xmax[c0]));
  const __m256i y0 = _mm256_min_epi32(_mm256_cvttps_epi32(v), _mm256_set1_epi32(t.ymax[c0]));
  const __m256i xc = C == 4 ? _mm256_slli_epi32(x0, 2) : _mm256_add_epi32(_mm256_add_epi32(x0, x0), x0);
  alignas(32) std::int32_t off[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(off),
                     _mm256_add_epi32(_mm256_mullo_epi32(y0, _mm256_set1_epi32(t.step[c0])), xc));
  const std::uint8_t* p[8];
  for (int j = 0; j < 8; ++j) p[j] = base[j] + off[j];
  const std::int64_t down = t.down[c0];
  auto load8 = [](const std::uint8_t* a) {
    long long r;
    std::memcpy(&r, a, 8);
    return r;
  };
  // The runs straight into vector registers (through memory, 8-byte stores could not be forwarded to the
  // 32-byte loads).
  g.r0a = _mm256_setr_epi64x(load8(p[0]), load8(p[1]), load8(p[2]), load8(p[3]));
  g.r0b = _mm256_setr_epi64x(load8(p[4]), load8(p[5]), load8(p[6]), load8(p[7]));
  g.r1a = _mm256_setr_epi64x(load8(p[0] + down), load8(p[1] + down), load8(p[2] + down), load8(p[3] + down));
  g.r1b = _mm256_setr_epi64x(load8(p[4] + down), load8(p[5] + down), load8(p[6] + down), load8(p[7] + down));
  // Weights as in the reference, in the lane order of step 3.
  const __m256 fx = _mm256_permutevar8x32_ps(_mm256_sub_ps(u, _mm256_cvtepi32_ps(x0)), order);
  const __m256 fy = _mm256_permutevar8x32_ps(_mm256_sub_ps(v, _mm256_cvtepi32_ps(y0)), order);
  const __m256 gx = _mm256_sub_ps(one, fx), gy = _mm256_sub_ps(one, fy);
  g.w00 = _mm256_mul_ps(gx, gy);
  g.w01 = _mm256_mul_ps(fx, gy);
  g.w10 = _mm256_mul_ps(gx, fy);
  g.w11 = _mm256_mul_ps(fx, fy);
}

/// Step 3 of sampleAllAvx2: the colours of a group, written to rgba[0 … g.m − 1] (0 for unsampled points).
__attribute__((target("avx2"), always_inline)) inline void colourAvx2(const Avx2Group& g, const __m256i* pick0,
                                                                      const __m256i* pick1, std::uint32_t* rgba) {
  if (g.sampled == 0) {
    for (int j = 0; j < g.m; ++j) rgba[j] = 0;
    return;
  }
  const __m256i order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  const __m256 half = _mm256_set1_ps(0.5f);
  __m256i q[3];
  for (int ch = 0; ch < 3; ++ch) {  // B, G, R
    const __m256i s0a = _mm256_shuffle_epi8(g.r0a, pick0[ch]), s0b = _mm256_shuffle_epi8(g.r0b, pick0[ch]);
    const __m256i s1a = _mm256_shuffle_epi8(g.r1a, pick1[ch]), s1b = _mm256_shuffle_epi8(g.r1b, pick1[ch]);
    const __m256 a = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(s0a, s0b));
    const __m256 b = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(s0a, s0b));
    const __m256 d = _mm256_cvtepi32_ps(_mm256_unpacklo_epi64(s1a, s1b));
    const __m256 e = _mm256_cvtepi32_ps(_mm256_unpackhi_epi64(s1a, s1b));
    __m256 acc = _mm256_mul_ps(g.w00, a);
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w01, b));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w10, d));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(g.w11, e));
    q[ch] = _mm256_cvttps_epi32(_mm256_add_ps(acc, half));  // in [0, 255]
  }
  __m256i out = _mm256_or_si256(_mm256_or_si256(q[0], _mm256_slli_epi32(q[1], 8)),
                                _mm256_or_si256(_mm256_slli_epi32(q[2], 16),
                                                _mm256_set1_epi32(static_cast<int>(0xff000000u))));
  out = _mm256_permutevar8x32_epi32(out, order);  // back to point order
  const __m256i keep =
      _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(g.sampled)), lane_bit), lane_bit);
  out = _mm256_and_si256(out, keep);
  if (g.m == 8) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rgba), out);
  } else {
    alignas(32) std::uint32_t col[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(col), out);
    for (int j = 0; j < g.m; ++j) rgba[j] = col[j];
  }
}

/** \brief Pass 3 with AVX2 for identical 3- or 4-channel cameras (size, row step and channels of camera c0;
 * t filled as for sampleAllAvx512): rgba[i] = sampleBilinearScalar(img[c], u_c[i], v_c[i]) for every i whose
 * source src[i] = c + 1 has t.sampled[src[i]] set, 0 for every other i. 8 points at a time, the same float
 * operations as the reference in the same order, one point per lane:
 *  1. per point (scalar) its camera's u, v and image (u = v = 0 and 8 readable bytes for unsampled points);
 *     x0 = min(⌊u⌋, w − 2), y0 likewise, the byte offset y0·step + C·x0 and the weights (vector);
 *  2. the two 8-byte runs per point, rows y0 and y0 + 1, as in sampleAllAvx512 (row y0 + 1's starts 8 − 2C
 *     bytes early, so neither leaves the image);
 *  3. vpshufb picks channel k of pixels x0 and x0 + 1 of two points per 128-bit lane; unpacking the results of
 *     points 0–3 and 4–7 leaves the points in lane order 0, 1, 4, 5, 2, 3, 6, 7, so the weights are permuted to
 *     that order, and the packed colours back (the permutation is its own inverse).
 * Steps 1 and 2 of the next group are issued before step 3 of this one, so that its loads overlap the maths. */
template <int C>
__attribute__((target("avx2"))) void sampleAllAvx2(const SamplerTables& t, int c0, const float* const* cu,
                                                   const float* const* cv, const std::uint8_t* src, std::size_t n,
                                                   std::uint32_t* rgba) {
  static_assert(C == 3 || C == 4, "3 or 4 channels");
  constexpr int kEarly = 8 - 2 * C;  // where pixel x0 starts in row y0 + 1's run
  // Per 128-bit lane (the runs of points 2L in bytes 0..7 and 2L + 1 in bytes 8..15): byte a of both, then
  // byte b of both, each zero-extended to 32 bits.
  alignas(32) std::int8_t controls[6][32];
  for (int ch = 0; ch < 3; ++ch)
    for (int r = 0; r < 2; ++r) {
      const int a = (r ? kEarly : 0) + ch, b = a + C;
      std::int8_t* k = controls[2 * ch + r];
      for (int i = 0; i < 32; ++i) k[i] = -1;
      for (int l = 0; l < 2; ++l) {
        k[16 * l] = static_cast<std::int8_t>(a);
        k[16 * l + 4] = static_cast<std::int8_t>(8 + a);
        k[16 * l + 8] = static_cast<std::int8_t>(b);
        k[16 * l + 12] = static_cast<std::int8_t>(8 + b);
      }
    }
  __m256i pick0[3], pick1[3];
  for (int ch = 0; ch < 3; ++ch) {
    pick0[ch] = _mm256_load_si256(reinterpret_cast<const __m256i*>(controls[2 * ch]));
    pick1[ch] = _mm256_load_si256(reinterpret_cast<const __m256i*>(controls[2 * ch + 1]));
  }
  if (n == 0) return;
  Avx2Group g[2];
  fetchAvx2<C>(t, c0, cu, cv, src, n, 0, g[0]);
  for (std::size_t i0 = 0, k = 0; i0 < n; i0 += 8, k ^= 1) {
    if (i0 + 8 < n) fetchAvx2<C>(t, c0, cu, cv, src, n, i0 + 8, g[k ^ 1]);
    colourAvx2(g[k], pick0, pick1, rgba + i0);
  }
}

#pragma GCC diagnostic pop
#endif

/// What the status passes of Fuser::colourRange need for one frame.
struct StatusPassPlan {
  const std::uint8_t* status[8] = {};  ///< per camera, from the band's first point; null: no image this frame
  int ncams = 0;
  int select[8] = {};  ///< cameras that may colour, in the order their selects apply (the last one wins)
  int nselect = 0;
};

constexpr std::size_t kStatusBlock = 2048;  ///< points per block: a block's masks stay in L1 for the selects

/** \brief Passes 1 and 2 of Fuser::colourRange over points [0, n): the visible and occluded bit masks and,
 * when `src` is not null, each point's source: 0, then for each camera of plan.select in turn, c + 1 where
 * its visible bit is set. Block by block, so that the selects read masks still in L1. Byte loops that
 * vectorize; the ISA copies below differ only in vector width (the results are integers). */
__attribute__((always_inline)) inline void statusPassesBody(const StatusPassPlan& plan, std::uint8_t* vis,
                                                            std::uint8_t* occ, std::uint8_t* src, std::size_t n) {
  for (std::size_t i0 = 0; i0 < n; i0 += kStatusBlock) {
    const std::size_t m = std::min(kStatusBlock, n - i0);
    std::uint8_t* __restrict vo = vis + i0;
    std::uint8_t* __restrict oo = occ + i0;
    bool first = true;
    for (int c = 0; c < plan.ncams; ++c) {
      if (!plan.status[c]) continue;
      const std::uint8_t* __restrict st = plan.status[c] + i0;
      const auto bit = static_cast<std::uint8_t>(1u << c);
      if (first) {
        for (std::size_t i = 0; i < m; ++i) {
          vo[i] = st[i] == kVisible ? bit : std::uint8_t{0};
          oo[i] = st[i] == kOccluded ? bit : std::uint8_t{0};
        }
      } else {
        for (std::size_t i = 0; i < m; ++i) {
          vo[i] |= st[i] == kVisible ? bit : std::uint8_t{0};
          oo[i] |= st[i] == kOccluded ? bit : std::uint8_t{0};
        }
      }
      first = false;
    }
    if (first) {
      std::memset(vo, 0, m);
      std::memset(oo, 0, m);
    }
    if (!src) continue;
    std::uint8_t* __restrict so = src + i0;
    std::memset(so, 0, m);
    for (int k = 0; k < plan.nselect; ++k) {
      const auto bit = static_cast<std::uint8_t>(1u << plan.select[k]);
      const auto t = static_cast<std::uint8_t>(plan.select[k] + 1);
      for (std::size_t i = 0; i < m; ++i) so[i] = (vo[i] & bit) ? t : so[i];
    }
  }
}

void statusPassesBase(const StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ, std::uint8_t* src,
                      std::size_t n) {
  statusPassesBody(plan, vis, occ, src, n);
}
#if defined(__x86_64__) && defined(__GNUC__)
TRICAM_TARGET_AVX2 void statusPassesAvx2(const StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ,
                                         std::uint8_t* src, std::size_t n) {
  statusPassesBody(plan, vis, occ, src, n);
}
TRICAM_TARGET_AVX512 void statusPassesAvx512(const StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ,
                                             std::uint8_t* src, std::size_t n) {
  statusPassesBody(plan, vis, occ, src, n);
}
#endif

/// statusPassesBody on the widest instruction set allowed (detail::simdLevel).
void statusPasses(const StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ, std::uint8_t* src,
                  std::size_t n) {
#if defined(__x86_64__) && defined(__GNUC__)
  switch (detail::simdLevel()) {
    case 2: statusPassesAvx512(plan, vis, occ, src, n); return;
    case 1: statusPassesAvx2(plan, vis, occ, src, n); return;
    default: break;
  }
#endif
  statusPassesBase(plan, vis, occ, src, n);
}

}  // namespace

void Fuser::fuse(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out) {
  if (xyz.width != rig_.tof.width || xyz.height != rig_.tof.height || images.size() != cams_.size() ||
      out.rgba.size() != n_)
    throw ConfigError("Fuser::fuse: frame or output sizes do not match the rig (call checkInputs and allocate)");
  const std::size_t nc = cams_.size();
  if (options_.policy == CompensationPolicy::kMostDirect) computeNormals(xyz);
  // Band by band (see bandRows): the cameras' projections and statuses of one band are reused for the next,
  // so they stay in cache; only the inputs and FusedFrame's outputs stream through memory.
  const int band = band_rows_;  // xyz.height is the calibration's (checked above)
  for (int r0 = 0; r0 < xyz.height; r0 += band) {
    const int rows = std::min(band, xyz.height - r0);
    const std::size_t i0 = static_cast<std::size_t>(r0) * static_cast<std::size_t>(xyz.width);
    const std::ptrdiff_t k0 = static_cast<std::ptrdiff_t>(i0) * xyz.stride;
    XyzView part = xyz;
    part.x += k0;
    part.y += k0;
    part.z += k0;
    part.height = rows;
    for (std::size_t c = 0; c < nc; ++c) cams_[c].compute(part, options_.occlusion, images[c].data != nullptr);
    colourRange(xyz, images, out, i0, part.size());
  }
}

int Fuser::bandRows(int height) const {
  // Only row scans split into bands: every row is scanned on its own, so a band of rows gives the same
  // statuses as the whole frame. Column scans and the z-buffer (one buffer for the whole image) do not.
  bool rows = options_.occlusion.method != OcclusionMethod::kZBuffer && options_.occlusion.method != OcclusionMethod::kMesh;
  for (const CameraVisibility& cam : cams_) rows = rows && cam.plan().along_rows;
  if (!rows || height <= 0) return std::max(height, 1);
  if (options_.band_rows > 0) return std::min(options_.band_rows, height);
  const std::size_t row_bytes = 13u * cams_.size() * static_cast<std::size_t>(rig_.tof.width);
  if (row_bytes * static_cast<std::size_t>(height) <= kWholeFrameBytes) return height;
  return static_cast<int>(std::clamp<std::size_t>(kBandBytes / row_bytes, 1, static_cast<std::size_t>(height)));
}

void Fuser::colourRange(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out, std::size_t i0,
                        std::size_t n) {
  const std::size_t nc = cams_.size();
  const bool direct = options_.policy == CompensationPolicy::kMostDirect;
  // Points i0 … i0 + n − 1 of the frame; the cameras hold the band's projections and statuses from index 0.
  // The camera that colours a point under kPrimary (or without compensation) depends only on its visible
  // mask: tabulate it once per frame. Without compensation only the first present camera in priority order
  // may colour; with it, the first camera in priority order that sees the point.
  std::int8_t pick[256];
  const unsigned masks = 1u << nc;
  int first_present = -1;
  for (int c : order_)
    if (images[c].data) {
      first_present = c;
      break;
    }
  for (unsigned m = 0; m < masks; ++m) {
    int chosen = -1;
    if (!options_.compensate) {
      if (first_present >= 0 && (m & (1u << first_present))) chosen = first_present;
    } else {
      for (int c : order_)
        if (m & (1u << c)) {
          chosen = c;
          break;
        }
    }
    pick[m] = static_cast<std::int8_t>(chosen);
  }

  // Passes 1 and 2 (statusPasses): the visible and occluded bit masks (absent cameras set no bits) and,
  // unless the normals decide, the camera that colours each point, stored as its source (0 = none,
  // c + 1 = camera c): pick[vis] + 1, computed with byte selects so that it vectorizes. With compensation,
  // the first camera in priority order whose bit is set (the selects run in reverse order, so the first
  // listed camera is applied last); without, only the first present camera, if it sees the point.
  const bool by_normal = direct && options_.compensate;
  std::uint8_t* const vis_out = out.visible.data() + i0;
  std::uint8_t* const occ_out = out.occluded.data() + i0;
  std::uint32_t* const rgba_out = out.rgba.data() + i0;
  std::uint8_t* const src_out = out.source.data() + i0;
  StatusPassPlan plan;
  plan.ncams = static_cast<int>(nc);
  for (std::size_t c = 0; c < nc; ++c) plan.status[c] = images[c].data ? cams_[c].status().data() : nullptr;
  if (!options_.compensate) {
    if (first_present >= 0) plan.select[plan.nselect++] = first_present;
  } else {
    for (auto it = order_.rbegin(); it != order_.rend(); ++it)
      if (images[*it].data) plan.select[plan.nselect++] = *it;
  }
  statusPasses(plan, vis_out, occ_out, by_normal ? nullptr : src_out, n);
  if (by_normal) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t vis = vis_out[i];
      int chosen = pick[vis];
      const std::size_t g = i0 + i;  // frame index
      if (vis && (nx_[g] != 0.0f || ny_[g] != 0.0f || nz_[g] != 0.0f)) {
        const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(g) * xyz.stride;
        float best = -1.0f;
        chosen = -1;
        for (int c : order_) {
          if (!(vis & (1u << c))) continue;
          const double* o = cams_[c].centre();
          const float dx = static_cast<float>(o[0]) - xyz.x[k], dy = static_cast<float>(o[1]) - xyz.y[k],
                      dz = static_cast<float>(o[2]) - xyz.z[k];
          const float cosang =
              std::abs(dx * nx_[g] + dy * ny_[g] + dz * nz_[g]) / std::sqrt(dx * dx + dy * dy + dz * dz);
          if (cosang > best) {
            best = cosang;
            chosen = c;
          }
        }
      }
      src_out[i] = static_cast<std::uint8_t>(chosen + 1);
    }
  }

  // Pass 3: sample the colour of each point from the camera chosen for it (0 for uncoloured points). With
  // AVX-512 VBMI one pass samples the points of all 3- and 4-channel cameras (and writes 0 everywhere else);
  // then, camera by camera, the points of the other cameras. Block by block, the pixel indices and weights
  // are computed first (vectorized), then the samples.
  bool done[8] = {};
  bool one_pass = false;
#if defined(__x86_64__) && defined(__GNUC__)
  const bool avx512 = avx512SamplerAvailable();
  if (avx512 || detail::simdLevel() >= 1) {
    SamplerTables t;
    int cams[8], ncams = 0;
    const float* cu[8] = {};
    const float* cv[8] = {};
    for (std::size_t c = 0; c < nc; ++c) {
      const ImageView& im = images[c];
      if (!avx512Sampling(im)) continue;
      if (ncams == 0) t.dummy = reinterpret_cast<std::intptr_t>(im.data);
      const int early = im.channels == 3 ? 2 : 0;
      t.xmax[c] = im.width - 2;
      t.ymax[c] = im.height - 2;
      t.step[c] = static_cast<std::int32_t>(im.step);
      t.chans[c] = im.channels;
      t.base[c] = reinterpret_cast<std::intptr_t>(im.data);
      t.down[c] = static_cast<std::int64_t>(im.step) - early;
      t.sampled[c + 1] = 1;
      cu[c] = cams_[c].u().data();
      cv[c] = cams_[c].v().data();
      cams[ncams++] = static_cast<int>(c);
      done[c] = true;
    }
    if (ncams > 0) {
      // Identical cameras (same size, row step and channels, the usual rig): constants broadcast, not permuted.
      bool uniform = true;
      for (int j = 1; j < ncams; ++j) {
        const int c = cams[j], c0 = cams[0];
        uniform = uniform && t.xmax[c] == t.xmax[c0] && t.ymax[c] == t.ymax[c0] && t.step[c] == t.step[c0] &&
                  t.chans[c] == t.chans[c0];
      }
      const int uc = uniform ? t.chans[cams[0]] : 0;
      one_pass = true;
      if (avx512) {
        if (uc == 3)
          sampleAllAvx512<3>(t, cams, ncams, cu, cv, src_out, n, rgba_out);
        else if (uc == 4)
          sampleAllAvx512<4>(t, cams, ncams, cu, cv, src_out, n, rgba_out);
        else
          sampleAllAvx512<0>(t, cams, ncams, cu, cv, src_out, n, rgba_out);
      } else if (uc == 3) {
        sampleAllAvx2<3>(t, cams[0], cu, cv, src_out, n, rgba_out);
      } else if (uc == 4) {
        sampleAllAvx2<4>(t, cams[0], cu, cv, src_out, n, rgba_out);
      } else {  // AVX2 and cameras that differ: camera by camera, below
        one_pass = false;
        for (int j = 0; j < ncams; ++j) done[cams[j]] = false;
      }
    }
  }
#endif
  if (!one_pass) std::fill(rgba_out, rgba_out + n, std::uint32_t{0});
  for (std::size_t c = 0; c < nc; ++c) {
    if (!images[c].data || done[c]) continue;
    const float* const cu = cams_[c].u().data();
    const float* const cv = cams_[c].v().data();
    const auto tag = static_cast<std::uint8_t>(c + 1);
    detail::BilinearBlock block(images[c]);
    if (!block.usable()) {
      const ImageView img = images[c];
      for (std::size_t i = 0; i < n; ++i)
        if (src_out[i] == tag) rgba_out[i] = detail::sampleBilinearFast(img, cu[i], cv[i]);
      continue;
    }
#if defined(__SSE2__)
    for (std::size_t i0 = 0; i0 < n; i0 += detail::BilinearBlock::kBlock) {
      const int m = static_cast<int>(std::min<std::size_t>(detail::BilinearBlock::kBlock, n - i0));
      const std::uint8_t* const src = src_out + i0;
      int j = 0;
      while (j < m && src[j] != tag) ++j;
      if (j == m) continue;  // no point of this block comes from camera c
      block.setup(cu + i0, cv + i0, m);
      for (; j < m; ++j)
        if (src[j] == tag) rgba_out[i0 + j] = block.sample(j);
    }
#endif
  }
}

}  // namespace tricam
