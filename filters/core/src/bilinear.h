// tricam — private: the bilinear colour sample, inline so that the fusion loop does not pay a call per point.
// sampleBilinear (mapping.cpp) and Fuser::fuse (fusion.cpp) both use it, so they give the same colours.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <tricam/core/mapping.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {
namespace detail {

/// The reference formulation, one channel at a time in float. The SSE2 path below computes exactly these
/// float operations (same operands, same order, one lane per channel), so both give the same bytes.
inline std::uint32_t sampleBilinearScalar(const ImageView& img, float u, float v) {
  const int x0 = std::min(static_cast<int>(u), img.width - 2 < 0 ? 0 : img.width - 2);
  const int y0 = std::min(static_cast<int>(v), img.height - 2 < 0 ? 0 : img.height - 2);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const float fx = u - x0, fy = v - y0;
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  const std::uint8_t* r0 = img.data + static_cast<std::size_t>(y0) * img.step;
  const std::uint8_t* r1 = img.data + static_cast<std::size_t>(y1) * img.step;
  const int c = img.channels;
  if (c == 1) {
    const float g = w00 * r0[x0] + w01 * r0[x1] + w10 * r1[x0] + w11 * r1[x1] + 0.5f;
    const auto q = static_cast<std::uint8_t>(g);
    return packRgba(q, q, q);
  }
  const std::uint8_t *a = r0 + x0 * c, *b = r0 + x1 * c, *d = r1 + x0 * c, *e = r1 + x1 * c;
  auto ch = [&](int k) { return static_cast<std::uint8_t>(w00 * a[k] + w01 * b[k] + w10 * d[k] + w11 * e[k] + 0.5f); };
  return packRgba(ch(2), ch(1), ch(0));  // BGR(A) in memory
}

#if defined(__SSE2__)
/// The weighted sum of the four pixels at r0, r0 + c (row y0) and r1, r1 + c (row y0 + 1), c = 3 or 4,
/// one channel per float lane, in the reference's order of operations. Reads only bytes of the image: 8 bytes
/// per row when `wide` (4 channels, or 3 channels with a third pixel to the right), else 4 + 4 overlapping.
inline std::uint32_t combine(const std::uint8_t* r0, const std::uint8_t* r1, int c, bool wide, float w00, float w01,
                             float w10, float w11) {
  // One pixel per 32-bit lane: B, G, R and a 4th channel that is ignored.
  const __m128i zero = _mm_setzero_si128();
  __m128i ia, ib, id, ie;
  if (wide) {
    const __m128i w0 = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0)), zero);
    const __m128i w1 = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r1)), zero);
    ia = _mm_unpacklo_epi16(w0, zero);
    id = _mm_unpacklo_epi16(w1, zero);
    if (c == 4) {
      ib = _mm_unpackhi_epi16(w0, zero);
      ie = _mm_unpackhi_epi16(w1, zero);
    } else {  // the second pixel starts at 16-bit lane 3
      ib = _mm_unpacklo_epi16(_mm_srli_si128(w0, 6), zero);
      ie = _mm_unpacklo_epi16(_mm_srli_si128(w1, 6), zero);
    }
  } else {  // 3 channels at the right edge: bytes 0..3 and 2..5 (shifted) of each row
    std::uint32_t p00, p01, p10, p11;
    std::memcpy(&p00, r0, 4);
    std::memcpy(&p01, r0 + 2, 4);
    std::memcpy(&p10, r1, 4);
    std::memcpy(&p11, r1 + 2, 4);
    p01 >>= 8;
    p11 >>= 8;
    const __m128i px = _mm_set_epi32(static_cast<int>(p11), static_cast<int>(p10), static_cast<int>(p01),
                                     static_cast<int>(p00));
    const __m128i lo = _mm_unpacklo_epi8(px, zero);  // p00, p01 as 16-bit
    const __m128i hi = _mm_unpackhi_epi8(px, zero);  // p10, p11
    ia = _mm_unpacklo_epi16(lo, zero);
    ib = _mm_unpackhi_epi16(lo, zero);
    id = _mm_unpacklo_epi16(hi, zero);
    ie = _mm_unpackhi_epi16(hi, zero);
  }
  const __m128 fa = _mm_cvtepi32_ps(ia), fb = _mm_cvtepi32_ps(ib), fd = _mm_cvtepi32_ps(id),
               fe = _mm_cvtepi32_ps(ie);
  // w00·a + w01·b + w10·d + w11·e + 0.5, evaluated left to right as in the reference.
  __m128 s = _mm_mul_ps(_mm_set1_ps(w00), fa);
  s = _mm_add_ps(s, _mm_mul_ps(_mm_set1_ps(w01), fb));
  s = _mm_add_ps(s, _mm_mul_ps(_mm_set1_ps(w10), fd));
  s = _mm_add_ps(s, _mm_mul_ps(_mm_set1_ps(w11), fe));
  s = _mm_add_ps(s, _mm_set1_ps(0.5f));
  // float → int32 by truncation, then the low byte (what static_cast<std::uint8_t> of the float does).
  __m128i q = _mm_and_si128(_mm_cvttps_epi32(s), _mm_set1_epi32(0xff));
  q = _mm_packs_epi32(q, q);
  q = _mm_packus_epi16(q, q);
  // Bytes B, G, R, x little-endian = 0x..RRGGBB: PCL's layout once alpha is set.
  return (static_cast<std::uint32_t>(_mm_cvtsi128_si32(q)) & 0x00ffffffu) | 0xff000000u;
}
#endif

