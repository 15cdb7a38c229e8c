// Ray casting core: analytic primitives against closed-form expectations, shape validation, the two-level
// BVH against the brute-force oracle, and PLY/OBJ loading.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <tricam/sim/raycast.h>

namespace {

using tricam::sim::GeometryError;
using tricam::sim::Hit;
using tricam::sim::loadMesh;
using tricam::sim::Ray;
using tricam::sim::SceneGeometry;
using tricam::sim::Shape;
using tricam::sim::ShapeType;
using tricam::sim::TriangleMesh;

constexpr float kPi = 3.14159265358979323846f;

Ray makeRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
  Ray r;
  r.origin = origin;
  r.dir = dir.normalized();
  return r;
}

Eigen::Isometry3f translation(float x, float y, float z) {
  Eigen::Isometry3f p = Eigen::Isometry3f::Identity();
  p.translation() = Eigen::Vector3f(x, y, z);
  return p;
}

Shape makeShape(ShapeType type, const Eigen::Vector3f& size, const Eigen::Isometry3f& pose = Eigen::Isometry3f::Identity()) {
  Shape s;
  s.type = type;
  s.size = size;
  s.pose = pose;
  return s;
}

Shape makeMeshShape(std::shared_ptr<const TriangleMesh> mesh,
                    const Eigen::Isometry3f& pose = Eigen::Isometry3f::Identity()) {
  Shape s;
  s.type = ShapeType::kMesh;
  s.mesh = std::move(mesh);
  s.pose = pose;
  return s;
}

/// One-object scene, built.
SceneGeometry single(const Shape& s) {
  SceneGeometry g;
  g.add(s, "single");
  g.build();
  return g;
}

#define EXPECT_VEC_NEAR(a, b, tol) EXPECT_LT(((a) - (b)).norm(), (tol)) << "got " << (a).transpose() << " expected " << (b).transpose()

/// Expects that `fn` throws GeometryError whose message contains every one of `parts`.
template <class Fn>
void expectGeometryError(Fn&& fn, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no GeometryError thrown";
  } catch (const GeometryError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "message '" << msg << "' lacks '" << p << "'";
  }
}

// ---------------------------------------------------------------------------------------------------------
// Analytic primitives
// ---------------------------------------------------------------------------------------------------------

TEST(RayPrimitive, PlaneHitFromBothSidesWithUvAndFacingNormal) {
  const SceneGeometry g = single(makeShape(ShapeType::kPlane, {2.f, 1.f, 1.f}));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.3f, 0.2f, 2.f}, {0, 0, -1}), h));
  EXPECT_NEAR(h.t, 2.f, 1e-6f);
  EXPECT_EQ(h.object, 0);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, 1), 1e-6f);
  EXPECT_VEC_NEAR(h.point, Eigen::Vector3f(0.3f, 0.2f, 0.f), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.65f, 0.7f), 1e-6f);

  ASSERT_TRUE(g.intersect(makeRay({-0.5f, -0.25f, -3.f}, {0, 0, 1}), h));  // back side: double-sided
  EXPECT_NEAR(h.t, 3.f, 1e-6f);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, -1), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.25f, 0.25f), 1e-6f);
}

TEST(RayPrimitive, PlaneMissesOutsideTheRectangleAndBehindTheRay) {
  const SceneGeometry g = single(makeShape(ShapeType::kPlane, {2.f, 1.f, 1.f}));
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({1.01f, 0.f, 2.f}, {0, 0, -1}), h));
  EXPECT_FALSE(g.intersect(makeRay({0.f, 0.51f, 2.f}, {0, 0, -1}), h));
  EXPECT_FALSE(g.intersect(makeRay({0.f, 0.f, 2.f}, {0, 0, 1}), h));  // plane behind the origin
  EXPECT_FALSE(g.occluded(makeRay({1.01f, 0.f, 2.f}, {0, 0, -1}), 1e-5f, 100.f));
}

TEST(RayPrimitive, PlaneParallelAndInPlaneRaysMissGrazingRayHits) {
  const SceneGeometry g = single(makeShape(ShapeType::kPlane, {2.f, 2.f, 1.f}));
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({-3.f, 0.f, 0.f}, {1, 0, 0}), h));     // in the plane
  EXPECT_FALSE(g.intersect(makeRay({-3.f, 0.f, 0.1f}, {1, 0, 0}), h));    // parallel, above
  EXPECT_FALSE(g.occluded(makeRay({-3.f, 0.f, 0.f}, {1, 0, 0}), 1e-5f, 100.f));
  // A grazing ray descending 1 mm over 1 m hits at x = 0.1.
  const Ray graze = makeRay({-0.9f, 0.f, 1e-3f}, {1.f, 0.f, -1e-3f});
  ASSERT_TRUE(g.intersect(graze, h));
  EXPECT_NEAR(h.point.x(), 0.1f, 1e-4f);
  EXPECT_NEAR(h.t, std::sqrt(1.f + 1e-6f), 1e-4f);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, 1), 1e-6f);
}

TEST(RayPrimitive, PlaneWithRotatedPose) {
  // Rotate +90° about x: the object's +z normal becomes world −y; centred at (0, 4, 0).
  Eigen::Isometry3f pose = translation(0.f, 4.f, 0.f);
  pose.rotate(Eigen::AngleAxisf(kPi / 2, Eigen::Vector3f::UnitX()));
  const SceneGeometry g = single(makeShape(ShapeType::kPlane, {2.f, 2.f, 1.f}, pose));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.5f, 0.f, 0.5f}, {0, 1, 0}), h));
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, -1, 0), 1e-5f);
  // Object y = world z (and object x = world x) for this rotation: object (0.5, 0.5) → uv (0.75, 0.75).
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.75f, 0.75f), 1e-5f);
}

TEST(RayPrimitive, BoxEachFaceIdNormalAndUv) {
  const Eigen::Vector3f size(2.f, 4.f, 6.f), c(1.f, 2.f, 3.f);
  const SceneGeometry g = single(makeShape(ShapeType::kBox, size, translation(c.x(), c.y(), c.z())));
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const float sign = face % 2 == 0 ? 1.f : -1.f;
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    n[axis] = sign;
    // In-face axes in x, y, z order; aim at the in-face point with uv (0.25, 0.8).
    const int ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
    Eigen::Vector3f local = Eigen::Vector3f::Zero();
    local[axis] = sign * size[axis] / 2;
    local[ua] = (0.25f - 0.5f) * size[ua];
    local[va] = (0.8f - 0.5f) * size[va];
    const Eigen::Vector3f target = c + local;
    Hit h;
    ASSERT_TRUE(g.intersect(makeRay(target + 5.f * n, -n), h)) << "face " << face;
    EXPECT_EQ(h.primitive, face);
    EXPECT_NEAR(h.t, 5.f, 1e-5f);
    EXPECT_VEC_NEAR(h.normal, n, 1e-6f);
    EXPECT_VEC_NEAR(h.point, target, 1e-5f);
    EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.25f, 0.8f), 1e-5f);
  }
}

