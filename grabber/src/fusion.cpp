#include <tricam/fusion.h>

#include <algorithm>
#include <cmath>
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
  options_ = options;
  order_ = order;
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
// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (their _mm512_undefined_* placeholders).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/** \brief Pass 3 for one camera with AVX-512, 16 points at a time: rgba[i] = sampleBilinearScalar(img, u[i],
 * v[i]) for every i with src[i] == tag; other entries are not written. The same float operations as the
 * reference, in the same order, one point per lane and one channel at a time: weights from u, v; the four
 * neighbours fetched with masked 32-bit gathers (pixel (x0, y0) and (x0, y0 + 1) at their first byte; the
 * pixels to their right, for 3-channel images, one byte early and shifted right by 8, so that no gather reads
 * past the pixel it needs, not even at the image's last pixel); then w00·a + w01·b + w10·d + w11·e + 0.5
 * per channel, truncated. Needs channels 3 or 4, width and height ≥ 2, and byte offsets that fit in int32
 * (checked by the caller). */
TRICAM_TARGET_AVX512 void sampleCameraAvx512(const ImageView& img, const float* cu, const float* cv,
                                             const std::uint8_t* src, std::uint8_t tag, std::size_t n,
                                             std::uint32_t* rgba) {
  const int c = img.channels;
  const __m512i xmax = _mm512_set1_epi32(img.width - 2), ymax = _mm512_set1_epi32(img.height - 2);
  const __m512i step = _mm512_set1_epi32(static_cast<int>(img.step)), chans = _mm512_set1_epi32(c);
  const int right = c == 4 ? 4 : 2;  // byte offset of the right neighbour's gather
  const int shift_right = c == 4 ? 0 : 8;
  const __m512 one = _mm512_set1_ps(1.0f), half = _mm512_set1_ps(0.5f);
  const __m512i lo8 = _mm512_set1_epi32(0xff);
  const __m128i vtag = _mm_set1_epi8(static_cast<char>(tag));
  const auto* base = reinterpret_cast<const int*>(img.data);  // gathers scale the byte offsets by 1
  for (std::size_t i0 = 0; i0 < n; i0 += 16) {
    const std::size_t left = n - i0;
    const __mmask16 in_range = left >= 16 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << left) - 1);
    const __m128i s = _mm_maskz_loadu_epi8(in_range, src + i0);
    const __mmask16 k = _mm_mask_cmpeq_epi8_mask(in_range, s, vtag);
    if (!k) continue;
    const __m512 u = _mm512_maskz_loadu_ps(k, cu + i0), v = _mm512_maskz_loadu_ps(k, cv + i0);
    const __m512i x0 = _mm512_min_epi32(_mm512_cvttps_epi32(u), xmax);
    const __m512i y0 = _mm512_min_epi32(_mm512_cvttps_epi32(v), ymax);
    const __m512 fx = _mm512_sub_ps(u, _mm512_cvtepi32_ps(x0)), fy = _mm512_sub_ps(v, _mm512_cvtepi32_ps(y0));
    const __m512 gx = _mm512_sub_ps(one, fx), gy = _mm512_sub_ps(one, fy);
    const __m512 w00 = _mm512_mul_ps(gx, gy), w01 = _mm512_mul_ps(fx, gy), w10 = _mm512_mul_ps(gx, fy),
                 w11 = _mm512_mul_ps(fx, fy);
    const __m512i off0 = _mm512_add_epi32(_mm512_mullo_epi32(y0, step), _mm512_mullo_epi32(x0, chans));
    const __m512i off1 = _mm512_add_epi32(off0, step);
    const __m512i zero = _mm512_setzero_si512();
    const __m512i pa = _mm512_mask_i32gather_epi32(zero, k, off0, base, 1);
    const __m512i pd = _mm512_mask_i32gather_epi32(zero, k, off1, base, 1);
    __m512i pb = _mm512_mask_i32gather_epi32(zero, k, _mm512_add_epi32(off0, _mm512_set1_epi32(right)), base, 1);
    __m512i pe = _mm512_mask_i32gather_epi32(zero, k, _mm512_add_epi32(off1, _mm512_set1_epi32(right)), base, 1);
    pb = _mm512_srli_epi32(pb, shift_right);
    pe = _mm512_srli_epi32(pe, shift_right);
    __m512i out = _mm512_set1_epi32(static_cast<int>(0xff000000u));
    for (int ch = 0; ch < 3; ++ch) {  // B, G, R: bytes 0, 1, 2 of each pixel
      const __m512i sh = _mm512_set1_epi32(8 * ch);
      // (A lambda would not inherit the target attribute, hence the macro.)
#define TRICAM_CHANNEL(px) _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srlv_epi32(px, sh), lo8))
      __m512 acc = _mm512_mul_ps(w00, TRICAM_CHANNEL(pa));
      acc = _mm512_add_ps(acc, _mm512_mul_ps(w01, TRICAM_CHANNEL(pb)));
      acc = _mm512_add_ps(acc, _mm512_mul_ps(w10, TRICAM_CHANNEL(pd)));
      acc = _mm512_add_ps(acc, _mm512_mul_ps(w11, TRICAM_CHANNEL(pe)));
#undef TRICAM_CHANNEL
      acc = _mm512_add_ps(acc, half);
      const __m512i q = _mm512_and_si512(_mm512_cvttps_epi32(acc), lo8);
      out = _mm512_or_si512(out, _mm512_sllv_epi32(q, sh));  // B → bits 0..7, G → 8..15, R → 16..23
    }
    _mm512_mask_storeu_epi32(rgba + i0, k, out);
  }
}
#pragma GCC diagnostic pop
#endif

