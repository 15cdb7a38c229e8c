// tricam-view — the 3-D scene independent of VTK: the points to draw and the virtual camera.
#pragma once

#include <array>
#include <vector>

#include <tricam/core/camera.h>
#include <tricam/view/categories.h>
#include <tricam/view/cloud.h>

namespace tricam::view {

/// The finite points of a cloud, interleaved x y z (float) and their colours, ready for VTK without copies.
struct PointSet {
  std::vector<float> xyz;
  std::vector<Rgb> rgb;
  std::size_t size() const { return rgb.size(); }
};
PointSet finitePoints(const Cloud& cloud, const std::vector<Rgb>& colours);

/** \brief A VTK-style camera: eye position, focal point, view-up, vertical view angle, and the window centre
 * (VTK's shift of the image centre in normalized [-1, 1] viewport units) that puts the principal point where
 * the intrinsics say. */
struct CameraSetup {
  std::array<double, 3> position{0, 0, 0};
  std::array<double, 3> focal_point{0, 0, 1};
  std::array<double, 3> view_up{0, -1, 0};
  double view_angle_deg = 30;
  double window_center_x = 0, window_center_y = 0;
};

/// The SR4000 default when no rig is given: 176 × 144, fx = fy = 250, (cx, cy) = (88, 72), no distortion.
CameraModel defaultTofModel();

/// Default panel size for a pinhole view: the camera's image scaled by the integer ceil(640 / width) when it is
/// narrower than 640 px (176 × 144 → 704 × 576), else its own size.
void defaultPanelSize(const CameraModel& model, int& width, int& height);

/** \brief The camera of a pinhole view: centre −Rᵀt, looking along the camera's +z, view-up its −y. The model is
 * scaled uniformly by s = height / model.height into a width × height panel, centred horizontally
 * (cx' = (cx + 0.5) s − 0.5 + (width − model.width · s) / 2, cy' = (cy + 0.5) s − 0.5); view angle
 * 2 atan(height / (2 fy s)); window centre ((width − 1 − 2 cx') / width, (2 cy' − height + 1) / height).
 * Distortion is not rendered (an ideal pinhole with fy; fx is taken equal to fy). */
CameraSetup pinholeSetup(const CameraModel& model, const Pose& tof_to_camera, int width, int height);

/** \brief Orbit around `centre`: the ToF's viewing direction (+z, up −y) turned by azimuth about the up axis
 * and elevation about the right axis; the eye at a distance where a sphere of `radius` fills the 30° view. */
CameraSetup orbitSetup(const std::array<double, 3>& centre, double radius, double azimuth_deg, double elevation_deg);

/** \brief Thinning of large clouds before they go to VTK (llvmpipe's cost grows with the point count, not the
 * image size): of the points projecting into the same pixel of a width × height view of `camera`, keeps the
 * nearest (the one the depth test shows at point size 1), in input order. Points behind the camera or more than
 * `margin` pixels outside the image are dropped. The projection is VTK's (view angle, window centre). */
PointSet nearestPerPixel(const PointSet& points, const CameraSetup& camera, int width, int height, int margin);

/** \brief The point size that closes the surface of a ToF cloud in a view of `height` pixels: the 90th percentile,
 * over the points, of the image spacing of two neighbouring ToF pixels there, f_view / tof_fx · |p| / |p − eye| (the
 * ToF at the origin; f_view from the camera's vertical view angle), rounded up and clamped to 1 … 16. A
 * 176 × 144 frame seen from a 1024 × 768 colour camera gets about 5 px, its own ToF view at 704 × 576 4 px. */
int footprintPointSize(const std::vector<PointSet>& sets, const CameraSetup& camera, int height, double tof_fx);
/// Clouds with more than this many points per output pixel are thinned with nearestPerPixel.
constexpr double kThinningPointsPerPixel = 2.0;

/// Centroid and largest distance from it of the finite points of all sets (throws if there are none).
void boundingSphere(const std::vector<PointSet>& sets, std::array<double, 3>& centre, double& radius);

}  // namespace tricam::view