TEST(RayPrimitive, BoxRayFromInsideHitsExitFaceWithInwardNormal) {
  const SceneGeometry g = single(makeShape(ShapeType::kBox, {2.f, 4.f, 6.f}, translation(1.f, 2.f, 3.f)));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({1.f, 2.f, 3.f}, {0, 0, -1}), h));
  EXPECT_NEAR(h.t, 3.f, 1e-6f);
  EXPECT_EQ(h.primitive, 5);  // −z face
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, 1), 1e-6f);  // faces the origin (inside)
  ASSERT_TRUE(g.intersect(makeRay({1.5f, 2.f, 3.f}, {1, 0, 0}), h));
  EXPECT_NEAR(h.t, 0.5f, 1e-6f);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(-1, 0, 0), 1e-6f);
}

TEST(RayPrimitive, BoxMissesAndAxisParallelRays) {
  const SceneGeometry g = single(makeShape(ShapeType::kBox, {2.f, 2.f, 2.f}));
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({1.5f, 0.f, 5.f}, {0, 0, -1}), h));   // beside, parallel to z
  EXPECT_FALSE(g.intersect(makeRay({0.f, 0.f, 5.f}, {0, 0, 1}), h));     // pointing away
  EXPECT_FALSE(g.intersect(makeRay({-5.f, -7.02f, 0.f}, {1, 1, 0}), h));  // passes by the (1, −1) edge
  ASSERT_TRUE(g.intersect(makeRay({0.999f, 0.999f, 5.f}, {0, 0, -1}), h));  // just inside the edge
  EXPECT_NEAR(h.t, 4.f, 1e-6f);
  EXPECT_EQ(h.primitive, 4);
}

TEST(RayPrimitive, SphereHitDistanceNormalAndUv) {
  const float r = 2.f;
  const Eigen::Vector3f c(0.f, 0.f, 10.f);
  const SceneGeometry g = single(makeShape(ShapeType::kSphere, {r, 1.f, 1.f}, translation(c.x(), c.y(), c.z())));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h));
  EXPECT_NEAR(h.t, 8.f, 1e-5f);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, -1), 1e-6f);
  EXPECT_NEAR(h.uv.y(), 0.f, 1e-5f);  // south pole: latitude −π/2

  // A point of known longitude / latitude, approached along its normal from 5 m.
  const float lon = 1.0f, lat = 0.3f;
  const Eigen::Vector3f n(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const Eigen::Vector3f p = c + r * n;
  ASSERT_TRUE(g.intersect(makeRay(p + 5.f * n, -n), h));
  EXPECT_NEAR(h.t, 5.f, 1e-5f);
  EXPECT_VEC_NEAR(h.point, p, 1e-5f);
  EXPECT_VEC_NEAR(h.normal, n, 1e-5f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(lon / (2 * kPi) + 0.5f, lat / kPi + 0.5f), 1e-5f);
}

TEST(RayPrimitive, SphereRayFromInsideHitsFarSideWithInwardNormal) {
  const SceneGeometry g = single(makeShape(ShapeType::kSphere, {1.5f, 1.f, 1.f}, translation(1.f, 1.f, 1.f)));
  Hit h;
  const Eigen::Vector3f d = Eigen::Vector3f(1, 2, -2).normalized();
  ASSERT_TRUE(g.intersect(makeRay({1.f, 1.f, 1.f}, d), h));
  EXPECT_NEAR(h.t, 1.5f, 1e-6f);
  EXPECT_VEC_NEAR(h.normal, -d, 1e-5f);
  // Off-centre inside: origin 0.5 along +x from the centre, looking +x → t = 1.0.
  ASSERT_TRUE(g.intersect(makeRay({1.5f, 1.f, 1.f}, {1, 0, 0}), h));
  EXPECT_NEAR(h.t, 1.0f, 1e-6f);
}

TEST(RayPrimitive, SphereMissesTangentPassAndBehind) {
  const SceneGeometry g = single(makeShape(ShapeType::kSphere, {1.f, 1.f, 1.f}, translation(0.f, 0.f, 5.f)));
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({1.001f, 0.f, 0.f}, {0, 0, 1}), h));
  EXPECT_FALSE(g.intersect(makeRay({0.f, 0.f, 0.f}, {0, 0, -1}), h));
  EXPECT_TRUE(g.intersect(makeRay({0.999f, 0.f, 0.f}, {0, 0, 1}), h));
  EXPECT_NEAR(h.t, 5.f - std::sqrt(1.f - 0.999f * 0.999f), 1e-4f);
}

TEST(RayPrimitive, CylinderSideAndBothCaps) {
  // r = 1, h = 2, centred at (0, 0, 1) → z ∈ [0, 2].
  const SceneGeometry g = single(makeShape(ShapeType::kCylinder, {1.f, 1.f, 2.f}, translation(0.f, 0.f, 1.f)));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({5.f, 0.f, 1.5f}, {-1, 0, 0}), h));  // side at object z = 0.5
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(1, 0, 0), 1e-5f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.5f, 0.75f), 1e-5f);

  ASSERT_TRUE(g.intersect(makeRay({0.f, 5.f, 0.2f}, {0, -1, 0}), h));  // side at +y: longitude π/2
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.75f, 0.1f), 1e-5f);

  ASSERT_TRUE(g.intersect(makeRay({0.3f, -0.4f, 6.f}, {0, 0, -1}), h));  // top cap
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  EXPECT_EQ(h.primitive, 1);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, 1), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.65f, 0.3f), 1e-5f);

  ASSERT_TRUE(g.intersect(makeRay({-0.5f, 0.5f, -3.f}, {0, 0, 1}), h));  // bottom cap
  EXPECT_NEAR(h.t, 3.f, 1e-5f);
  EXPECT_EQ(h.primitive, 2);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, -1), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.25f, 0.75f), 1e-5f);
}

TEST(RayPrimitive, CylinderMissesAndInsideRays) {
  const SceneGeometry g = single(makeShape(ShapeType::kCylinder, {1.f, 1.f, 2.f}));
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({1.01f, 0.f, 5.f}, {0, 0, -1}), h));  // parallel to the axis, outside
  EXPECT_FALSE(g.intersect(makeRay({-5.f, 0.f, 1.01f}, {1, 0, 0}), h));  // passes over the top
  // From the centre along the axis: the top cap from inside (normal faces the origin).
  ASSERT_TRUE(g.intersect(makeRay({0.f, 0.f, 0.f}, {0, 0, 1}), h));
  EXPECT_NEAR(h.t, 1.f, 1e-6f);
  EXPECT_EQ(h.primitive, 1);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, -1), 1e-6f);
  // From the centre sideways: the side from inside.
  ASSERT_TRUE(g.intersect(makeRay({0.f, 0.f, 0.f}, {0, -1, 0}), h));
  EXPECT_NEAR(h.t, 1.f, 1e-6f);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 1, 0), 1e-6f);
  // Slanted ray entering through the side and leaving through the cap region: nearest is the side.
  ASSERT_TRUE(g.intersect(makeRay({-3.f, 0.f, 0.f}, {1, 0, 0.2f}), h));
  EXPECT_EQ(h.primitive, 0);
  EXPECT_NEAR(h.point.x(), -1.f, 1e-5f);
}

