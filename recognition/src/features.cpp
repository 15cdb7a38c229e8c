// tricam — segmentation and PCL shape descriptors: the only translation unit with PCL's slow feature,
// segmentation and search headers (all used with precompiled point types: PointXYZRGBA, PointXYZ, Normal).
#include <tricam/recognition/recognition.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <pcl/features/cvfh.h>
#include <pcl/features/esf.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/our_cvfh.h>
#include <pcl/features/vfh.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace tricam::recognition {

namespace {

bool inside(const pcl::PointXYZRGBA& p, const SegmentationParams& s) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.x >= s.roi_min.x() &&
         p.x <= s.roi_max.x() && p.y >= s.roi_min.y() && p.y <= s.roi_max.y() && p.z >= s.roi_min.z() &&
         p.z <= s.roi_max.z();
}

/// Removes the table: indices of `roi` (into `cloud`) that are above the plane by more than plane_distance.
std::vector<int> removeTable(const Cloud::ConstPtr& cloud, const std::vector<int>& roi, const SegmentationParams& s) {
  pcl::SACSegmentation<pcl::PointXYZRGBA> sac;
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(Eigen::Vector3f::UnitY());
  sac.setEpsAngle(s.plane_angle_deg * static_cast<float>(M_PI) / 180.f);
  sac.setDistanceThreshold(s.plane_distance);
  sac.setMaxIterations(s.plane_iterations);
  sac.setOptimizeCoefficients(true);
  sac.setInputCloud(cloud);
  pcl::IndicesPtr idx(new pcl::Indices(roi.begin(), roi.end()));
  sac.setIndices(idx);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  sac.segment(inliers, coeff);
  if (static_cast<int>(inliers.indices.size()) < s.min_plane_points || coeff.values.size() != 4) return roi;
  // Orient the plane so that the camera (the origin) is on its positive side: "above the table".
  float a = coeff.values[0], b = coeff.values[1], c = coeff.values[2], d = coeff.values[3];
  if (d < 0) {
    a = -a, b = -b, c = -c, d = -d;
  }
  std::vector<int> out;
  out.reserve(roi.size());
  for (int i : roi) {
    const auto& p = (*cloud)[i];
    if (a * p.x + b * p.y + c * p.z + d > s.plane_distance) out.push_back(i);
  }
  return out;
}

Eigen::Vector3f centroid(const Cloud& cloud, const pcl::Indices& idx) {
  Eigen::Vector3f c = Eigen::Vector3f::Zero();
  for (int i : idx) c += cloud[i].getVector3fMap();
  return c / static_cast<float>(std::max<std::size_t>(1, idx.size()));
}

float groundDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::hypot(a.x() - b.x(), a.z() - b.z());
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toXyz(const Cloud& object) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(object.size());
  for (const auto& p : object)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  return out;
}

template <class Sig>
std::vector<float> meanSignature(const pcl::PointCloud<Sig>& sigs, int n, const char* name) {
  if (sigs.empty()) throw SegmentationError(std::string(name) + ": no signature for this object");
  std::vector<float> out(n, 0.f);
  for (const auto& s : sigs)
    for (int k = 0; k < n; ++k) out[k] += s.histogram[k];
  for (float& v : out) v /= static_cast<float>(sigs.size());
  return out;
}

}  // namespace

