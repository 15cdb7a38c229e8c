// tricam — recognition of segmented objects in fused clouds: segmentation (table plane + Euclidean clusters
// inside a region of interest), a PCL shape descriptor plus a hue–saturation histogram over the points that
// have a valid colour, a database of learned views (a versioned text file) and a k-nearest-neighbour
// classifier over a weighted sum of the two normalised cue distances.
//
// Only pcl/point_cloud.h and pcl/point_types.h here: the PCL feature headers stay in src/features.cpp.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace tricam::recognition {

using Cloud = pcl::PointCloud<pcl::PointXYZRGBA>;

/// No object could be segmented (empty cloud, nothing inside the region of interest, no cluster large enough).
class SegmentationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A database file that cannot be read, is not a database, has a version we do not know, or is empty;
/// the message names the file.
class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief Segmentation of the target object. Frame: the ToF camera's optical frame (x right, y down,
 * z forward, metres).
 *
 * 1. Keep the finite points inside the box [roi_min, roi_max] (the workspace where the target stands; an
 *    occluder nearer than roi_min.z is cut here).
 * 2. RANSAC (pcl::SACMODEL_PERPENDICULAR_PLANE) for a plane whose normal is within `plane_angle_deg` of the
 *    y axis (the table); if it has at least `min_plane_points` inliers, drop every point closer to it than
 *    `plane_distance` or below it (on the side away from the camera).
 * 3. Euclidean clusters (tolerance `cluster_tolerance`, at least `min_cluster_points` points).
 * 4. The target is the cluster whose centroid is nearest (in x–z, on the table) to `roi_centre`; clusters
 *    whose centroid lies within `merge_radius` of the target's centroid in x–z are merged into it (an
 *    occluder standing in front can split the target's visible surface in two).
 */
struct SegmentationParams {
  Eigen::Vector3f roi_min{-0.35f, -0.40f, 0.75f};
  Eigen::Vector3f roi_max{0.35f, 0.40f, 1.40f};
  Eigen::Vector3f roi_centre{0.0f, 0.10f, 1.0f};
  float plane_distance = 0.012f;
  float plane_angle_deg = 20.f;
  int plane_iterations = 200;
  int min_plane_points = 200;
  float cluster_tolerance = 0.015f;
  int min_cluster_points = 60;
  float merge_radius = 0.12f;
};

/// Indices (into `cloud`) of the target's points. Throws SegmentationError when there is no object.
std::vector<int> segmentObject(const Cloud& cloud, const SegmentationParams& params = {});
/// The target's points as an unorganized cloud (copies of the points of segmentObject()).
Cloud::Ptr extractObject(const Cloud& cloud, const SegmentationParams& params = {});

/// PCL global shape descriptors (geometry only; colour is ignored).
enum class ShapeDescriptor { kVFH, kCVFH, kOURCVFH, kESF };
ShapeDescriptor parseShapeDescriptor(const std::string& name);  ///< "vfh", "cvfh", "ourcvfh", "esf"
const char* toString(ShapeDescriptor d);
/// Length of the descriptor vector: 308 (VFH, CVFH, OUR-CVFH), 640 (ESF).
int descriptorSize(ShapeDescriptor d);

struct ShapeParams {
  float normal_radius = 0.02f;  ///< metres, normal estimation (VFH, CVFH, OUR-CVFH)
};

/** \brief The shape descriptor of an object's points. VFH: one 308-bin signature (bins normalised, the
 * distance component not, so the object's size counts). CVFH / OUR-CVFH: the mean of the per-region
 * signatures (one vector per view). ESF: 640 bins (PCL draws random point triples: the result varies
 * slightly from call to call). Throws SegmentationError for fewer than 10 finite points or when the
 * descriptor yields no signature. */
std::vector<float> shapeDescriptor(const Cloud& object, ShapeDescriptor d, const ShapeParams& params = {});