std::shared_ptr<TriangleMesh> unitQuad(bool withUvs) {
  // The square [0,1]² at z = 0 as two triangles: 0 = (0,1,2), 1 = (0,2,3).
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m->faces = {{0, 1, 2}, {0, 2, 3}};
  if (withUvs) m->uvs = {{0.f, 0.f}, {0.5f, 0.f}, {0.5f, 1.f}, {0.f, 1.f}};
  return m;
}

TEST(RayPrimitive, MeshTriangleIdNormalAndInterpolatedUv) {
  const SceneGeometry g = single(makeMeshShape(unitQuad(true), translation(0.f, 0.f, 1.f)));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.8f, 0.2f, 3.f}, {0, 0, -1}), h));  // below the diagonal: face 0
  EXPECT_EQ(h.primitive, 0);
  EXPECT_NEAR(h.t, 2.f, 1e-6f);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, 1), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.4f, 0.2f), 1e-6f);  // u = x/2, v = y
  ASSERT_TRUE(g.intersect(makeRay({0.2f, 0.8f, -1.f}, {0, 0, 1}), h));  // from below: face 1, flipped normal
  EXPECT_EQ(h.primitive, 1);
  EXPECT_NEAR(h.t, 2.f, 1e-6f);
  EXPECT_VEC_NEAR(h.normal, Eigen::Vector3f(0, 0, -1), 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.1f, 0.8f), 1e-6f);
  EXPECT_FALSE(g.intersect(makeRay({1.1f, 0.5f, 3.f}, {0, 0, -1}), h));
}

TEST(RayPrimitive, MeshWithoutUvsReportsBarycentrics) {
  const SceneGeometry g = single(makeMeshShape(unitQuad(false)));
  Hit h;
  // Face 0 = (0,0,0) (1,0,0) (1,1,0): point (0.8, 0.2) = 0.2·v0 + 0.6·v1 + 0.2·v2.
  ASSERT_TRUE(g.intersect(makeRay({0.8f, 0.2f, 1.f}, {0, 0, -1}), h));
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.6f, 0.2f), 1e-6f);
}

TEST(RayPrimitive, TminTmaxWindowIsRespected) {
  const SceneGeometry g = single(makeShape(ShapeType::kSphere, {2.f, 1.f, 1.f}, translation(0.f, 0.f, 10.f)));
  const Ray r = makeRay({0, 0, 0}, {0, 0, 1});
  Hit h;
  EXPECT_FALSE(g.intersect(r, h, 1e-5f, 7.9f));
  ASSERT_TRUE(g.intersect(r, h, 9.f));  // near root excluded: far root
  EXPECT_NEAR(h.t, 12.f, 1e-5f);
  EXPECT_FALSE(g.occluded(r, 1e-5f, 7.9f));
  EXPECT_TRUE(g.occluded(r, 1e-5f, 8.1f));
  EXPECT_TRUE(g.occluded(r, 9.f, 12.1f));
  EXPECT_FALSE(g.occluded(r, 12.1f, 100.f));
}

TEST(RayPrimitive, NearestOfSeveralObjectsWins) {
  SceneGeometry g;
  g.add(makeShape(ShapeType::kSphere, {1.f, 1.f, 1.f}, translation(0.f, 0.f, 20.f)), "far");
  g.add(makeShape(ShapeType::kBox, {1.f, 1.f, 1.f}, translation(0.f, 0.f, 5.f)), "near");
  g.add(makeShape(ShapeType::kPlane, {10.f, 10.f, 1.f}, translation(0.f, 0.f, 30.f)), "wall");
  g.build();
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h));
  EXPECT_EQ(h.object, 1);
  EXPECT_NEAR(h.t, 4.5f, 1e-6f);
  ASSERT_TRUE(g.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h, 10.f));
  EXPECT_EQ(h.object, 0);
  ASSERT_TRUE(g.intersect(makeRay({3, 3, 0}, {0, 0, 1}), h));
  EXPECT_EQ(h.object, 2);
  EXPECT_NEAR(h.t, 30.f, 1e-5f);
}

// ---------------------------------------------------------------------------------------------------------
// Shape validation
// ---------------------------------------------------------------------------------------------------------

TEST(ShapeValidation, NonPositiveOrNonFiniteSizeThrowsNamingTheObject) {
  SceneGeometry g;
  expectGeometryError([&] { g.add(makeShape(ShapeType::kSphere, {0.f, 1.f, 1.f}), "ball"); }, {"ball", "size.x"});
  expectGeometryError([&] { g.add(makeShape(ShapeType::kBox, {1.f, -2.f, 1.f}), "crate"); }, {"crate", "size.y"});
  expectGeometryError([&] { g.add(makeShape(ShapeType::kCylinder, {1.f, 1.f, NAN}), "pillar"); },
                      {"pillar", "size.z"});
  expectGeometryError([&] { g.add(makeShape(ShapeType::kPlane, {INFINITY, 1.f, 1.f}), "floor"); },
                      {"floor", "size.x"});
  EXPECT_EQ(g.size(), 0);
  // Unused components are not checked (a sphere only has a radius).
  EXPECT_EQ(g.add(makeShape(ShapeType::kSphere, {1.f, 0.f, -1.f}), "ok"), 0);
}

TEST(ShapeValidation, NonFiniteOrNonRigidPoseThrowsNamingTheObject) {
  SceneGeometry g;
  expectGeometryError([&] { g.add(makeShape(ShapeType::kBox, {1, 1, 1}, translation(0.f, NAN, 0.f)), "lost"); },
                      {"lost", "pose"});
  g.add(makeShape(ShapeType::kBox, {1, 1, 1}), "found");
  expectGeometryError([&] { g.setPose(0, translation(INFINITY, 0.f, 0.f)); }, {"found", "pose"});
  Eigen::Isometry3f scaled = Eigen::Isometry3f::Identity();
  scaled.linear() *= 2.f;
  expectGeometryError([&] { g.add(makeShape(ShapeType::kBox, {1, 1, 1}, scaled), "big"); }, {"big", "orthonormal"});
}

TEST(ShapeValidation, MeshWithoutFacesOrMeshPointerThrows) {
  SceneGeometry g;
  auto empty = std::make_shared<TriangleMesh>();
  empty->vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  expectGeometryError([&] { g.add(makeMeshShape(empty), "hollow"); }, {"hollow", "no faces"});
  expectGeometryError([&] { g.add(makeMeshShape(nullptr), "ghost"); }, {"ghost"});
}

TEST(ShapeValidation, MeshBadVertexIndexThrowsNamingTheObjectAndFace) {
  SceneGeometry g;
  auto m = unitQuad(false);
  m->faces.push_back({0, 2, 4});
  expectGeometryError([&] { g.add(makeMeshShape(m), "broken"); }, {"broken", "face 2", "vertex 4"});
  auto n = unitQuad(false);
  n->faces[0][1] = -1;
  expectGeometryError([&] { g.add(makeMeshShape(n), "negative"); }, {"negative", "vertex -1"});
}

TEST(ShapeValidation, MeshUvCountMismatchThrows) {
  SceneGeometry g;
  auto m = unitQuad(true);
  m->uvs.pop_back();
  expectGeometryError([&] { g.add(makeMeshShape(m), "patchy"); }, {"patchy", "uvs"});
}

