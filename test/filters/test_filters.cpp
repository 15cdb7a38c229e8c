// PCL occlusion filters and organized-cloud conversion on the synthetic scene (see synthetic_scene.h).
// Uses the explicit instantiations in tricam_filters (no PCL_NO_PRECOMPILE here).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <tricam/cloud/cloud.h>
#include <tricam/filters/camera_occlusion.h>
#include <tricam/filters/mixed_pixel_filter.h>
#include <tricam/core/fusion.h>
#include <tricam/cloud/point_types.h>

#include "synthetic_scene.h"

namespace {

using namespace tricam;
using tricam_test::Scene;

const Scene& scene() {
  static const Scene s = tricam_test::makeScene();
  return s;
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr sceneCloud() {
  const Scene& s = scene();
  typename pcl::PointCloud<PointT>::Ptr cloud(new pcl::PointCloud<PointT>(s.width, s.height));
  for (std::size_t i = 0; i < s.size(); ++i) {
    (*cloud)[i].x = s.x[i];
    (*cloud)[i].y = s.y[i];
    (*cloud)[i].z = s.z[i];
  }
  cloud->is_dense = false;
  return cloud;
}

std::set<int> toSet(const pcl::Indices& idx) { return std::set<int>(idx.begin(), idx.end()); }

std::set<int> where(const std::vector<std::uint8_t>& flags) {
  std::set<int> out;
  for (std::size_t i = 0; i < flags.size(); ++i)
    if (flags[i]) out.insert(static_cast<int>(i));
  return out;
}

std::set<int> invalidSet() {
  std::vector<std::uint8_t> inv(scene().size());
  for (std::size_t i = 0; i < inv.size(); ++i) inv[i] = !scene().valid[i];
  return where(inv);
}

std::set<int> unite(std::set<int> a, const std::set<int>& b) {
  a.insert(b.begin(), b.end());
  return a;
}

template <typename Filter>
void setCameraOf(Filter& f, int cam) {
  const Scene& s = scene();
  f.setCamera(s.rig.cameras[cam].model, s.rig.cameras[cam].pose, s.rig.tof.fx);
}

// Runs a filter on the scene for camera `cam` and checks kept/removed against the ground truth: removed must
// equal occluded ∪ invalid (`exact`), or contain it with an F1 ≥ 0.9 on the occluded part (the z-buffer also
// takes the tie column described in synthetic_scene.h). Returns the kept set.
template <typename PointT, typename Filter>
std::set<int> checkFilter(Filter& f, int cam, bool exact) {
  const Scene& s = scene();
  const auto cloud = sceneCloud<PointT>();
  f.setInputCloud(cloud);
  setCameraOf(f, cam);
  pcl::Indices kept;
  f.filter(kept);
  const std::set<int> k = toSet(kept);
  const std::set<int> removed = toSet(*f.getRemovedIndices());
  EXPECT_EQ(k.size(), kept.size()) << "duplicates in kept";
  EXPECT_EQ(removed.size(), f.getRemovedIndices()->size()) << "duplicates in removed";
  EXPECT_EQ(k.size() + removed.size(), s.size());
  for (int i : k) {
    EXPECT_EQ(removed.count(i), 0u) << i;
  }
  // Removed = occluded ∪ invalid; kept = everything else (every valid point projects into the image).
  const std::set<int> expected_removed = unite(where(s.gt_occluded[cam]), invalidSet());
  if (exact) {
    EXPECT_EQ(removed, expected_removed) << f.getClassName() << " camera " << cam;
  } else {
    for (int i : expected_removed) EXPECT_EQ(removed.count(i), 1u) << f.getClassName() << " camera " << cam << ": " << i;
    std::vector<std::uint8_t> pred(s.size(), 0);
    for (int i : removed) pred[i] = 1;
    const auto score = tricam_test::scoreOcclusion(pred, s.gt_occluded[cam], s.valid);
    EXPECT_GE(score.f1(), 0.9) << f.getClassName() << " camera " << cam;
  }
  const auto& st = f.getStatus();
  EXPECT_EQ(st.size(), s.size());
  for (int i : k) {
    EXPECT_EQ(st[i], kVisible) << i;
  }
  for (int i : removed) {
    EXPECT_NE(st[i], kVisible) << i;
  }
  return k;
}

TEST(OrderConstraintOcclusionFilter, KeepsVisibleRemovesOccludedAndNaN) {
  for (int cam = 0; cam < 2; ++cam) {
    OrderConstraintOcclusion<pcl::PointXYZRGBA> f(true);
    EXPECT_EQ(f.getClassName(), "OrderConstraintOcclusion");
    checkFilter<pcl::PointXYZRGBA>(f, cam, true);
  }
}

TEST(ZBufferOcclusionFilter, KeepsVisibleRemovesOccludedAndNaN) {
  for (int cam = 0; cam < 2; ++cam) {
    ZBufferOcclusion<pcl::PointXYZRGBA> f(true);
    EXPECT_EQ(f.getClassName(), "ZBufferOcclusion");
    checkFilter<pcl::PointXYZRGBA>(f, cam, false);
  }
}

TEST(OrderConstraintOcclusionFilter, PaperModeAlsoFindsTheShadow) {
  OrderConstraintOcclusion<pcl::PointXYZRGBA> f(true);
  f.setMethod(OcclusionMethod::kPaper);
  f.setAlpha(0.0f);
  f.setInputCloud(sceneCloud<pcl::PointXYZRGBA>());
  setCameraOf(f, 0);
  pcl::Indices kept;
  f.filter(kept);
  std::vector<std::uint8_t> pred(scene().size(), 0);
  for (int i : *f.getRemovedIndices()) pred[i] = scene().valid[i];
  const auto score = tricam_test::scoreOcclusion(pred, scene().gt_occluded[0], scene().valid);
  EXPECT_GE(score.f1(), 0.9) << "tp " << score.tp << " fp " << score.fp << " fn " << score.fn;
  EXPECT_THROW(f.setMethod(OcclusionMethod::kZBuffer), std::invalid_argument);
}

template <typename Filter>
void checkKeepOrganized(Filter& f) {
  const Scene& s = scene();
  const auto cloud = sceneCloud<pcl::PointXYZRGBA>();
  for (std::size_t i = 0; i < s.size(); ++i) (*cloud)[i].rgba = 0xFF112233u;
  f.setInputCloud(cloud);
  setCameraOf(f, 0);
  pcl::Indices kept;
  f.filter(kept);
  const std::set<int> removed = toSet(*f.getRemovedIndices());
  for (int i : unite(where(s.gt_occluded[0]), invalidSet())) EXPECT_EQ(removed.count(i), 1u) << i;
  f.setKeepOrganized(true);
  pcl::PointCloud<pcl::PointXYZRGBA> out;
  f.filter(out);
  EXPECT_EQ(out.width, cloud->width);
  EXPECT_EQ(out.height, cloud->height);
  ASSERT_EQ(out.size(), cloud->size());
  EXPECT_FALSE(out.is_dense);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& p = out[i];
    if (removed.count(static_cast<int>(i))) {
      EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z)) << i;
    } else {
      EXPECT_EQ(p.x, (*cloud)[i].x) << i;
      EXPECT_EQ(p.y, (*cloud)[i].y) << i;
      EXPECT_EQ(p.z, (*cloud)[i].z) << i;
    }
    EXPECT_EQ(p.rgba, 0xFF112233u) << i;  // only xyz are overwritten
  }
}

