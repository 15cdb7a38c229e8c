#include <tricam/fusion.h>

#include <cmath>
#include <stdexcept>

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

  for (std::size_t i = 0; i < n_; ++i) {
    std::uint8_t vis = 0, occ = 0;
    for (std::size_t c = 0; c < nc; ++c) {
      if (!images[c].data) continue;
      const std::uint8_t s = cams_[c].status()[i];
      vis |= static_cast<std::uint8_t>((s == kVisible) << c);
      occ |= static_cast<std::uint8_t>((s == kOccluded) << c);
    }
    out.visible[i] = vis;
    out.occluded[i] = occ;
    int chosen = -1;
    if (vis) {
      if (!options_.compensate) {
        // No compensation: only the first camera in priority order may colour the point.
        for (int c : order_) {
          if (!images[c].data) continue;
          if (vis & (1u << c)) chosen = c;
          break;
        }
      } else if (direct && (nx_[i] != 0.0f || ny_[i] != 0.0f || nz_[i] != 0.0f)) {
        const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * xyz.stride;
        float best = -1.0f;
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
      } else {
        for (int c : order_)
          if (vis & (1u << c)) {
            chosen = c;
            break;
          }
      }
    }
    if (chosen >= 0) {
      out.rgba[i] = sampleBilinear(images[chosen], cams_[chosen].u()[i], cams_[chosen].v()[i]);
      out.source[i] = static_cast<std::uint8_t>(chosen + 1);
    } else {
      out.rgba[i] = 0;
      out.source[i] = 0;
    }
  }
}

}  // namespace tricam
