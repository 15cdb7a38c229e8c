// tricam — PCL's own answers to mixed (flying) ToF pixels, scored like tricam's detector on the virtual rig.
#pragma once

#include <string>
#include <vector>

#include <tricam/eval/eval.h>
#include <tricam/eval/scene_eval.h>

namespace tricam {

/// pcl::IntegralImageNormalEstimation's normal estimation method, as the baseline uses it.
enum class BaselineNormalMethod { kAverage3dGradient, kCovarianceMatrix };
const char* toString(BaselineNormalMethod m);

/** \brief One setting of the pcl::ShadowPoints baseline. Normals come from pcl::IntegralImageNormalEstimation on
 * the organized ToF cloud (border policy mirror, so the image border keeps its normals); ShadowPoints removes a
 * point when |n·p| < threshold (metres; the sensor sits at the origin), and a point whose normal is NaN (the
 * estimation gives up where the depth changes by more than max_depth_change·z inside the window). The removed
 * points are the predictions. */
struct ShadowPointsSetting {
  BaselineNormalMethod method = BaselineNormalMethod::kAverage3dGradient;
  float smoothing = 10.0f;        ///< setNormalSmoothingSize, pixels
  float max_depth_change = 0.02f; ///< setMaxDepthChangeFactor
  float threshold = 0.1f;         ///< ShadowPoints::setThreshold, metres
};

/** \brief One setting of the organized-edge baseline: pcl::OrganizedEdgeBase (the points-only organized edge
 * detector) labels a point occluding or occluded when a neighbour's depth differs by more than threshold·z, looking
 * across up to `neighbours` invalid pixels; with `nan_boundary` it also labels points next to invalid pixels with no
 * valid point beyond. The labelled points are the predictions. */
struct OrganizedEdgeSetting {
  float threshold = 0.02f;  ///< setDepthDisconThreshold (relative to depth)
  int neighbours = 50;      ///< setMaxSearchNeighbors
  bool nan_boundary = false;
};

template <class Setting>
struct BaselineRow {
  Setting setting;
  Scores scores;  ///< against the ground truth's mixed pixels, over all points with depth
};

struct MixedBaselinesResult {
  std::vector<BaselineRow<ShadowPointsSetting>> shadowpoints;
  std::vector<BaselineRow<OrganizedEdgeSetting>> organized_edge;
};

/// Methods {average 3D gradient, covariance matrix} × smoothing {3, 5, 10, 20} × max depth change {0.02 (the PCL
/// tutorial's), 0.05, 0.2, 1 (no NaN band at depth edges)} × threshold {0 … 0.5 m}.
std::vector<ShadowPointsSetting> shadowPointsGrid();
/// Threshold {0.01 … 0.5} × neighbours {3, 10, 50} × NaN boundary {off, on}.
std::vector<OrganizedEdgeSetting> organizedEdgeGrid();

/// Runs both baselines at every setting of the grids on the frames' organized ToF clouds and scores them.
MixedBaselinesResult evaluateMixedBaselines(const std::vector<RenderedFrame>& frames,
                                            const std::vector<ShadowPointsSetting>& shadow_grid,
                                            const std::vector<OrganizedEdgeSetting>& edge_grid);

/// Index of the row with the highest F1 (the first of equals); rows must not be empty.
template <class Setting>
std::size_t bestRow(const std::vector<BaselineRow<Setting>>& rows) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].scores.f1() > rows[best].scores.f1()) best = k;
  return best;
}

}  // namespace tricam