TEST(OrderConstraintOcclusionFilter, KeepOrganized) {
  OrderConstraintOcclusion<pcl::PointXYZRGBA> f(true);
  checkKeepOrganized(f);
}

TEST(ZBufferOcclusionFilter, KeepOrganized) {
  ZBufferOcclusion<pcl::PointXYZRGBA> f(true);
  checkKeepOrganized(f);
}

TEST(OrderConstraintOcclusionFilter, NegativeKeepsOccluded) {
  const Scene& s = scene();
  for (int cam = 0; cam < 2; ++cam) {
    OrderConstraintOcclusion<pcl::PointXYZRGBA> f(true);
    f.setInputCloud(sceneCloud<pcl::PointXYZRGBA>());
    setCameraOf(f, cam);
    f.setNegative(true);
    pcl::Indices kept;
    f.filter(kept);
    EXPECT_EQ(toSet(kept), where(s.gt_occluded[cam])) << "camera " << cam;
    // Non-finite points stay removed.
    const std::set<int> removed = toSet(*f.getRemovedIndices());
    for (int i : invalidSet()) EXPECT_EQ(removed.count(i), 1u) << i;
    EXPECT_EQ(kept.size() + removed.size(), s.size());
  }
}

TEST(OrderConstraintOcclusionFilter, KeptSetEqualsFuserVisibility) {
  const Scene& s = scene();
  Fuser fuser(s.rig);
  FusedFrame fused;
  fuser.allocate(fused);
  fuser.fuse(s.view(), s.imageViews(), fused);
  for (int cam = 0; cam < 2; ++cam) {
    OrderConstraintOcclusion<pcl::PointXYZRGBA> f;
    f.setInputCloud(sceneCloud<pcl::PointXYZRGBA>());
    setCameraOf(f, cam);
    f.setParameters(fuser.options().occlusion);
    pcl::Indices kept;
    f.filter(kept);
    std::set<int> fuser_visible;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (fused.visible[i] & (1u << cam)) fuser_visible.insert(static_cast<int>(i));
    EXPECT_EQ(toSet(kept), fuser_visible) << "camera " << cam;
    EXPECT_FALSE(fuser_visible.empty());
  }
  // Same for the z-buffer detector.
  FusionOptions opt;
  opt.occlusion.method = OcclusionMethod::kZBuffer;
  fuser.setOptions(opt);
  fuser.fuse(s.view(), s.imageViews(), fused);
  for (int cam = 0; cam < 2; ++cam) {
    ZBufferOcclusion<pcl::PointXYZRGBA> f;
    f.setInputCloud(sceneCloud<pcl::PointXYZRGBA>());
    setCameraOf(f, cam);
    pcl::Indices kept;
    f.filter(kept);
    std::set<int> fuser_visible;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (fused.visible[i] & (1u << cam)) fuser_visible.insert(static_cast<int>(i));
    EXPECT_EQ(toSet(kept), fuser_visible) << "camera " << cam;
  }
}