TEST(ShapeValidation, AllDegenerateFacesThrowSomeAreSkipped) {
  SceneGeometry g;
  auto bad = std::make_shared<TriangleMesh>();
  bad->vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  bad->faces = {{0, 1, 2}, {3, 3, 0}};  // collinear, repeated index
  expectGeometryError([&] { g.add(makeMeshShape(bad), "flat"); }, {"flat", "degenerate"});

  auto some = std::make_shared<TriangleMesh>(*bad);
  some->faces.push_back({0, 1, 3});  // one good face (index 2)
  g.add(makeMeshShape(some), "partly");
  g.build();
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.2f, 0.2f, 1.f}, {0, 0, -1}), h));
  EXPECT_EQ(h.primitive, 2);
  ASSERT_TRUE(g.intersectBruteForce(makeRay({0.2f, 0.2f, 1.f}, {0, 0, -1}), h));
  EXPECT_EQ(h.primitive, 2);
  EXPECT_FALSE(g.intersect(makeRay({1.5f, 0.f, 1.f}, {0, 0, -1}), h));  // on the collinear "face"
}

// ---------------------------------------------------------------------------------------------------------
// BVH against the brute-force oracle
// ---------------------------------------------------------------------------------------------------------

/// A closed, bumpy torus (major radius R, minor r) with 2·nu·nv triangles and per-vertex uvs.
std::shared_ptr<TriangleMesh> bumpyTorus(int nu, int nv, float R, float r, std::mt19937& rng) {
  std::uniform_real_distribution<float> bump(-0.08f, 0.08f);
  auto m = std::make_shared<TriangleMesh>();
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const float a = 2 * kPi * i / nu, b = 2 * kPi * j / nv;
      const float rr = r * (1.f + bump(rng));
      m->vertices.emplace_back((R + rr * std::cos(b)) * std::cos(a), (R + rr * std::cos(b)) * std::sin(a),
                               rr * std::sin(b));
      m->uvs.emplace_back(float(i) / nu, float(j) / nv);
    }
  }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m->faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m->faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

Eigen::Isometry3f randomPose(std::mt19937& rng, float extent) {
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(-extent, extent);
  const Eigen::Quaternionf q = Eigen::Quaternionf(g(rng), g(rng), g(rng), g(rng)).normalized();
  Eigen::Isometry3f p = Eigen::Isometry3f::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return p;
}

struct RandomScene {
  SceneGeometry geometry;
  std::vector<Eigen::Vector3f> centres;  ///< to aim rays at
  int meshObject = -1;
};

RandomScene makeRandomScene(std::mt19937& rng) {
  RandomScene s;
  std::uniform_real_distribution<float> sz(0.2f, 1.5f);
  const ShapeType types[] = {ShapeType::kPlane, ShapeType::kBox, ShapeType::kSphere, ShapeType::kCylinder};
  for (int k = 0; k < 24; ++k) {
    Shape sh = makeShape(types[k % 4], {sz(rng), sz(rng), sz(rng)}, randomPose(rng, 5.f));
    s.geometry.add(sh, "prim" + std::to_string(k));
    s.centres.push_back(sh.pose.translation());
  }
  // 2·180·140 = 50 400 triangles, plus a small mesh instanced twice (shared BVH).
  Eigen::Isometry3f torusPose = randomPose(rng, 1.f);
  auto torus = bumpyTorus(180, 140, 2.5f, 0.8f, rng);
  s.meshObject = s.geometry.add(makeMeshShape(torus, torusPose), "torus");
  s.centres.push_back(torusPose.translation());
  auto small = bumpyTorus(12, 8, 0.6f, 0.25f, rng);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Isometry3f p = randomPose(rng, 4.f);
    s.geometry.add(makeMeshShape(small, p), "ring" + std::to_string(k));
    s.centres.push_back(p.translation());
  }
  s.geometry.build();
  return s;
}

/// Half of the rays aim near an object centre, half have uniformly random directions.
std::vector<Ray> randomRays(std::mt19937& rng, const std::vector<Eigen::Vector3f>& centres, int n) {
  std::uniform_real_distribution<float> u(-9.f, 9.f), jitter(-1.5f, 1.5f);
  std::normal_distribution<float> g;
  std::uniform_int_distribution<int> pick(0, static_cast<int>(centres.size()) - 1);
  std::vector<Ray> rays;
  rays.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f o(u(rng), u(rng), u(rng));
    Eigen::Vector3f d;
    if (i % 2 == 0) {
      d = centres[pick(rng)] + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)) - o;
    } else {
      d = Eigen::Vector3f(g(rng), g(rng), g(rng));
    }
    if (i % 16 == 5) d[i % 3] = 0.f;  // axis-parallel components exercise the slab test's infinities
    if (d.norm() < 1e-3f) d = Eigen::Vector3f::UnitZ();
    rays.push_back(makeRay(o, d));
  }
  return rays;
}

TEST(Bvh, IntersectMatchesBruteForceOnRandomScene) {
  std::mt19937 rng(20240611);
  RandomScene s = makeRandomScene(rng);
  const std::vector<Ray> rays = randomRays(rng, s.centres, 20000);
  int hits = 0, meshHits = 0, mismatches = 0;
  std::vector<int> perType(5, 0);
  for (size_t i = 0; i < rays.size(); ++i) {
    Hit a, b;
    const bool ha = s.geometry.intersect(rays[i], a), hb = s.geometry.intersectBruteForce(rays[i], b);
    bool same = ha == hb;
    if (ha && hb) {
      same = a.object == b.object && a.primitive == b.primitive && std::fabs(a.t - b.t) <= 1e-5f * std::max(1.f, b.t) &&
             (a.normal - b.normal).norm() < 1e-4f && (a.uv - b.uv).norm() < 1e-4f;
      ++hits;
      meshHits += a.object >= s.meshObject;
      perType[static_cast<int>(s.geometry.shape(b.object).type)]++;
    }
    if (!same && ++mismatches <= 5) {
      ADD_FAILURE() << "ray " << i << " o=" << rays[i].origin.transpose() << " d=" << rays[i].dir.transpose()
                    << ": bvh " << ha << " obj " << a.object << " prim " << a.primitive << " t " << a.t
                    << " | brute " << hb << " obj " << b.object << " prim " << b.primitive << " t " << b.t;
    }
  }
  EXPECT_EQ(mismatches, 0);
  // The comparison must be meaningful: plenty of hits on every shape type and on the big mesh.
  EXPECT_GT(hits, static_cast<int>(rays.size()) / 4);
  EXPECT_GT(meshHits, 2000);
  for (int t = 0; t < 5; ++t) EXPECT_GT(perType[t], 100) << "shape type " << t;
}

