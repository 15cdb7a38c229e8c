// tricam-view — offscreen VTK rendering of point sets into images. The only unit that includes VTK.
#pragma once

#include <memory>

#include <opencv2/core/mat.hpp>

#include <tricam/view/scene.h>

namespace tricam::view {

/** \brief One offscreen VTK render window (vtkXOpenGLRenderWindow: needs an X display, see XServer) reused for
 * every panel. Points are drawn unlit as squares of `point_size` pixels in their exact colours, no
 * anti-aliasing. */
class OffscreenRenderer {
 public:
  OffscreenRenderer(int width, int height, Rgb background, double point_size);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Renders `points` seen by `camera`; returns a width × height BGR image (row 0 at the top). Throws
  /// std::runtime_error if VTK returns an image of another size.
  cv::Mat render(const PointSet& points, const CameraSetup& camera);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tricam::view
