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
    std::uint8_t tag[256] = {};
    for (unsigned m = 0; m < masks; ++m) tag[m] = static_cast<std::uint8_t>(pick[m] + 1);
    for (std::size_t i = 0; i < n; ++i) src_out[i] = tag[vis_out[i]];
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