TEST(CameraOcclusionFilters, OtherPointTypes) {
  // PointXYZ and PointFused give the same kept sets as PointXYZRGBA (the stride differs: 4 and 12 floats).
  for (int cam = 0; cam < 2; ++cam) {
    {
      OrderConstraintOcclusion<pcl::PointXYZ> f(true);
      checkFilter<pcl::PointXYZ>(f, cam, true);
      ZBufferOcclusion<pcl::PointXYZ> z(true);
      checkFilter<pcl::PointXYZ>(z, cam, false);
    }
    {
      OrderConstraintOcclusion<PointFused> f(true);
      checkFilter<PointFused>(f, cam, true);
      ZBufferOcclusion<PointFused> z(true);
      checkFilter<PointFused>(z, cam, false);
    }
  }
  OrderConstraintOcclusion<PointFused> f;
  const auto cloud = sceneCloud<PointFused>();
  f.setInputCloud(cloud);
  setCameraOf(f, 1);
  f.setKeepOrganized(true);
  pcl::PointCloud<PointFused> out;
  f.filter(out);
  EXPECT_EQ(out.width, 176u);
  EXPECT_EQ(out.height, 144u);
}

TEST(CameraOcclusionFilters, KeepOutsideAndInputErrors) {
  // Move the right camera so that part of the cloud projects outside its image.
  const Scene& s = scene();
  Pose shifted = s.rig.cameras[1].pose;
  shifted.t[0] = -0.6;  // camera centre at x = +0.6 m
  OrderConstraintOcclusion<pcl::PointXYZ> f(true);
  f.setInputCloud(sceneCloud<pcl::PointXYZ>());
  f.setCamera(s.rig.cameras[1].model, shifted, s.rig.tof.fx);
  pcl::Indices kept;
  f.filter(kept);
  std::size_t outside = 0;
  for (auto st : f.getStatus()) outside += st == kOutside;
  ASSERT_GT(outside, 0u);
  for (int i : kept) EXPECT_EQ(f.getStatus()[i], kVisible);
  const std::size_t kept_default = kept.size();
  f.setKeepOutside(true);
  f.filter(kept);
  EXPECT_EQ(kept.size(), kept_default + outside);
  // An invalid camera is rejected with a message naming the filter.
  CameraModel bad = s.rig.cameras[1].model;
  bad.fx = -1;
  try {
    f.setCamera(bad, shifted);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("OrderConstraintOcclusion"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos) << e.what();
  }
  // An unorganized cloud gives no output.
  pcl::PointCloud<pcl::PointXYZ>::Ptr flat(new pcl::PointCloud<pcl::PointXYZ>);
  *flat = *sceneCloud<pcl::PointXYZ>();
  flat->width = static_cast<std::uint32_t>(flat->size());
  flat->height = 1;
  f.setInputCloud(flat);
  f.filter(kept);
  EXPECT_TRUE(kept.empty());
}

