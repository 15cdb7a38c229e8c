#include <tricam/core/fusion.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "bilinear.h"
#include "isa/dispatch.h"
#include "sampler.h"
#include "status_passes.h"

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
  depth_.resize(n_);
  mixed_ = MixedPixelDetector(rig_.tof.width, rig_.tof.height, options.mixed);
  setOptions(options);
}

void Fuser::setOptions(const FusionOptions& options) {
  validate(options.occlusion);
  mixed_.setParams(options.mixed);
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
  out.mixed.assign(n_, 0);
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


/// statusPassesBody on the widest instruction set allowed.
void statusPasses(const isa::StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ, std::uint8_t* src,
                  std::size_t n) {
  if (const isa::StatusPassesFn copy = isa::kernels().status_passes) return copy(plan, vis, occ, src, n);
  statusPassesBody(plan, vis, occ, src, n);
}

}  // namespace

void Fuser::fuse(const XyzView& xyz, const std::vector<ImageView>& images, FusedFrame& out, const TofCues& cues) {
  if (xyz.width != rig_.tof.width || xyz.height != rig_.tof.height || images.size() != cams_.size() ||
      out.rgba.size() != n_ || out.mixed.size() != n_)
    throw ConfigError("Fuser::fuse: frame or output sizes do not match the rig (call checkInputs and allocate)");
  const std::size_t nc = cams_.size();
  if (options_.policy == CompensationPolicy::kMostDirect) computeNormals(xyz);
  // Mixed pixels, over the whole frame (the test reads the neighbouring rows).
  out.mixed_policy = options_.mixed_policy;
  if (options_.mixed.enabled) {
    const float* z = xyz.z;  // planar input as it is; interleaved (PCL clouds) gathered once
    if (xyz.stride != 1) {
      for (std::size_t i = 0; i < n_; ++i) depth_[i] = xyz.z[static_cast<std::ptrdiff_t>(i) * xyz.stride];
      z = depth_.data();
    }
    mixed_.detect(z, cues.amplitude, out.mixed.data());
  } else {
    std::fill(out.mixed.begin(), out.mixed.end(), std::uint8_t{0});
  }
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
  bool rows = options_.occlusion.method != OcclusionMethod::kZBuffer &&
              options_.occlusion.method != OcclusionMethod::kMesh;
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
  isa::StatusPassPlan plan;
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

  // Mixed points keep no colour unless the policy keeps them.
  if (options_.mixed.enabled && options_.mixed_policy != MixedPolicy::kKeep) {
    const std::uint8_t* const mixed = out.mixed.data() + i0;
    for (std::size_t i = 0; i < n; ++i) src_out[i] = mixed[i] ? std::uint8_t{0} : src_out[i];
  }

  // Pass 3: sample the colour of each point from the camera chosen for it (0 for uncoloured points). With
  // AVX-512 VBMI one pass samples the points of all 3- and 4-channel cameras (and writes 0 everywhere else);
  // then, camera by camera, the points of the other cameras. Block by block, the pixel indices and weights
  // are computed first (vectorized), then the samples.
  bool done[8] = {};
  bool one_pass = false;
  if (const isa::SampleAllFn sample_all = isa::kernels().sample_all) {
    isa::SamplerTables t;
    int cams[8], ncams = 0;
    const float* cu[8] = {};
    const float* cv[8] = {};
    for (std::size_t c = 0; c < nc; ++c) {
      const ImageView& im = images[c];
      if (!isa::vectorSampling(im)) continue;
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
    }
    if (ncams > 0) {
      // Identical cameras (same size, row step and channels, the usual rig): constants broadcast, not permuted.
      bool uniform = true;
      for (int j = 1; j < ncams; ++j) {
        const int c = cams[j], c0 = cams[0];
        uniform = uniform && t.xmax[c] == t.xmax[c0] && t.ymax[c] == t.ymax[c0] && t.step[c] == t.step[c0] &&
                  t.chans[c] == t.chans[c0];
      }
      one_pass = sample_all(uniform ? t.chans[cams[0]] : 0, t, cams, ncams, cu, cv, src_out, n, rgba_out);
      if (one_pass)
        for (int j = 0; j < ncams; ++j) done[cams[j]] = true;
    }
  }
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