TEST(Bvh, HintedIntersectGivesTheSameHitWhateverTheHint) {
  std::mt19937 rng(99);
  RandomScene s = makeRandomScene(rng);
  const std::vector<Ray> rays = randomRays(rng, s.centres, 4000);
  std::uniform_int_distribution<int> pick(-2, s.geometry.size() + 1);  // includes invalid hints
  int hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    Hit a, b;
    const int hint = pick(rng);
    const bool ha = s.geometry.intersect(rays[i], a);
    const bool hb = s.geometry.intersect(rays[i], b, 1e-5f, std::numeric_limits<float>::infinity(), hint);
    ASSERT_EQ(ha, hb) << "ray " << i << " hint " << hint;
    if (!ha) continue;
    ++hits;
    EXPECT_EQ(a.object, b.object) << "ray " << i << " hint " << hint;
    EXPECT_EQ(a.primitive, b.primitive) << "ray " << i;
    EXPECT_EQ(a.t, b.t) << "ray " << i;
  }
  EXPECT_GT(hits, 1000);
}

TEST(Bvh, OccludedConsistentWithIntersect) {
  std::mt19937 rng(7);
  RandomScene s = makeRandomScene(rng);
  const std::vector<Ray> rays = randomRays(rng, s.centres, 8000);
  int bad = 0;
  for (const Ray& r : rays) {
    Hit h;
    const bool hit = s.geometry.intersect(r, h);
    bool ok = s.geometry.occluded(r, 1e-5f, std::numeric_limits<float>::infinity()) == hit;
    if (hit) {
      // Nothing nearer than the nearest hit; something just beyond it.
      ok = ok && !s.geometry.occluded(r, 1e-5f, h.t * (1.f - 1e-4f)) && s.geometry.occluded(r, 1e-5f, h.t * (1.f + 1e-4f) + 1e-5f);
    }
    bad += !ok;
  }
  EXPECT_EQ(bad, 0);
}

TEST(Bvh, ConcurrentQueriesMatchSerialResults) {
  std::mt19937 rng(11);
  RandomScene s = makeRandomScene(rng);
  const std::vector<Ray> rays = randomRays(rng, s.centres, 16000);
  std::vector<Hit> serial(rays.size());
  std::vector<char> serialHit(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) serialHit[i] = s.geometry.intersect(rays[i], serial[i]);
  // Four threads query the same const scene over interleaved rays.
  const int kThreads = 4;
  std::vector<Hit> parallel(rays.size());
  std::vector<char> parallelHit(rays.size()), parallelOcc(rays.size());
  std::vector<std::thread> pool;
  const SceneGeometry& g = s.geometry;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([&, t] {
      for (size_t i = t; i < rays.size(); i += kThreads) {
        parallelHit[i] = g.intersect(rays[i], parallel[i]);
        parallelOcc[i] = g.occluded(rays[i], 1e-5f, std::numeric_limits<float>::infinity());
      }
    });
  }
  for (auto& th : pool) th.join();
  int bad = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    bool ok = parallelHit[i] == serialHit[i] && parallelOcc[i] == serialHit[i];
    if (ok && serialHit[i])
      ok = parallel[i].t == serial[i].t && parallel[i].object == serial[i].object &&
           parallel[i].primitive == serial[i].primitive;
    bad += !ok;
  }
  EXPECT_EQ(bad, 0);
}

TEST(Bvh, SetPoseAndBuildMoveObjects) {
  SceneGeometry g;
  g.add(makeShape(ShapeType::kSphere, {1.f, 1.f, 1.f}, translation(0.f, 0.f, 10.f)), "ball");
  const int mesh = g.add(makeMeshShape(unitQuad(false), translation(-0.5f, -0.5f, 20.f)), "quad");
  g.build();
  const Ray axis = makeRay({0, 0, 0}, {0, 0, 1}), side = makeRay({5.f, 0, 0}, {0, 0, 1});
  Hit h;
  ASSERT_TRUE(g.intersect(axis, h));
  EXPECT_EQ(h.object, 0);
  EXPECT_NEAR(h.t, 9.f, 1e-5f);

  g.setPose(0, translation(5.f, 0.f, 10.f));
  g.setPose(mesh, translation(-0.5f, -0.5f, 4.f));
  EXPECT_EQ(g.shape(0).pose.translation().x(), 5.f);
  g.build();
  ASSERT_TRUE(g.intersect(axis, h));
  EXPECT_EQ(h.object, mesh);
  EXPECT_NEAR(h.t, 4.f, 1e-5f);
  ASSERT_TRUE(g.intersect(side, h));
  EXPECT_EQ(h.object, 0);
  EXPECT_NEAR(h.t, 9.f, 1e-5f);
  ASSERT_TRUE(g.intersectBruteForce(side, h));
  EXPECT_EQ(h.object, 0);
  EXPECT_FALSE(g.occluded(side, 1e-5f, 8.9f));
}

TEST(Bvh, SharedMeshInstancesReportTheirOwnObject) {
  SceneGeometry g;
  auto quad = unitQuad(true);
  const int a = g.add(makeMeshShape(quad, translation(0.f, 0.f, 5.f)), "left");
  const int b = g.add(makeMeshShape(quad, translation(3.f, 0.f, 7.f)), "right");
  g.build();
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.5f, 0.5f, 0.f}, {0, 0, 1}), h));
  EXPECT_EQ(h.object, a);
  EXPECT_NEAR(h.t, 5.f, 1e-5f);
  ASSERT_TRUE(g.intersect(makeRay({3.5f, 0.5f, 0.f}, {0, 0, 1}), h));
  EXPECT_EQ(h.object, b);
  EXPECT_NEAR(h.t, 7.f, 1e-5f);
}

TEST(Bvh, EmptyOrUnbuiltSceneMisses) {
  SceneGeometry g;
  Hit h;
  g.build();
  EXPECT_FALSE(g.intersect(makeRay({0, 0, 0}, {0, 0, 1}), h));
  EXPECT_FALSE(g.occluded(makeRay({0, 0, 0}, {0, 0, 1}), 1e-5f, 100.f));
  EXPECT_FALSE(g.intersectBruteForce(makeRay({0, 0, 0}, {0, 0, 1}), h));
}

TEST(Bvh, CoincidentTrianglesTieBreakToLowestIndexLikeBruteForce) {
  // 3000 copies of the same triangle: all centroids coincide (the builder's median fallback) and every
  // triangle is hit at the same t.
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int k = 0; k < 3000; ++k) m->faces.push_back({0, 1, 2});
  SceneGeometry g;
  g.add(makeMeshShape(m), "stack");
  g.build();
  Hit a, b;
  ASSERT_TRUE(g.intersect(makeRay({0.2f, 0.2f, 1.f}, {0, 0, -1}), a));
  ASSERT_TRUE(g.intersectBruteForce(makeRay({0.2f, 0.2f, 1.f}, {0, 0, -1}), b));
  EXPECT_EQ(a.primitive, 0);
  EXPECT_EQ(b.primitive, 0);
}

