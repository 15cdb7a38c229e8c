// tricam::PointFused with PCL's own templated algorithms and PCD I/O.
// PCL's algorithms on a custom point type need their implementation headers: PCL_NO_PRECOMPILE before any
// PCL include (PCL's documented rule for custom point types).
#define PCL_NO_PRECOMPILE
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <pcl/filters/passthrough.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>

#include <tricam/cloud/cloud.h>
#include <tricam/cloud/point_types.h>

namespace {

using tricam::PointFused;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

pcl::PointCloud<PointFused>::Ptr sampleCloud() {
  // 8 × 4 organized cloud; source cycles 0, 1, 2, 3; every seventh point has no depth.
  pcl::PointCloud<PointFused>::Ptr cloud(new pcl::PointCloud<PointFused>(8, 4));
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    PointFused& p = (*cloud)[i];
    const bool valid = i % 7 != 3;
    p.x = valid ? 0.01f * i : kNaN;
    p.y = valid ? -0.02f * i : kNaN;
    p.z = valid ? 1.0f + 0.001f * i : kNaN;
    p.source = valid ? static_cast<float>(i % 4) : 0.0f;
    p.visible = static_cast<float>((i * 5) % 8);
    p.occluded = static_cast<float>((i * 3) % 4);
    p.rgba = valid && p.source > 0 ? (0xFF000000u | static_cast<std::uint32_t>(i * 0x010203u)) : 0u;
    p.amplitude = static_cast<float>(i) * 1.5f;
    p.confidence = i % 2 ? kNaN : 0.25f * i;
  }
  cloud->is_dense = false;
  return cloud;
}

bool sameFloat(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

TEST(PointFused, LayoutAndFields) {
  static_assert(sizeof(PointFused) % 16 == 0, "EIGEN_ALIGN16");
  std::vector<pcl::PCLPointField> fields;
  pcl::for_each_type<pcl::traits::fieldList<PointFused>::type>(pcl::detail::FieldAdder<PointFused>(fields));
  std::vector<std::string> names;
  for (const auto& f : fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "rgba", "visible", "occluded", "source", "amplitude",
                                             "confidence", "mixed"}));
  PointFused p;
  p.r = 10;
  p.g = 20;
  p.b = 30;
  p.a = 255;
  EXPECT_EQ(p.rgba, 0xFF0A141Eu);
}

TEST(PointFused, PassThroughOnSourceField) {
  const auto cloud = sampleCloud();
  pcl::PassThrough<PointFused> pass(true);
  pass.setInputCloud(cloud);
  pass.setFilterFieldName("source");
  pass.setFilterLimits(1.5f, 2.5f);
  pcl::Indices kept;
  pass.filter(kept);
  pcl::Indices expected;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (std::isfinite((*cloud)[i].z) && (*cloud)[i].source == 2.0f) expected.push_back(static_cast<int>(i));
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(kept, expected);
  // Negative: everything else that has finite xyz.
  pass.setNegative(true);
  pass.filter(kept);
  for (int i : kept) {
    EXPECT_NE((*cloud)[i].source, 2.0f);
    EXPECT_TRUE(std::isfinite((*cloud)[i].z));
  }
  std::size_t finite = 0;
  for (const auto& p : *cloud) finite += std::isfinite(p.z);
  EXPECT_EQ(kept.size() + expected.size(), finite);
  // The cloud output variant keeps the extra fields.
  pass.setNegative(false);
  pcl::PointCloud<PointFused> out;
  pass.filter(out);
  ASSERT_EQ(out.size(), expected.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].source, 2.0f);
    EXPECT_EQ(out[k].amplitude, (*cloud)[expected[k]].amplitude);
    EXPECT_EQ(out[k].rgba, (*cloud)[expected[k]].rgba);
  }
}

TEST(PointFused, BinaryPcdRoundTrip) {
  const auto cloud = sampleCloud();
  const std::string path = testing::TempDir() + "tricam_test_fused.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, *cloud), 0);
  pcl::PointCloud<PointFused> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  EXPECT_EQ(back.width, cloud->width);
  EXPECT_EQ(back.height, cloud->height);
  EXPECT_FALSE(back.is_dense);
  ASSERT_EQ(back.size(), cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const PointFused &a = (*cloud)[i], &b = back[i];
    EXPECT_TRUE(sameFloat(a.x, b.x)) << i;
    EXPECT_TRUE(sameFloat(a.y, b.y)) << i;
    EXPECT_TRUE(sameFloat(a.z, b.z)) << i;
    EXPECT_EQ(a.rgba, b.rgba) << i;
    EXPECT_EQ(a.visible, b.visible) << i;
    EXPECT_EQ(a.occluded, b.occluded) << i;
    EXPECT_EQ(a.source, b.source) << i;
    EXPECT_EQ(a.amplitude, b.amplitude) << i;
    EXPECT_TRUE(sameFloat(a.confidence, b.confidence)) << i;
  }
  // The header names the fields, so pcl tools can filter on them.
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0);
  bool has_source = false;
  for (const auto& f : blob.fields) has_source |= f.name == "source";
  EXPECT_TRUE(has_source);
  std::remove(path.c_str());
}

}  // namespace

namespace {

// Under MixedPolicy::kDrop the mixed points' xyz are NaN in both cloud types, which stay organized; the
// validity type carries the mixed flag under every policy.
TEST(CloudBuilders, MixedPointsAreDroppedOrFlagged) {
  const int w = 20, h = 3;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<float> x(n, 0.1f), y(n, 0.2f), z(n, 1.5f);
  tricam::FusedFrame f;
  f.rgba.assign(n, 0xff112233u);
  f.visible.assign(n, 1);
  f.occluded.assign(n, 0);
  f.source.assign(n, 1);
  f.mixed.assign(n, 0);
  f.mixed[25] = 1;
  const tricam::XyzView xyz = tricam::planarXyz(x.data(), y.data(), z.data(), w, h);
  for (const auto policy : {tricam::MixedPolicy::kKeep, tricam::MixedPolicy::kDrop}) {
    f.mixed_policy = policy;
    pcl::PointCloud<pcl::PointXYZRGBA> rgba;
    tricam::toPointCloud(xyz, f, rgba);
    pcl::PointCloud<tricam::PointFused> fused;
    tricam::toPointCloud(xyz, f, nullptr, nullptr, fused);
    ASSERT_EQ(rgba.width, 20u);
    ASSERT_EQ(fused.height, 3u);
    const bool drop = policy == tricam::MixedPolicy::kDrop;
    EXPECT_EQ(std::isnan(rgba.points[25].z), drop);
    EXPECT_EQ(std::isnan(fused.points[25].x), drop);
    EXPECT_FALSE(std::isnan(rgba.points[24].z));
    EXPECT_EQ(fused.points[25].mixed, 1.0f);
    EXPECT_EQ(fused.points[24].mixed, 0.0f);
  }
}

}  // namespace