// ---- toPointCloud ----

class CloudConversion : public ::testing::Test {
 protected:
  void SetUp() override {
    Fuser fuser(scene().rig);
    fuser.allocate(fused_);
    fuser.fuse(scene().view(), scene().imageViews(), fused_);
  }
  FusedFrame fused_;
};

TEST_F(CloudConversion, PointXYZRGBA) {
  const Scene& s = scene();
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  toPointCloud(s.view(), fused_, cloud);
  EXPECT_EQ(cloud.width, 176u);
  EXPECT_EQ(cloud.height, 144u);
  EXPECT_TRUE(cloud.isOrganized());
  EXPECT_FALSE(cloud.is_dense);
  ASSERT_EQ(cloud.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& p = cloud[i];
    if (!s.valid[i]) {
      EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z)) << i;  // also the zero-depth pixel
      EXPECT_EQ(p.a, 0) << i;
      continue;
    }
    EXPECT_EQ(p.x, s.x[i]);
    EXPECT_EQ(p.y, s.y[i]);
    EXPECT_EQ(p.z, s.z[i]);
    EXPECT_EQ(p.a, 255) << i;
    EXPECT_EQ(p.rgba, fused_.rgba[i]);
    if (s.gt_occluded[0][i]) {  // compensated from the right (blue) camera
      EXPECT_EQ(p.b, 255);
      EXPECT_EQ(p.r, 0);
    } else {
      EXPECT_EQ(p.r, 255);
      EXPECT_EQ(p.b, 0);
    }
  }
  // A second conversion into the same cloud reuses it.
  toPointCloud(s.view(), fused_, cloud);
  EXPECT_EQ(cloud.size(), s.size());
}

