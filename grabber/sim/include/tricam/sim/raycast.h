// tricam — virtual rig: ray casting against planes, boxes, spheres, cylinders and triangle meshes through a
// two-level bounding-volume hierarchy (one BVH per mesh in its own frame, built once; one over the objects'
// world boxes, rebuilt when poses change). Pure geometry: no I/O except loadMesh.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace tricam {
namespace sim {

/// A ray x(t) = origin + t·dir, t ≥ 0. `dir` must be unit length (t is then a distance in metres).
struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f dir = Eigen::Vector3f::UnitZ();
};

/// The nearest intersection along a ray.
struct Hit {
  float t = std::numeric_limits<float>::infinity();  ///< distance along the ray
  int object = -1;                                   ///< index returned by SceneGeometry::add
  int primitive = -1;  ///< triangle index (mesh); face (box: 0 +x, 1 −x, 2 +y, 3 −y, 4 +z, 5 −z;
                       ///< cylinder: 0 side, 1 top cap (+z), 2 bottom cap); 0 for plane and sphere
  Eigen::Vector3f point = Eigen::Vector3f::Zero();   ///< world point
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ(); ///< world unit geometric normal, facing the ray origin
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();      ///< texture coordinates, see ShapeType
};

/** \brief Shapes, each in its own object frame (the pose maps object → world):
 * - kPlane: a rectangle in the object x–y plane (z = 0, normal +z), centred, size.x × size.y metres;
 *   uv = (x / size.x + ½, y / size.y + ½). Double-sided.
 * - kBox: axis-aligned box centred at the origin, full extents size.x × size.y × size.z; uv per face in
 *   [0, 1]² (each face a planar map of its two in-face axes, in the order x, y, z skipping the normal axis).
 * - kSphere: radius size.x, centred; uv = (longitude / 2π + ½ from atan2(y, x), latitude / π + ½ from z).
 * - kCylinder: radius size.x, axis z, height size.z, centred (z ∈ [−h/2, h/2]), closed by two caps;
 *   side uv = (atan2(y, x) / 2π + ½, z / h + ½) (a wrap), caps uv = (x / 2r + ½, y / 2r + ½).
 * - kMesh: triangles; uv interpolated from per-vertex uvs if the mesh has them, else the barycentric
 *   (b1, b2) of the hit. Double-sided.
 */
enum class ShapeType { kPlane, kBox, kSphere, kCylinder, kMesh };

/// A triangle mesh in its object frame.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::Vector2f> uvs;  ///< empty, or one per vertex
};

/// Thrown for a degenerate or unreadable shape; the message names the file or object and the field.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief Reads a PLY (ascii, binary little- or big-endian) or OBJ file into a mesh with tricam's own
 * parsers, triangulating polygons (fan; 3 to 1000 corners each). Texture coordinates are read where the
 * file has them: PLY vertex properties u/v, s/t, texture_u/texture_v or texture_s/texture_t; OBJ `vt` on
 * every face corner (a vertex used with different uvs is duplicated). The parsers are strict and bounded:
 * header counts are checked against the file size before anything is allocated, and any malformed,
 * truncated or inconsistent file throws GeometryError (one line, "loadMesh: '<path>': <what>", with the line
 * number for text formats where it helps) — e.g. when it cannot be read, has no faces, indexes a vertex that
 * does not exist, or has non-finite vertices. No other exception escapes. */
TriangleMesh loadMesh(const std::string& path);

struct Shape {
  ShapeType type = ShapeType::kPlane;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();  ///< object → world
  Eigen::Vector3f size = Eigen::Vector3f::Ones();          ///< see ShapeType
  std::shared_ptr<const TriangleMesh> mesh;                ///< kMesh only
};

/** \brief The ray-casting scene. add() every shape, then build(); after setPose() call build() again
 * (mesh BVHs are kept, only the top level is rebuilt). intersect() and occluded() are const and
 * thread-safe once built, allocate nothing, and are exact for the shapes' definitions (no tessellation). */
class SceneGeometry {
 public:
  SceneGeometry();
  ~SceneGeometry();
  SceneGeometry(SceneGeometry&&) noexcept;
  SceneGeometry& operator=(SceneGeometry&&) noexcept;

  /// Adds a shape; returns its object index (0, 1, …). Throws GeometryError for a non-positive size,
  /// non-finite pose, or an empty/degenerate mesh (every face of zero area), naming `name`.
  int add(const Shape& shape, const std::string& name = "object");
  void setPose(int object, const Eigen::Isometry3f& pose);
  const Shape& shape(int object) const;
  int size() const;
  /// Builds (or rebuilds) the hierarchy.
  void build();

  /// Nearest hit with t in (tmin, tmax); false if none. Fills every field of `hit` when true.
  bool intersect(const Ray& ray, Hit& hit, float tmin = 1e-5f,
                 float tmax = std::numeric_limits<float>::infinity()) const;
  /// Same result as intersect(), with `hint` (an object index, e.g. the one the previous, neighbouring ray hit)
  /// tested first so that the traversal is pruned from the start; an invalid hint is ignored.
  bool intersect(const Ray& ray, Hit& hit, float tmin, float tmax, int hint) const;
  /// True if anything is hit with t in (tmin, tmax) (early exit; for shadow and visibility rays).
  bool occluded(const Ray& ray, float tmin, float tmax) const;
  /// Same as intersect() but by testing every object and every triangle (the tests' brute-force oracle).
  bool intersectBruteForce(const Ray& ray, Hit& hit, float tmin = 1e-5f,
                           float tmax = std::numeric_limits<float>::infinity()) const;

 private:
  friend struct CoherentCaster;  // grabber/sim/src/coherent.h
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace tricam