TEST(Bvh, AxisAlignedRaysOnFlatGridMeshMatchBruteForce) {
  // A flat 100×100 grid (zero-thickness bounds) hit by rays parallel to the axes.
  auto m = std::make_shared<TriangleMesh>();
  const int n = 100;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m->vertices.emplace_back(float(i) / n, float(j) / n, 0.f);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int v = i * (n + 1) + j;
      m->faces.push_back({v, v + n + 1, v + n + 2});
      m->faces.push_back({v, v + n + 2, v + 1});
    }
  }
  SceneGeometry g;
  g.add(makeMeshShape(m), "grid");
  g.build();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.05f, 1.05f);
  int hits = 0;
  for (int k = 0; k < 4000; ++k) {
    const Ray r = makeRay({u(rng), u(rng), k % 2 ? 2.f : -2.f}, {0, 0, k % 2 ? -1.f : 1.f});
    Hit a, b;
    const bool ha = g.intersect(r, a), hb = g.intersectBruteForce(r, b);
    ASSERT_EQ(ha, hb) << k;
    if (ha) {
      ++hits;
      EXPECT_EQ(a.primitive, b.primitive);
      EXPECT_EQ(a.t, b.t);
    }
  }
  EXPECT_GT(hits, 3000);
  Hit h;
  EXPECT_FALSE(g.intersect(makeRay({-1.f, 0.5f, 0.f}, {1, 0, 0}), h));  // in the grid's plane
}

// ---------------------------------------------------------------------------------------------------------
// Mesh files
// ---------------------------------------------------------------------------------------------------------

std::string tmpPath(const std::string& name) { return std::string(TRICAM_TEST_TMP) + "/raycast_" + name; }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << path;
}