// Every kind of input value, in a cloud whose size is not a multiple of the vector paths' 16 points (the
// wide path takes the first 32 points, the per-point loop the last 3): xyz copied or NaN, colours copied, and
// data[3] = 1 as PCL's constructors leave it.
TEST(CloudConversionValues, InvalidDepthsAndTailPoints) {
  const int w = 7, h = 5, n = w * h;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> x(n), y(n), z(n);
  FusedFrame fused;
  fused.rgba.resize(n);
  const float bad_z[] = {0.0f, -0.0f, -1.0f, nan, inf, -inf};
  for (int i = 0; i < n; ++i) {
    x[i] = 0.25f * i - 3.0f;
    y[i] = -0.5f * i;
    z[i] = 0.5f + 0.1f * i;
    fused.rgba[i] = 0xff000000u | static_cast<std::uint32_t>(i * 0x010203);
  }
  for (int k = 0; k < 6; ++k) z[3 * k + 1] = bad_z[k];  // spread over both paths
  x[20] = nan;
  y[25] = inf;
  z[33] = nan;  // in the tail
  x[34] = -inf;
  XyzView v;
  v.x = x.data();
  v.y = y.data();
  v.z = z.data();
  v.width = w;
  v.height = h;
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  toPointCloud(v, fused, cloud);
  ASSERT_EQ(cloud.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(cloud.width, 7u);
  EXPECT_EQ(cloud.height, 5u);
  for (int i = 0; i < n; ++i) {
    const bool ok = z[i] > 0.0f && std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]);
    const auto& p = cloud[i];
    if (ok) {
      EXPECT_EQ(p.x, x[i]) << i;
      EXPECT_EQ(p.y, y[i]) << i;
      EXPECT_EQ(p.z, z[i]) << i;
    } else {
      EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z)) << i;
    }
    EXPECT_EQ(p.rgba, fused.rgba[i]) << i;
    if (i < 32) {
      EXPECT_EQ(p.data[3], 1.0f) << i;  // the wide path writes whole points
    }
  }
}

TEST_F(CloudConversion, PointFusedFields) {
  const Scene& s = scene();
  std::vector<float> amplitude(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) amplitude[i] = static_cast<float>(i % 1000);
  pcl::PointCloud<PointFused> cloud;
  toPointCloud(s.view(), fused_, amplitude.data(), nullptr, cloud);
  EXPECT_EQ(cloud.width, 176u);
  EXPECT_EQ(cloud.height, 144u);
  EXPECT_FALSE(cloud.is_dense);
  ASSERT_EQ(cloud.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const PointFused& p = cloud[i];
    EXPECT_EQ(p.amplitude, amplitude[i]);
    EXPECT_TRUE(std::isnan(p.confidence));
    EXPECT_EQ(p.rgba, fused_.rgba[i]);
    EXPECT_EQ(p.visible, static_cast<float>(fused_.visible[i]));
    EXPECT_EQ(p.occluded, static_cast<float>(fused_.occluded[i]));
    EXPECT_EQ(p.source, static_cast<float>(fused_.source[i]));
    if (!s.valid[i]) {
      EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z));
      EXPECT_EQ(p.source, 0.0f);
      EXPECT_EQ(p.visible, 0.0f);
      EXPECT_EQ(p.a, 0);
    } else if (s.gt_occluded[0][i]) {
      EXPECT_EQ(p.visible, 2.0f);
      EXPECT_EQ(p.occluded, 1.0f);
      EXPECT_EQ(p.source, 2.0f);
    } else if (s.gt_occluded[1][i]) {
      EXPECT_EQ(p.visible, 1.0f);
      EXPECT_EQ(p.occluded, 2.0f);
      EXPECT_EQ(p.source, 1.0f);
    } else {
      EXPECT_EQ(p.visible, 3.0f);
      EXPECT_EQ(p.occluded, 0.0f);
      EXPECT_EQ(p.source, 1.0f);
    }
  }
}

TEST_F(CloudConversion, PointXYZ) {
  const Scene& s = scene();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  toPointCloud(s.view(), cloud);
  EXPECT_EQ(cloud.width, 176u);
  EXPECT_EQ(cloud.height, 144u);
  EXPECT_FALSE(cloud.is_dense);
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_EQ(std::isnan(cloud[i].z), !s.valid[i]) << i;
  // xyzView of a PCL cloud reads the same points back with its stride.
  const XyzView v = xyzView(cloud);
  EXPECT_EQ(v.stride, 4);
  EXPECT_EQ(v.width, 176);
  EXPECT_EQ(v.height, 144);
  EXPECT_EQ(v.z[(s.index(60, 80)) * v.stride], s.z[s.index(60, 80)]);
  pcl::PointCloud<PointFused> fc(2, 1);
  EXPECT_EQ(xyzView(fc).stride, static_cast<std::ptrdiff_t>(sizeof(PointFused) / sizeof(float)));
}

}  // namespace

