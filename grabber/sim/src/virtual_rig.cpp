// tricam — the virtual rig: frame rendering and ground truth.
#include <tricam/sim/virtual_rig.h>

#include <cmath>
#include <thread>

#include <tricam/core/cv_image.h>

namespace tricam {
namespace sim {

namespace {
Eigen::Isometry3f toIsometry(const Pose& p) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = static_cast<float>(p.R[r * 3 + c]);
    T.translation()[r] = static_cast<float>(p.t[r]);
  }
  return T;
}
}  // namespace

XyzView FrameSet::xyz() const { return tof.xyzView(); }

std::vector<ImageView> FrameSet::imageViews() const {
  std::vector<ImageView> out;
  for (const cv::Mat& m : images) out.push_back(imageView(m));
  return out;
}

VirtualRig::VirtualRig(const Scene& scene, int threads) : scene_(scene), threads_(threads < 1 ? 1 : threads) {
  scene_.rig.validate(scene_.rig_path.empty() ? scene_.source : scene_.rig_path);
  for (const SceneObject& o : scene_.objects) {
    try {
      geometry_.add(o.shape, o.name);
    } catch (const GeometryError& e) {
      throw SceneError(scene_.source + ": object '" + o.name + "': " + e.what());
    }
  }
  geometry_.build();
  tof_ = TofSensor(scene_.rig.tof, scene_.tof);
  for (const ColorCamera& c : scene_.rig.cameras) {
    ccds_.emplace_back(c.model, scene_.ccd);
    tof_to_cam_.push_back(toIsometry(c.pose));
  }
}

void VirtualRig::setTofParams(const TofParams& p) {
  scene_.tof = p;
  tof_ = TofSensor(scene_.rig.tof, scene_.tof);
}

Eigen::Isometry3f VirtualRig::tofPose(int frame) const { return scene_.rig_motion.at(frame, Eigen::Isometry3f::Identity()); }

Eigen::Isometry3f VirtualRig::cameraPose(int c, int frame) const { return tofPose(frame) * tof_to_cam_[c].inverse(); }

void VirtualRig::setFrame(int frame) {
  if (frame == current_frame_) return;
  bool moved = false;
  for (int o = 0; o < static_cast<int>(scene_.objects.size()); ++o) {
    const SceneObject& obj = scene_.objects[o];
    if (obj.motion.type == Motion::Type::kNone) continue;
    geometry_.setPose(o, obj.motion.at(frame, obj.shape.pose));
    moved = true;
  }
  if (moved) geometry_.build();
  current_frame_ = frame;
}

template <class F>
void VirtualRig::parallelRows(int rows, F&& f) {
  const int t = std::min(threads_, rows);
  if (t <= 1) {
    f(0, rows);
    return;
  }
  std::vector<std::thread> pool;
  for (int k = 0; k < t; ++k) pool.emplace_back([&, k] { f(rows * k / t, rows * (k + 1) / t); });
  for (auto& th : pool) th.join();
}

void VirtualRig::render(int frame, FrameSet& out, GroundTruth* truth) {
  if (frame < 0) throw std::invalid_argument(scene_.source + ": frame " + std::to_string(frame) + " is negative");
  setFrame(frame);
  const CameraModel& tm = scene_.rig.tof;
  const std::size_t n = static_cast<std::size_t>(tm.width) * tm.height;
  out.index = frame;
  out.tof_timestamp = frame / scene_.fps;
  if (out.tof.width != tm.width || out.tof.height != tm.height) out.tof.resize(tm.width, tm.height);
  const std::size_t nc = scene_.rig.cameras.size();
  out.images.resize(nc);
  out.image_timestamps.assign(nc, out.tof_timestamp);
  if (truth) {
    truth->tof.resize(n);
    truth->status.assign(nc, std::vector<std::uint8_t>(n, kNoDepth));
  }
  const Eigen::Isometry3f tof_to_world = tofPose(frame);
  out.tof.range_m = tof_.range();
  parallelRows(tm.height, [&](int r0, int r1) {
    tof_.render(geometry_, scene_.objects, tof_to_world, scene_.seed, frame, out.tof, truth ? &truth->tof : nullptr, r0, r1);
  });
  parallelRows(tm.height, [&](int r0, int r1) { tof_.finish(out.tof, r0, r1); });
  for (std::size_t c = 0; c < nc; ++c) {
    const CameraModel& m = scene_.rig.cameras[c].model;
    if (out.images[c].rows != m.height || out.images[c].cols != m.width || out.images[c].type() != CV_8UC3)
      out.images[c].create(m.height, m.width, CV_8UC3);
    const Eigen::Isometry3f cam_to_world = tof_to_world * tof_to_cam_[c].inverse();
    parallelRows(m.height, [&](int r0, int r1) {
      ccds_[c].render(geometry_, scene_.objects, cam_to_world, scene_.light, scene_.seed, frame, c, out.images[c], r0, r1);
    });
  }
  if (!truth) return;
  // Visibility of every true point from every colour camera: a segment test towards the camera centre.
  for (std::size_t c = 0; c < nc; ++c) {
    const Projector proj(scene_.rig.cameras[c].model, scene_.rig.cameras[c].pose);
    const Eigen::Vector3f centre = (tof_to_world * tof_to_cam_[c].inverse()).translation();
    std::vector<std::uint8_t>& st = truth->status[c];
    parallelRows(tm.height, [&](int r0, int r1) {
      for (std::size_t i = static_cast<std::size_t>(r0) * tm.width; i < static_cast<std::size_t>(r1) * tm.width; ++i) {
        if (truth->tof.object[i] < 0) {
          st[i] = kNoDepth;
          continue;
        }
        float u, v, zc;
        const std::uint8_t s = proj.projectPoint(truth->tof.x[i], truth->tof.y[i], truth->tof.z[i], u, v, zc);
        if (s != kVisible) {
          st[i] = s;
          continue;
        }
        const Eigen::Vector3f pw = tof_to_world * Eigen::Vector3f(truth->tof.x[i], truth->tof.y[i], truth->tof.z[i]);
        Ray ray;
        ray.origin = centre;
        ray.dir = pw - centre;
        const float dist = ray.dir.norm();
        ray.dir /= dist;
        st[i] = geometry_.occluded(ray, 1e-4f, dist - kVisibilityTolerance) ? kOccluded : kVisible;
      }
    });
  }
}

int VirtualRig::objectSeenBy(int camera, int frame, float u, float v) {
  Eigen::Vector3f d;
  if (!std::isfinite(u) || !std::isfinite(v) || !ccds_[camera].rayThrough(u, v, d)) return -1;
  setFrame(frame);
  const Eigen::Isometry3f T = cameraPose(camera, frame);
  Ray ray;
  ray.origin = T.translation();
  ray.dir = T.linear() * d;
  Hit hit;
  return geometry_.intersect(ray, hit) ? hit.object : -1;
}

}  // namespace sim
}  // namespace tricam
