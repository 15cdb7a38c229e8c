// tricam — PCL's ShadowPoints and organized-edge detection as mixed-pixel baselines (see mixed_baselines.h).
#include <tricam/eval/mixed_baselines.h>

#include <cmath>
#include <limits>

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/organized_edge_detection.h>
#include <pcl/filters/shadowpoints.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/organized.h>

namespace tricam {

const char* toString(BaselineNormalMethod m) {
  return m == BaselineNormalMethod::kAverage3dGradient ? "average_3d_gradient" : "covariance_matrix";
}

std::vector<ShadowPointsSetting> shadowPointsGrid() {
  std::vector<ShadowPointsSetting> grid;
  for (BaselineNormalMethod m : {BaselineNormalMethod::kAverage3dGradient, BaselineNormalMethod::kCovarianceMatrix})
    for (float s : {3.0f, 5.0f, 10.0f, 20.0f})
      for (float d : {0.02f, 0.05f, 0.2f, 1.0f})
        for (float t : {0.0f, 0.02f, 0.05f, 0.1f, 0.15f, 0.2f, 0.3f, 0.5f}) grid.push_back({m, s, d, t});
  return grid;
}

std::vector<OrganizedEdgeSetting> organizedEdgeGrid() {
  std::vector<OrganizedEdgeSetting> grid;
  for (bool nan : {false, true})
    for (int k : {3, 10, 50})
      for (float t : {0.01f, 0.02f, 0.04f, 0.06f, 0.08f, 0.1f, 0.15f, 0.2f, 0.3f, 0.4f, 0.5f}) grid.push_back({t, k, nan});
  return grid;
}

namespace {

/// The frame's ToF points as an organized PCL cloud (NaN where the pixel has no depth).
pcl::PointCloud<pcl::PointXYZ>::Ptr organizedCloud(const TofImage& tof) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>(tof.width, tof.height));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < tof.size(); ++i) {
    pcl::PointXYZ& p = (*cloud)[i];
    if (std::isfinite(tof.z[i])) p = pcl::PointXYZ(tof.x[i], tof.y[i], tof.z[i]);
    else p = pcl::PointXYZ(nan, nan, nan);
  }
  cloud->is_dense = false;
  return cloud;
}

bool sameNormals(const ShadowPointsSetting& a, const ShadowPointsSetting& b) {
  return a.method == b.method && a.smoothing == b.smoothing && a.max_depth_change == b.max_depth_change;
}

pcl::PointCloud<pcl::Normal>::Ptr estimateNormals(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                                                  const ShadowPointsSetting& s) {
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(s.method == BaselineNormalMethod::kAverage3dGradient ? ne.AVERAGE_3D_GRADIENT
                                                                                     : ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(s.max_depth_change);
  ne.setNormalSmoothingSize(s.smoothing);
  // The default (ignore) leaves a smoothing-wide border without normals, which ShadowPoints would remove
  // wholesale; mirroring keeps the comparison about depth edges.
  ne.setBorderPolicy(ne.BORDER_POLICY_MIRROR);
  // pcl::Feature sets up an organized neighbour search, which fits a pinhole projection to the cloud; the
  // SR4000's lens distortion leaves a residual above its default tolerance (1e-4 per point) and it prints an
  // error. Integral-image estimation never queries the search, so a looser tolerance only quiets that message.
  ne.setSearchMethod(pcl::search::OrganizedNeighbor<pcl::PointXYZ>::Ptr(
      new pcl::search::OrganizedNeighbor<pcl::PointXYZ>(false, 1e-2f)));
  ne.setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  ne.compute(*normals);
  return normals;
}

/// Adds one frame's predictions (1 = predicted mixed) to `scores`, over the points with depth.
void score(const RenderedFrame& rf, const std::vector<std::uint8_t>& predicted, Scores& scores) {
  for (std::size_t i = 0; i < predicted.size(); ++i)
    if (std::isfinite(rf.frame.tof.z[i])) scores.add(rf.truth.tof.mixed[i] != 0, predicted[i] != 0);
}

}  // namespace

MixedBaselinesResult evaluateMixedBaselines(const std::vector<RenderedFrame>& frames,
                                            const std::vector<ShadowPointsSetting>& shadow_grid,
                                            const std::vector<OrganizedEdgeSetting>& edge_grid) {
  MixedBaselinesResult res;
  for (const ShadowPointsSetting& s : shadow_grid) res.shadowpoints.push_back({s, {}});
  for (const OrganizedEdgeSetting& s : edge_grid) res.organized_edge.push_back({s, {}});
  for (const RenderedFrame& rf : frames) {
    const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = organizedCloud(rf.frame.tof);
    const std::size_t n = cloud->size();
    std::vector<std::uint8_t> predicted(n);

    // Normals once per distinct estimation setting; the threshold sweep reuses them.
    std::vector<std::pair<ShadowPointsSetting, pcl::PointCloud<pcl::Normal>::Ptr>> normals;
    for (auto& row : res.shadowpoints) {
      pcl::PointCloud<pcl::Normal>::Ptr nrm;
      for (const auto& c : normals)
        if (sameNormals(c.first, row.setting)) nrm = c.second;
      if (!nrm) {
        nrm = estimateNormals(cloud, row.setting);
        normals.emplace_back(row.setting, nrm);
      }
      pcl::ShadowPoints<pcl::PointXYZ, pcl::Normal> sp(true);  // true: keep the removed indices
      sp.setInputCloud(cloud);
      sp.setNormals(nrm);
      sp.setThreshold(row.setting.threshold);
      pcl::Indices kept;
      sp.filter(kept);
      std::fill(predicted.begin(), predicted.end(), 0);
      for (const auto i : *sp.getRemovedIndices()) predicted[static_cast<std::size_t>(i)] = 1;
      score(rf, predicted, row.scores);
    }

    for (auto& row : res.organized_edge) {
      pcl::OrganizedEdgeBase<pcl::PointXYZ, pcl::Label> oed;
      oed.setInputCloud(cloud);
      oed.setDepthDisconThreshold(row.setting.threshold);
      oed.setMaxSearchNeighbors(row.setting.neighbours);
      int types = oed.EDGELABEL_OCCLUDING | oed.EDGELABEL_OCCLUDED;
      if (row.setting.nan_boundary) types |= oed.EDGELABEL_NAN_BOUNDARY;
      oed.setEdgeType(types);
      pcl::PointCloud<pcl::Label> labels;
      std::vector<pcl::PointIndices> label_indices;
      oed.compute(labels, label_indices);
      for (std::size_t i = 0; i < n; ++i) predicted[i] = labels[i].label != 0;
      score(rf, predicted, row.scores);
    }
  }
  return res;
}

}  // namespace tricam