/// True when sampleCameraAvx512 may be used for this image.
bool avx512Sampling(const ImageView& img) {
  if (detail::simdLevel() < 2) return false;
  if ((img.channels != 3 && img.channels != 4) || img.width < 2 || img.height < 2) return false;
  // Every byte offset a gather uses (up to the last row's start plus a row) must fit in int32.
  return static_cast<double>(img.step) * img.height + 8.0 < 2147483647.0;
}

}  // namespace

void Fuser::fuse(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out) {
  if (xyz.width != rig_.tof.width || xyz.height != rig_.tof.height || images.size() != cams_.size() ||
      out.rgba.size() != n_)
    throw ConfigError("Fuser::fuse: frame or output sizes do not match the rig (call checkInputs and allocate)");
  const std::size_t nc = cams_.size();
  for (std::size_t c = 0; c < nc; ++c) cams_[c].compute(xyz, options_.occlusion, images[c].data != nullptr);
  const bool direct = options_.policy == CompensationPolicy::kMostDirect;
  if (direct) computeNormals(xyz);

  // Pass 1, camera by camera (vectorizes): the visible and occluded bit masks. Absent cameras set no bits.
  // (n is a local: stores through uint8_t pointers may alias any member, so a member bound would be
  // reloaded every iteration and block vectorization.)
  const std::size_t n = n_;
  std::uint8_t* const vis_out = out.visible.data();
  std::uint8_t* const occ_out = out.occluded.data();
  std::fill(vis_out, vis_out + n, std::uint8_t{0});
  std::fill(occ_out, occ_out + n, std::uint8_t{0});
  for (std::size_t c = 0; c < nc; ++c) {
    if (!images[c].data) continue;
    const std::uint8_t* __restrict st = cams_[c].status().data();
    std::uint8_t* __restrict vo = vis_out;
    std::uint8_t* __restrict oo = occ_out;
    const std::uint8_t bit = static_cast<std::uint8_t>(1u << c);
    for (std::size_t i = 0; i < n; ++i) {
      vo[i] |= st[i] == kVisible ? bit : std::uint8_t{0};
      oo[i] |= st[i] == kOccluded ? bit : std::uint8_t{0};
    }
  }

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

  // Pass 2: the camera that colours each point, stored as its source (0 = none, c + 1 = camera c).
  const bool by_normal = direct && options_.compensate;
  std::uint32_t* const rgba_out = out.rgba.data();
  std::uint8_t* const src_out = out.source.data();
  if (!by_normal) {
    // src = pick[vis] + 1, computed with byte selects instead of a table lookup so that it vectorizes: with
    // compensation, the first camera in priority order whose bit is set (the selects run in reverse order, so
    // the first listed camera is applied last); without, only the first present camera, if it sees the point.
    std::uint8_t* __restrict so = src_out;
    const std::uint8_t* __restrict vi = vis_out;
    std::fill(so, so + n, std::uint8_t{0});
    if (!options_.compensate) {
      if (first_present >= 0) {
        const auto bit = static_cast<std::uint8_t>(1u << first_present);
        const auto t = static_cast<std::uint8_t>(first_present + 1);
        for (std::size_t i = 0; i < n; ++i) so[i] = (vi[i] & bit) ? t : std::uint8_t{0};
      }
    } else {
      for (auto it = order_.rbegin(); it != order_.rend(); ++it) {
        const auto bit = static_cast<std::uint8_t>(1u << *it);
        const auto t = static_cast<std::uint8_t>(*it + 1);
        for (std::size_t i = 0; i < n; ++i) so[i] = (vi[i] & bit) ? t : so[i];
      }
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t vis = vis_out[i];
      int chosen = pick[vis];
      if (vis && (nx_[i] != 0.0f || ny_[i] != 0.0f || nz_[i] != 0.0f)) {
        const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * xyz.stride;
        float best = -1.0f;
        chosen = -1;
        for (int c : order_) {
          if (!(vis & (1u << c))) continue;
          const double* o = cams_[c].centre();
          const float dx = static_cast<float>(o[0]) - xyz.x[k], dy = static_cast<float>(o[1]) - xyz.y[k],
                      dz = static_cast<float>(o[2]) - xyz.z[k];
          const float cosang =
              std::abs(dx * nx_[i] + dy * ny_[i] + dz * nz_[i]) / std::sqrt(dx * dx + dy * dy + dz * dz);
          if (cosang > best) {
            best = cosang;
            chosen = c;
          }
        }
      }
      src_out[i] = static_cast<std::uint8_t>(chosen + 1);
    }
  }

  // Pass 3, camera by camera: sample the colour of the points it was chosen for (0 for uncoloured points).
  // Block by block, the pixel indices and weights are computed first (vectorized), then the samples.
  std::fill(rgba_out, rgba_out + n, std::uint32_t{0});
  for (std::size_t c = 0; c < nc; ++c) {
    if (!images[c].data) continue;
    const float* const cu = cams_[c].u().data();
    const float* const cv = cams_[c].v().data();
    const auto tag = static_cast<std::uint8_t>(c + 1);
#if defined(__x86_64__) && defined(__GNUC__)
    if (avx512Sampling(images[c])) {
      sampleCameraAvx512(images[c], cu, cv, src_out, tag, n, rgba_out);
      continue;
    }
#endif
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