/** \brief Hue–saturation histogram over the points whose alpha is 255 (a valid colour; alpha 0 = none):
 * `kHueBins` × `kSatBins` chromatic bins for saturation ≥ kMinSaturation (and value ≥ kMinValue), plus
 * `kGreyBins` value bins for the rest. Normalised to sum 1; all zeros if no point has a colour. */
constexpr int kHueBins = 16, kSatBins = 4, kGreyBins = 4;
constexpr int kColourBins = kHueBins * kSatBins + kGreyBins;
constexpr float kMinSaturation = 0.15f, kMinValue = 0.08f;
std::vector<float> colourHistogram(const Cloud& object);
/// Same over a subset of the points (indices into `cloud`).
std::vector<float> colourHistogram(const Cloud& cloud, const std::vector<int>& indices);

/// L1 distance (shape cue).
float l1Distance(const std::vector<float>& a, const std::vector<float>& b);
/// Symmetric χ² distance Σ (a−b)² / (a+b) over the non-empty bins (colour cue), in [0, 2] for histograms.
float chiSquareDistance(const std::vector<float>& a, const std::vector<float>& b);

/// One view: its descriptors and, in a database, its label.
struct View {
  int label = -1;
  std::vector<float> shape;
  std::vector<float> colour;
};

/** \brief Learned views of labelled objects plus the cue scales and the colour weight.
 * The combined distance between views a and b is
 *   d = (1 − colour_weight) · L1(a.shape, b.shape) / shape_scale + colour_weight · χ²(a.colour, b.colour) / colour_scale,
 * with the scales the medians of the cue distances over all pairs of learned views (set by computeScales). */
struct Database {
  static constexpr int kVersion = 1;
  ShapeDescriptor descriptor = ShapeDescriptor::kVFH;
  std::vector<std::string> labels;  ///< object names; View::label indexes this
  std::vector<View> views;
  float shape_scale = 1.f, colour_scale = 1.f;
  float colour_weight = 0.5f;

  /// Sets shape_scale and colour_scale to the medians of the pairwise cue distances of the views.
  void computeScales();
  float distance(const View& a, const View& b, float colour_weight) const;
  float distance(const View& a, const View& b) const { return distance(a, b, colour_weight); }

  /// Text file: a header line "tricam-recognition-db <version>", then the fields. Throws DatabaseError
  /// naming the file on a write failure.
  void save(const std::string& path) const;
  /// Throws DatabaseError naming the file: unreadable, not a database, another version, truncated or
  /// inconsistent, or without views.
  static Database load(const std::string& path);
};

struct Classification {
  int label = -1;        ///< winning label
  float distance = 0.f;  ///< combined distance to the nearest view of the winning label
  std::vector<std::pair<int, float>> neighbours;  ///< (view index, distance), nearest first, k of them
};

/** \brief k-NN over the database views (brute force, deterministic): the k nearest views vote, the label
 * with most votes wins, ties go to the label whose nearest view is nearest. Throws DatabaseError for an
 * empty database and std::invalid_argument for a view whose descriptor sizes do not match it. */
class KnnClassifier {
 public:
  explicit KnnClassifier(const Database& db, int k = 3);
  Classification classify(const View& query) const { return classify(query, db_.colour_weight); }
  Classification classify(const View& query, float colour_weight) const;
  /// Leave-one-out on the database itself: each view classified against the views of the other labels
  /// and those of its own label more than `exclude_neighbours` positions away in the database order (for
  /// views stored in angle order, this leaves out the held-out view's near duplicates). Returns accuracy.
  double leaveOneOut(float colour_weight, int exclude_neighbours) const;
  const Database& database() const { return db_; }
  int k() const { return k_; }

 private:
  Classification vote(std::vector<std::pair<int, float>>& d) const;
  const Database& db_;
  int k_;
};

/// Picks the colour weight from `candidates` by leaveOneOut(); ties go to the candidate nearest 0.5.
float chooseColourWeight(const Database& db, int k, const std::vector<float>& candidates, int exclude_neighbours,
                         std::vector<double>* accuracies = nullptr);

}  // namespace tricam::recognition
