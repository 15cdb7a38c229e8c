// tricam-view — 2-D products without VTK: the organized cloud as an image, and the composed output image
// (panels side by side, titles, legend). OpenCV only; needs no X display.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <tricam/view/categories.h>
#include <tricam/view/cloud.h>

namespace tricam::view {

/** \brief The organized cloud at its own resolution, each point a scale × scale block (BGR, CV_8UC3): pixel
 * (u, v) shows colours[v · width + u]; points with non-finite x/y/z show `background`. The paper's Fig. 3c
 * (mode rgb) and the occlusion-mask overlay (mode overlay). Throws InputError if the cloud is not organized. */
cv::Mat gridImage(const Cloud& cloud, const std::vector<Rgb>& colours, Rgb background, int scale);

/// Geometry of the composed image. Panel k occupies x ∈ [k · panel_width, (k + 1) · panel_width),
/// y ∈ [title_height, title_height + panel_height); the legend strip is below, legend_height high.
struct Layout {
  int panel_width = 0, panel_height = 0;
  int title_height = 0;   ///< kTitleHeight when titles are given, else 0
  int legend_height = 0;  ///< 0 without legend
  int width = 0, height = 0;
};
constexpr int kTitleHeight = 28;

/** \brief Puts equally sized panels side by side (smaller ones are padded with the background, top-left
 * aligned), a title strip above when `titles` is non-empty (one per panel) and the legend strip below when
 * `legend` is non-empty. Text is white on dark backgrounds, black on light ones. */
cv::Mat compose(const std::vector<cv::Mat>& panels, const std::vector<std::string>& titles, const Legend& legend,
                Rgb background, Layout* layout = nullptr);

/// BGR pixel of a CV_8UC3 image as Rgb (for tests and checks).
Rgb pixelAt(const cv::Mat& bgr, int x, int y);

}  // namespace tricam::view