TEST(MeshIo, AsciiPlyWithQuadAndUvIsFanTriangulated) {
  const std::string path = tmpPath("ascii.ply");
  writeText(path,
            "ply\nformat ascii 1.0\ncomment tricam test\nelement vertex 5\nproperty float x\nproperty float y\n"
            "property float z\nproperty float u\nproperty float v\nelement face 2\n"
            "property list uchar int vertex_indices\nend_header\n"
            "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n2 0 0 0.5 0.5\n"
            "4 0 1 2 3\n3 1 4 2\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.vertices.size(), 5u);
  ASSERT_EQ(m.faces.size(), 3u);
  EXPECT_EQ(m.faces[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(m.faces[2], (std::array<int, 3>{1, 4, 2}));
  EXPECT_VEC_NEAR(m.vertices[4], Eigen::Vector3f(2, 0, 0), 1e-6f);
  ASSERT_EQ(m.uvs.size(), 5u);
  EXPECT_VEC_NEAR(m.uvs[2], Eigen::Vector2f(1, 1), 1e-6f);
  EXPECT_VEC_NEAR(m.uvs[4], Eigen::Vector2f(0.5f, 0.5f), 1e-6f);
}

TEST(MeshIo, BinaryPlyWithSTTextureCoordinates) {
  const std::string path = tmpPath("binary.ply");
  {
    std::ofstream f(path, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty float s\nproperty float t\nelement face 2\n"
         "property list uchar int vertex_indices\nend_header\n";
    const float v[4][5] = {{0, 0, 1, 0, 0}, {2, 0, 1, 1, 0}, {2, 2, 1, 1, 1}, {0, 2, 1, 0, 1}};
    f.write(reinterpret_cast<const char*>(v), sizeof(v));
    const int faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto& face : faces) {
      const std::uint8_t n = 3;
      f.write(reinterpret_cast<const char*>(&n), 1);
      f.write(reinterpret_cast<const char*>(face), sizeof(face));
    }
    ASSERT_TRUE(f.good());
  }
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_EQ(m.faces[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_VEC_NEAR(m.vertices[2], Eigen::Vector3f(2, 2, 1), 1e-6f);
  ASSERT_EQ(m.uvs.size(), 4u);
  EXPECT_VEC_NEAR(m.uvs[1], Eigen::Vector2f(1, 0), 1e-6f);
  EXPECT_VEC_NEAR(m.uvs[3], Eigen::Vector2f(0, 1), 1e-6f);
}

TEST(MeshIo, ObjWithQuadsAndVtSplitsVerticesWithSeveralUvs) {
  // Two quads sharing the edge 2–3; vertex 2 carries a different vt in each quad (a texture seam).
  const std::string path = tmpPath("quads.obj");
  writeText(path,
            "# tricam test\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
            "vn 0 0 1\n"
            "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
            "f 2/1/1 5/2/1 6/3/1 3/5/1\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.faces.size(), 4u);
  ASSERT_EQ(m.uvs.size(), m.vertices.size());
  // Vertex 2 (file 2) has vt 1 then vt 2, vertex 3 (file 3) has vt 3 then vt 5: two duplicates.
  EXPECT_EQ(m.vertices.size(), 8u);
  auto uvOf = [&](int face, int corner) { return m.uvs[m.faces[face][corner]]; };
  auto posOf = [&](int face, int corner) { return m.vertices[m.faces[face][corner]]; };
  EXPECT_VEC_NEAR(uvOf(0, 0), Eigen::Vector2f(0, 0), 1e-6f);
  EXPECT_VEC_NEAR(uvOf(0, 1), Eigen::Vector2f(1, 0), 1e-6f);
  EXPECT_VEC_NEAR(uvOf(1, 2), Eigen::Vector2f(0, 1), 1e-6f);
  EXPECT_VEC_NEAR(uvOf(2, 0), Eigen::Vector2f(0, 0), 1e-6f);   // vertex 2 in quad 2 uses vt 1
  EXPECT_VEC_NEAR(posOf(2, 0), Eigen::Vector3f(1, 0, 0), 1e-6f);
  EXPECT_VEC_NEAR(uvOf(3, 2), Eigen::Vector2f(0.5f, 0.5f), 1e-6f);  // vertex 3 in quad 2 uses vt 5
  EXPECT_VEC_NEAR(posOf(3, 2), Eigen::Vector3f(1, 1, 0), 1e-6f);
}

TEST(MeshIo, ObjWithoutVtAndNegativeIndices) {
  const std::string path = tmpPath("plain.obj");
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nv 1 1 0\nf -3 -1 -2\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_TRUE(m.uvs.empty());
  EXPECT_EQ(m.faces[1], (std::array<int, 3>{1, 3, 2}));
}

TEST(MeshIo, LoadedObjRaycastsWithInterpolatedUv) {
  const std::string path = tmpPath("textured.obj");
  writeText(path, "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
  auto mesh = std::make_shared<TriangleMesh>(loadMesh(path));
  const SceneGeometry g = single(makeMeshShape(mesh, translation(0.f, 0.f, 3.f)));
  Hit h;
  ASSERT_TRUE(g.intersect(makeRay({0.5f, 1.5f, 0.f}, {0, 0, 1}), h));
  EXPECT_NEAR(h.t, 3.f, 1e-6f);
  EXPECT_VEC_NEAR(h.uv, Eigen::Vector2f(0.25f, 0.75f), 1e-6f);
}

TEST(MeshIo, MissingFileThrowsNamingTheFile) {
  const std::string path = tmpPath("does_not_exist.ply");
  std::remove(path.c_str());
  expectGeometryError([&] { loadMesh(path); }, {path, "cannot open"});
  expectGeometryError([&] { loadMesh(tmpPath("mesh.stl")); }, {"mesh.stl", "unsupported"});
}

TEST(MeshIo, FileWithoutFacesThrowsNamingTheFile) {
  const std::string ply = tmpPath("nofaces.ply");
  writeText(ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  expectGeometryError([&] { loadMesh(ply); }, {ply, "no faces"});
  const std::string obj = tmpPath("nofaces.obj");
  writeText(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expectGeometryError([&] { loadMesh(obj); }, {obj, "no faces"});
}

TEST(MeshIo, BadVertexIndexThrowsNamingTheFile) {
  const std::string ply = tmpPath("badindex.ply");
  writeText(ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  expectGeometryError([&] { loadMesh(ply); }, {ply, "vertex 7"});
  const std::string obj = tmpPath("badindex.obj");
  writeText(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expectGeometryError([&] { loadMesh(obj); }, {obj, "vertex 8"});  // 0-based in the message
  const std::string vt = tmpPath("badvt.obj");
  writeText(vt, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
  expectGeometryError([&] { loadMesh(vt); }, {vt, "texture coordinate 2"});
}


/// PLY binary data in either byte order.
struct PlyBytes {
  bool bigEndian = false;
  std::string data;
  template <class T>
  PlyBytes& put(T value) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    const std::uint16_t one = 1;
    const bool hostLittle = *reinterpret_cast<const unsigned char*>(&one) == 1;
    if (bigEndian == hostLittle) std::reverse(b, b + sizeof(T));
    data.append(reinterpret_cast<const char*>(b), sizeof(T));
    return *this;
  }
};

TEST(MeshIo, BinaryPlyInBothByteOrdersWithMixedTypesAndExtraElements) {
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big-endian" : "little-endian");
    const std::string path = tmpPath(big ? "mixed_be.ply" : "mixed_le.ply");
    PlyBytes b;
    b.bigEndian = big;
    // element material 2: a name as a uchar list and a float
    b.put<std::uint8_t>(3).put<std::uint8_t>('r').put<std::uint8_t>('e').put<std::uint8_t>('d').put(0.5f);
    b.put<std::uint8_t>(0).put(0.25f);
    // element vertex 4: flags, x (float), y (double), z (short), neighbours (list ushort int), u16, u, v
    const float x[4] = {-1.5f, 2.25f, 3.f, 1e-3f};
    const double y[4] = {0.1, -2.0, 1e6, 0.};
    const std::int16_t z[4] = {-32768, 7, 32767, 0};
    const float uv[4][2] = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
    for (int i = 0; i < 4; ++i) {
      b.put<std::uint8_t>(static_cast<std::uint8_t>(200 + i)).put(x[i]).put(y[i]).put(z[i]);
      b.put<std::uint16_t>(static_cast<std::uint16_t>(i));  // a list of i ints
      for (int k = 0; k < i; ++k) b.put<std::int32_t>(-k);
      b.put<std::uint16_t>(65535).put(uv[i][0]).put(uv[i][1]);
    }
    // element face 2: the 'vertex_index' spelling with uint indices, and an int8 tag
    b.put<std::uint8_t>(4).put<std::uint32_t>(0).put<std::uint32_t>(1).put<std::uint32_t>(2).put<std::uint32_t>(3);
    b.put<std::int8_t>(-1);
    b.put<std::uint8_t>(3).put<std::uint32_t>(3).put<std::uint32_t>(2).put<std::uint32_t>(1).put<std::int8_t>(5);
    // element edge 1: two ints
    b.put<std::int32_t>(0).put<std::int32_t>(3);
    writeText(path, std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\ncomment tricam test\nelement material 2\nproperty list uchar uchar name\n"
                        "property float shininess\nelement vertex 4\nproperty uchar flags\nproperty float x\n"
                        "property double y\nproperty short z\nproperty list ushort int neighbours\n"
                        "property ushort u16\nproperty float u\nproperty float v\nelement face 2\n"
                        "property list uchar uint vertex_index\nproperty int8 tag\nelement edge 1\n"
                        "property int a\nproperty int b\nend_header\n" +
                        b.data);
    const TriangleMesh m = loadMesh(path);
    ASSERT_EQ(m.vertices.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(m.vertices[i], Eigen::Vector3f(x[i], static_cast<float>(y[i]), static_cast<float>(z[i]))) << i;
    }
    ASSERT_EQ(m.uvs.size(), 4u);
    EXPECT_EQ(m.uvs[2], Eigen::Vector2f(1.f, 1.f));
    EXPECT_EQ(m.uvs[3], Eigen::Vector2f(0.f, 1.f));
    ASSERT_EQ(m.faces.size(), 3u);
    EXPECT_EQ(m.faces[0], (std::array<int, 3>{0, 1, 2}));
    EXPECT_EQ(m.faces[1], (std::array<int, 3>{0, 2, 3}));
    EXPECT_EQ(m.faces[2], (std::array<int, 3>{3, 2, 1}));
  }
}

TEST(MeshIo, AsciiPlyWithExtraElementsAndPropertiesAndCrLf) {
  const std::string path = tmpPath("extras.ply");
  // Properties before and after x y z, a list inside the vertex element, an edge element with a list before
  // the vertices and one after the faces, texture_u/texture_v, CRLF header lines.
  writeText(path,
            "ply\r\nformat ascii 1.0\r\nobj_info made by hand\r\nelement edge 2\r\n"
            "property list uchar int vertex_indices\r\nproperty uchar red\r\n"
            "element vertex 3\r\nproperty float confidence\r\nproperty list uchar float junk\r\nproperty float x\r\n"
            "property float y\r\nproperty float z\r\nproperty float texture_u\r\nproperty float texture_v\r\n"
            "property int label\r\n"
            "element face 1\r\nproperty uchar flags\r\nproperty list uchar int vertex_indices\r\nproperty float q\r\n"
            "element extra 1\r\nproperty list int uint values\r\nend_header\r\n"
            "2 0 1 255\r\n3 0 1 2 0\r\n"
            "0.9 2 7 8 1 2 3 0.25 0.75 -4\r\n0.8 0 4 5 6 0.5 0.5 5\r\n0.7 1 9 7 8 9 1 0 6\r\n"
            "1 3 2 1 0 0.5\r\n"
            "4 1 2 3 4\r\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.vertices[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(m.vertices[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(m.vertices[2], Eigen::Vector3f(7, 8, 9));
  ASSERT_EQ(m.uvs.size(), 3u);
  EXPECT_EQ(m.uvs[0], Eigen::Vector2f(0.25f, 0.75f));
  EXPECT_EQ(m.uvs[2], Eigen::Vector2f(1, 0));
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.faces[0], (std::array<int, 3>{2, 1, 0}));
}

TEST(MeshIo, AsciiPlyWithIntegerAndDoubleProperties) {
  const std::string path = tmpPath("types.ply");
  writeText(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty uchar x\nproperty ushort y\nproperty double z\n"
            "property char s\nproperty uint16 t\nelement face 1\nproperty list uint8 int32 vertex_indices\n"
            "end_header\n255 65535 -0.125 -128 3\n0 0 1e-3 127 0\n+7 12 2.5 0 65535\n3 0 1 2\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.vertices.size(), 3u);
  EXPECT_EQ(m.vertices[0], Eigen::Vector3f(255, 65535, -0.125f));
  EXPECT_EQ(m.vertices[1], Eigen::Vector3f(0, 0, 1e-3f));
  EXPECT_EQ(m.vertices[2], Eigen::Vector3f(7, 12, 2.5f));
  ASSERT_EQ(m.uvs.size(), 3u);
  EXPECT_EQ(m.uvs[0], Eigen::Vector2f(-128, 3));
  EXPECT_EQ(m.uvs[2], Eigen::Vector2f(0, 65535));
  // A float below float's range reads as zero.
  const std::string tiny = tmpPath("types_tiny.ply");
  writeText(tiny,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "1e-50 0 0\n1 -1e-60 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(loadMesh(tiny).vertices[1], Eigen::Vector3f(1, 0, 0));
  // A value outside its declared type, or not a number, names the line and the token.
  const std::string bad = tmpPath("types_bad.ply");
  writeText(bad,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty uchar x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n256 0 0\n0 1 0\n3 0 1 2\n");
  expectGeometryError([&] { loadMesh(bad); }, {bad, "line 11", "'256'", "uchar"});
  writeText(bad,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0x\n3 0 1 2\n");
  expectGeometryError([&] { loadMesh(bad); }, {bad, "line 12", "'0x'"});
  writeText(bad,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
  expectGeometryError([&] { loadMesh(bad); }, {bad, "vertex 1 is not finite"});
}

TEST(MeshIo, MalformedPlyHeaderThrowsInsteadOfAborting) {
  // A misspelt 'element face' line: the face list would otherwise belong to the vertex element.
  const std::string path = tmpPath("misspelt.ply");
  PlyBytes b;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(v);
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
  writeText(path,
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelemnt face 1\nproperty list uchar int vertex_indices\nend_header\n" +
                b.data);
  expectGeometryError([&] { loadMesh(path); }, {path, "line 7", "'elemnt'"});
  // Misspelt as an unknown element: it is skipped, and the file has no faces.
  writeText(path,
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement fcae 1\nproperty list uchar int vertex_indices\nend_header\n" +
                b.data);
  expectGeometryError([&] { loadMesh(path); }, {path, "no faces"});
  // Other header faults.
  writeText(path, "ply\nformat binary_middle_endian 1.0\nend_header\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 2", "binary_middle_endian"});
  writeText(path, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "end_header"});
  writeText(path, "PLY\nformat ascii 1.0\nend_header\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "not a PLY file"});
  writeText(path, "ply\nformat ascii 1.0\nelement vertex 3\nproperty list float int x\nend_header\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 4", "count type"});
  writeText(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "non-integer index type"});
  // The message is one line whatever bytes the header holds.
  writeText(path, std::string("ply\nformat ascii 1.0\n\x01\x02" "bo\x7fgus\r x\nend_header\n"));
  try {
    loadMesh(path);
    ADD_FAILURE() << "no GeometryError thrown";
  } catch (const GeometryError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\x01'), std::string::npos) << e.what();
  }
}

TEST(MeshIo, PlyCountsBeyondTheFileFailAtOnce) {
  const std::string path = tmpPath("huge.ply");
  PlyBytes b;
  for (int k = 0; k < 60; ++k) b.put(0.f);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  writeText(path, header + b.data);
  const auto t0 = std::chrono::steady_clock::now();
  expectGeometryError([&] { loadMesh(path); }, {path, "1000000000 'vertex' elements", "240 bytes"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  // The same count in ascii.
  writeText(path,
            "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "1000000000 'vertex' elements"});
  // Counts that fit the header check but not the data: truncated faces, a list count beyond the data, a
  // face with too many corners, and an index outside the vertices.
  const std::string small =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  PlyBytes v;
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) v.put(c);
  PlyBytes f = v;
  f.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2).put<std::uint8_t>(3);
  writeText(path, small + f.data);
  expectGeometryError([&] { loadMesh(path); }, {path, "element 'face' 1", "truncated"});
  f = v;
  f.put<std::uint8_t>(250).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2).put<std::uint8_t>(0);
  writeText(path, small + f.data);
  expectGeometryError([&] { loadMesh(path); }, {path, "element 'face' 0", "truncated"});
  writeText(path,
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list ushort uchar vertex_indices\nend_header\n" +
                PlyBytes(v).put<std::uint16_t>(1001).data + std::string(1001, '\0'));
  expectGeometryError([&] { loadMesh(path); }, {path, "face 0 has 1001 vertices", "at most 1000"});
  f = v;
  for (int k = 0; k < 2; ++k)
    f.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(k == 0 ? 1 : -2).put<std::int32_t>(2);
  writeText(path, small + f.data);
  expectGeometryError([&] { loadMesh(path); }, {path, "face 1 references vertex -2", "3 vertices"});
}

TEST(MeshIo, ObjWithNegativeIndicesNormalsAndContinuation) {
  const std::string path = tmpPath("relative.obj");
  writeText(path,
            "mtllib scene.mtl\no quad\ng group\ns off\nusemtl paint\n"
            "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1 0\nvt 0 1\nvn 0 0 1\n"
            "f -4/-4/-1 -3/-3/-1 \\\r\n   -2/-2/-1 -1/-1/-1  # a quad\r\n"
            "curv 0 1 1 2\n");
  const TriangleMesh m = loadMesh(path);
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.faces.size(), 2u);
  EXPECT_EQ(m.faces[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.faces[1], (std::array<int, 3>{0, 2, 3}));
  ASSERT_EQ(m.uvs.size(), 4u);
  EXPECT_EQ(m.uvs[2], Eigen::Vector2f(1, 1));

  const std::string vn = tmpPath("vn.obj");
  writeText(vn, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0.5\nf 1//1 2//1 3//1\nf 3//1 2//1 -1//1\n");
  const TriangleMesh n = loadMesh(vn);
  ASSERT_EQ(n.faces.size(), 2u);
  EXPECT_EQ(n.faces[1], (std::array<int, 3>{2, 1, 2}));
  EXPECT_TRUE(n.uvs.empty());  // corners without vt: no uvs
}

TEST(MeshIo, ObjFaultsNameTheLine) {
  const std::string path = tmpPath("faults.obj");
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "face 0 references vertex 3 but the file has 3 vertices"});
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "references vertex -1"});
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "references vertex -1"});
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 4", "face 0 has 2 vertices"});
  writeText(path, "v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 2", "'zero'"});
  writeText(path, "v 0 0\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 1", "v x y z"});
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 4", "bad face corner"});
  writeText(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "line 4", "bad face corner"});
  writeText(path, "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "vertex 1 is not finite"});
  std::string big = "v 0 0 0\nf";
  for (int k = 0; k < 1001; ++k) big += " 1";
  writeText(path, big + "\n");
  expectGeometryError([&] { loadMesh(path); }, {path, "face 0 has 1001 vertices", "at most 1000"});
}

TEST(MeshIo, ShippedTorusLoads) {
  const TriangleMesh m = loadMesh(std::string(TRICAM_DATA_DIR) + "/meshes/torus.ply");
  EXPECT_EQ(m.vertices.size(), 1152u);
  EXPECT_EQ(m.faces.size(), 2304u);  // 1152 quads
  ASSERT_EQ(m.uvs.size(), 1152u);
  EXPECT_EQ(m.vertices[1], Eigen::Vector3f(0.081250f, 0.f, 0.005694f));
  EXPECT_EQ(m.uvs[1], Eigen::Vector2f(0.f, 0.04167f));
  EXPECT_EQ(m.faces.back(), (std::array<int, 3>{1151, 0, 1128}));
}

}  // namespace