namespace {

/// A 30 × 20 organized cloud: a near board (z 1 m) left of column 15, a wall (2 m) right of it, and a flying
/// column between them at column 15 (z 1.5 m) on rows 4..15; (0, 0) has no depth.
template <typename PointT>
pcl::PointCloud<PointT> stepWithFlyingColumn() {
  pcl::PointCloud<PointT> c(30, 20);
  for (int r = 0; r < 20; ++r)
    for (int col = 0; col < 30; ++col) {
      const float z = col < 15 ? 1.0f : (col == 15 && r >= 4 && r < 16 ? 1.5f : 2.0f);
      PointT& p = c.at(col, r);
      p.x = (col - 15) * 0.01f * z;
      p.y = (r - 10) * 0.01f * z;
      p.z = z;
    }
  c.at(0, 0).x = c.at(0, 0).y = c.at(0, 0).z = std::numeric_limits<float>::quiet_NaN();
  c.is_dense = false;
  return c;
}

TEST(MixedPixelFilter, RemovesTheFlyingPointsOnlyAndKeepsTheCloudOrganizedOnRequest) {
  const auto cloud = stepWithFlyingColumn<pcl::PointXYZ>().makeShared();
  tricam::MixedPixelFilter<pcl::PointXYZ> f(true);
  f.setInputCloud(cloud);
  pcl::Indices kept;
  f.filter(kept);
  EXPECT_EQ(kept.size(), 600u - 12u - 1u);  // 12 flying points and the point without depth removed
  for (const auto i : kept) EXPECT_FALSE(i % 30 == 15 && i / 30 >= 4 && i / 30 < 16) << i;
  EXPECT_EQ(f.getRemovedIndices()->size(), 13u);
  f.setNegative(true);
  f.filter(kept);
  EXPECT_EQ(kept.size(), 12u);
  f.setNegative(false);
  f.setKeepOrganized(true);
  pcl::PointCloud<pcl::PointXYZ> out;
  f.filter(out);
  EXPECT_EQ(out.width, 30u);
  EXPECT_EQ(out.height, 20u);
  EXPECT_TRUE(std::isnan(out.at(15, 5).z));
  EXPECT_FALSE(std::isnan(out.at(14, 5).z));
  EXPECT_FALSE(std::isnan(out.at(16, 5).z));
  EXPECT_FALSE(out.is_dense);
}

TEST(MixedPixelFilter, UsesTheAmplitudeOfTheValidityTypeAndRejectsUnorganizedClouds) {
  auto cloud = stepWithFlyingColumn<tricam::PointFused>();
  for (auto& p : cloud.points) p.amplitude = 4000.0f;  // bright: the tolerance stays near the depth's
  tricam::MixedPixelFilter<tricam::PointFused> f;
  f.setInputCloud(cloud.makeShared());
  pcl::Indices kept;
  f.filter(kept);
  EXPECT_EQ(kept.size(), 587u);
  for (auto& p : cloud.points) p.amplitude = 2.0f;  // almost no signal: its noise hides any flying point
  f.setInputCloud(cloud.makeShared());
  f.filter(kept);
  EXPECT_EQ(kept.size(), 599u);
  pcl::PointCloud<pcl::PointXYZ>::Ptr flat(new pcl::PointCloud<pcl::PointXYZ>);
  flat->push_back(pcl::PointXYZ(0, 0, 1));
  tricam::MixedPixelFilter<pcl::PointXYZ> g;
  g.setInputCloud(flat);
  g.filter(kept);
  EXPECT_TRUE(kept.empty());
  tricam::MixedPixelParams bad;
  bad.depth_abs = -1.0f;
  EXPECT_THROW(g.setParameters(bad), std::invalid_argument);
}

}  // namespace