inline std::uint32_t sampleBilinearFast(const ImageView& img, float u, float v) {
#if defined(__SSE2__)
  const int c = img.channels;
  if ((c == 3 || c == 4) && img.width >= 2 && img.height >= 2) {
    // With width, height >= 2 the reference's neighbours are always x0 + 1 and y0 + 1.
    const int x0 = std::min(static_cast<int>(u), img.width - 2);
    const int y0 = std::min(static_cast<int>(v), img.height - 2);
    const float fx = u - x0, fy = v - y0;
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    const std::uint8_t* r0 = img.data + static_cast<std::size_t>(y0) * img.step + static_cast<std::size_t>(x0) * c;
    return combine(r0, r0 + img.step, c, c == 4 || x0 + 2 < img.width, w00, w01, w10, w11);
  }
#endif
  return sampleBilinearScalar(img, u, v);
}

/** \brief Bilinear sampling of many points of one image, in two steps so that the per-point work has a short
 * dependency chain: setup() computes, for a block of up to kBlock points (vectorized), the top-left pixel and
 * the four weights exactly as sampleBilinearScalar does; sample(j) then only loads, weighs and packs. */
class BilinearBlock {
 public:
  static constexpr int kBlock = 256;

  explicit BilinearBlock(const ImageView& img)
      : img_(img),
        xmax_(img.width - 2),
        ymax_(img.height - 2),
        ulim_(static_cast<float>(img.width - 1)),
        vlim_(static_cast<float>(img.height - 1)) {}

  /// True when sample() may be used for this image (otherwise use sampleBilinearFast point by point).
  bool usable() const {
#if defined(__SSE2__)
    return (img_.channels == 3 || img_.channels == 4) && img_.width >= 2 && img_.height >= 2;
#else
    return false;
#endif
  }

  /// Points outside [0, w−1] × [0, h−1] (NaN included) get placeholder values: sample() must not be called
  /// for them. For the others the results are those of sampleBilinearScalar.
  void setup(const float* u, const float* v, int m) {
    const int xmax = xmax_, ymax = ymax_;
    const float ulim = ulim_, vlim = vlim_;
    for (int j = 0; j < m; ++j) {
      // The guard keeps the float → int conversion defined for the placeholder points; it leaves the
      // in-image points (the only ones sampled) unchanged.
      const float uj = (u[j] >= 0.0f) & (u[j] <= ulim) ? u[j] : 0.0f;
      const float vj = (v[j] >= 0.0f) & (v[j] <= vlim) ? v[j] : 0.0f;
      const int x0 = std::min(static_cast<int>(uj), xmax);
      const int y0 = std::min(static_cast<int>(vj), ymax);
      const float fx = uj - x0, fy = vj - y0;
      x0_[j] = x0;
      y0_[j] = y0;
      w00_[j] = (1 - fx) * (1 - fy);
      w01_[j] = fx * (1 - fy);
      w10_[j] = (1 - fx) * fy;
      w11_[j] = fx * fy;
    }
  }

#if defined(__SSE2__)
  std::uint32_t sample(int j) const {
    const int c = img_.channels;
    const int x0 = x0_[j];
    const std::uint8_t* r0 =
        img_.data + static_cast<std::size_t>(y0_[j]) * img_.step + static_cast<std::size_t>(x0) * c;
    return combine(r0, r0 + img_.step, c, c == 4 || x0 < xmax_, w00_[j], w01_[j], w10_[j], w11_[j]);
  }
#endif

 private:
  ImageView img_;
  int xmax_, ymax_;
  float ulim_, vlim_;
  alignas(16) int x0_[kBlock];
  alignas(16) int y0_[kBlock];
  alignas(16) float w00_[kBlock];
  alignas(16) float w01_[kBlock];
  alignas(16) float w10_[kBlock];
  alignas(16) float w11_[kBlock];
};

}  // namespace detail
}  // namespace tricam
