// tricam — the virtual rig: a scene, an SR4000 model and the rig's CCDs rendered frame by frame, with exact
// ground truth. Deterministic: the same scene and seed give byte-identical frames, whatever the threads.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <tricam/core/mapping.h>
#include <tricam/core/occlusion.h>
#include <tricam/core/rig.h>
#include <tricam/sim/raycast.h>
#include <tricam/sim/scene.h>
#include <tricam/sim/sensors.h>

namespace tricam {
namespace sim {

/** \brief One frame set: the ToF frame and one BGR image per rig colour camera, with timestamps (seconds
 * from the start; the virtual rig is hardware-synchronised, so all stamps of a set are equal). */
struct FrameSet {
  int index = 0;
  double tof_timestamp = 0;
  TofFrame tof;
  std::vector<cv::Mat> images;  ///< CV_8UC3 BGR, rig.cameras order
  std::vector<double> image_timestamps;
  /// Views for the fusion kernels (planar xyz, stride 1; images as ImageView).
  XyzView xyz() const;
  std::vector<ImageView> imageViews() const;
};

/** \brief Ground truth of a frame set. `status[c][i]` for colour camera c and ToF pixel i, computed for the
 * *true* surface point of the pixel's centre ray: kNoDepth (the ray meets nothing), kOutside (behind the
 * camera or off its image), kOccluded (the segment from the camera centre to the point meets another
 * surface nearer than the point by more than `kVisibilityTolerance`), or kVisible. */
struct GroundTruth {
  TofTruth tof;
  std::vector<std::vector<std::uint8_t>> status;
};

class VirtualRig {
 public:
  /// Metres: a camera ray that meets something this much before the point counts as occluding it.
  static constexpr float kVisibilityTolerance = 0.002f;

  /// Builds the geometry and the sensors' ray tables (once). `threads` ≥ 1 render rows in parallel.
  explicit VirtualRig(const Scene& scene, int threads = 1);
  const Scene& scene() const { return scene_; }
  const Rig& rig() const { return scene_.rig; }
  int frames() const { return scene_.frames; }
  void setThreads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  /// Changes the sensor models' parameters (rebuilds the sensors).
  void setTofParams(const TofParams& p);

  /// Renders frame `frame` (poses at that frame) into `out`; `truth` may be null.
  void render(int frame, FrameSet& out, GroundTruth* truth = nullptr);
  /// Object that colour camera c sees through its pixel (u, v) at `frame` (−1 = none).
  int objectSeenBy(int camera, int frame, float u, float v);
  /// Pose of the ToF camera in the world at `frame`.
  Eigen::Isometry3f tofPose(int frame) const;
  /// Pose of colour camera c in the world at `frame` (camera → world).
  Eigen::Isometry3f cameraPose(int c, int frame) const;
  const SceneGeometry& geometry() const { return geometry_; }

 private:
  void setFrame(int frame);
  template <class F>
  void parallelRows(int rows, F&& f);
  Scene scene_;
  int threads_ = 1;
  int current_frame_ = -1;
  SceneGeometry geometry_;
  TofSensor tof_;
  std::vector<ColorSensor> ccds_;
  std::vector<Eigen::Isometry3f> tof_to_cam_;
};

}  // namespace sim
}  // namespace tricam