std::vector<int> segmentObject(const Cloud& cloud_in, const SegmentationParams& s) {
  if (cloud_in.empty()) throw SegmentationError("segmentation: the cloud is empty");
  Cloud::Ptr cloud(new Cloud(cloud_in));
  std::vector<int> roi;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (inside((*cloud)[i], s)) roi.push_back(static_cast<int>(i));
  if (static_cast<int>(roi.size()) < s.min_cluster_points)
    throw SegmentationError("segmentation: " + std::to_string(roi.size()) +
                            " points inside the region of interest, too few for an object");
  const std::vector<int> above = removeTable(cloud, roi, s);
  if (static_cast<int>(above.size()) < s.min_cluster_points)
    throw SegmentationError("segmentation: nothing stands on the table inside the region of interest (" +
                            std::to_string(above.size()) + " points above the plane)");

  pcl::search::KdTree<pcl::PointXYZRGBA>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZRGBA>);
  pcl::IndicesPtr idx(new pcl::Indices(above.begin(), above.end()));
  tree->setInputCloud(cloud, idx);
  pcl::EuclideanClusterExtraction<pcl::PointXYZRGBA> ec;
  ec.setClusterTolerance(s.cluster_tolerance);
  ec.setMinClusterSize(s.min_cluster_points);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  ec.setIndices(idx);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  if (clusters.empty())
    throw SegmentationError("segmentation: no cluster of at least " + std::to_string(s.min_cluster_points) +
                            " points above the table");

  std::vector<Eigen::Vector3f> centres;
  for (const auto& c : clusters) centres.push_back(centroid(*cloud, c.indices));
  std::size_t best = 0;
  for (std::size_t i = 1; i < clusters.size(); ++i)
    if (groundDistance(centres[i], s.roi_centre) < groundDistance(centres[best], s.roi_centre)) best = i;
  std::vector<int> out;
  for (std::size_t i = 0; i < clusters.size(); ++i)
    if (i == best || groundDistance(centres[i], centres[best]) <= s.merge_radius)
      out.insert(out.end(), clusters[i].indices.begin(), clusters[i].indices.end());
  std::sort(out.begin(), out.end());
  return out;
}

Cloud::Ptr extractObject(const Cloud& cloud, const SegmentationParams& params) {
  const std::vector<int> idx = segmentObject(cloud, params);
  Cloud::Ptr out(new Cloud);
  out->reserve(idx.size());
  for (int i : idx) out->push_back(cloud[i]);
  return out;
}

std::vector<float> shapeDescriptor(const Cloud& object, ShapeDescriptor d, const ShapeParams& params) {
  const auto xyz = toXyz(object);
  if (xyz->size() < 10)
    throw SegmentationError("shape descriptor: " + std::to_string(xyz->size()) + " finite points, need at least 10");
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  if (d == ShapeDescriptor::kESF) {
    pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
    esf.setInputCloud(xyz);
    pcl::PointCloud<pcl::ESFSignature640> sig;
    esf.compute(sig);
    return meanSignature(sig, 640, "ESF");
  }
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(xyz);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(params.normal_radius);
  ne.setViewPoint(0.f, 0.f, 0.f);
  ne.compute(*normals);
  // Points whose normal could not be estimated (isolated) are dropped for the normal-based descriptors.
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr nrm(new pcl::PointCloud<pcl::Normal>);
  for (std::size_t i = 0; i < xyz->size(); ++i)
    if (std::isfinite((*normals)[i].normal_x)) {
      pts->push_back((*xyz)[i]);
      nrm->push_back((*normals)[i]);
    }
  if (pts->size() < 10) throw SegmentationError("shape descriptor: fewer than 10 points with a normal");
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree2(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::PointCloud<pcl::VFHSignature308> sig;
  switch (d) {
    case ShapeDescriptor::kVFH: {
      pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
      vfh.setInputCloud(pts);
      vfh.setInputNormals(nrm);
      vfh.setSearchMethod(tree2);
      vfh.setNormalizeBins(true);
      vfh.setNormalizeDistance(false);
      vfh.compute(sig);
      return meanSignature(sig, 308, "VFH");
    }
    case ShapeDescriptor::kCVFH: {
      pcl::CVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> cvfh;
      cvfh.setInputCloud(pts);
      cvfh.setInputNormals(nrm);
      cvfh.setSearchMethod(tree2);
      cvfh.setClusterTolerance(0.015f);
      cvfh.setEPSAngleThreshold(0.13f);
      cvfh.setCurvatureThreshold(0.035f);
      cvfh.setMinPoints(30);
      cvfh.setNormalizeBins(true);
      cvfh.compute(sig);
      return meanSignature(sig, 308, "CVFH");
    }
    case ShapeDescriptor::kOURCVFH: {
      pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> our;
      our.setInputCloud(pts);
      our.setInputNormals(nrm);
      our.setSearchMethod(tree2);
      our.setClusterTolerance(0.015f);
      our.setEPSAngleThreshold(0.13f);
      our.setCurvatureThreshold(0.035f);
      our.setMinPoints(30);
      our.setNormalizeBins(true);
      our.compute(sig);
      return meanSignature(sig, 308, "OUR-CVFH");
    }
    default:
      break;
  }
  throw std::invalid_argument("shape descriptor: unknown descriptor");
}

}  // namespace tricam::recognition
