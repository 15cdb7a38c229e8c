// tricam — virtual rig: the ray-casting core (see tricam/sim/raycast.h).
//
// Layout
// ------
// * Every object keeps its world → object transform as a plain float 3×4 matrix (R^T | −R^T p). Poses are
//   isometries, so a unit world direction stays unit in the object frame and the hit distance t is the same
//   in both frames: primitives are intersected exactly in their own frame with the caller's (tmin, tmax).
// * Analytic shapes (plane, box, sphere, cylinder) are closed-form tests; meshes go through a per-mesh BVH
//   in the object frame, built once in add() (binned SAH, leaves of ≤ 4 triangles). Meshes shared between
//   objects (same TriangleMesh pointer) share one BVH.
// * A top-level BVH over the objects' world AABBs is rebuilt by build().
// * Both levels are built as binary SAH trees and collapsed into 4-wide nodes that hold the boxes of their
//   children (the four slab tests in one SSE pass against a precomputed inverse direction). Traversal uses an
//   explicit fixed-size stack, nearest child first; the stack keeps each deferred child's entry distance so
//   that subtrees behind the current nearest hit are skipped. Mesh leaves are 4-wide triangle packets.
// * The hot loop only records (t, barycentrics, object, primitive); normal, point and uv are computed once
//   for the final hit.
// * Exact ties in t are broken towards the lower (object, primitive) so that the BVH and the brute-force
//   oracle return the same primitive even where two primitives meet.
#include <tricam/sim/raycast.h>
#include "coherent.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <unordered_map>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {
namespace sim {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = 3.14159265358979323846f;
constexpr int kMaxLeaf = 4;         ///< triangles (or objects) per BVH leaf
constexpr int kBins = 16;           ///< SAH bins per axis
constexpr int kMedianDepth = 48;    ///< below this depth the builder splits at the median (bounds the depth)
/// Traversal stack entries. The binary tree is at most kMedianDepth + 32 deep (median splits below that
/// depth halve the count); a 4-wide node pushes at most 3 entries per level of the collapsed tree, which is
/// no deeper than the binary one: 3 · 80 < 256.
constexpr int kStackSize = 256;
/// Conservative slab test: the exit distance is enlarged by a few ulps so that rounding in the slab
/// arithmetic never culls a box the ray actually touches (Ize, "Robust BVH ray traversal", 2013).
constexpr float kRobustExit = 1.0f + 4.0f * std::numeric_limits<float>::epsilon();

// ---- small float vector (kept trivial so the hot loops compile to plain scalar SSE code) ----------------
struct V3 {
  float x, y, z;
};
inline V3 toV3(const Eigen::Vector3f& e) { return {e.x(), e.y(), e.z()}; }
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float comp(V3 a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }
inline V3 vmin(V3 a, V3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
inline V3 vmax(V3 a, V3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
inline bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

struct Aabb {
  V3 lo{kInf, kInf, kInf};
  V3 hi{-kInf, -kInf, -kInf};
  void grow(V3 p) { lo = vmin(lo, p); hi = vmax(hi, p); }
  void grow(const Aabb& b) { lo = vmin(lo, b.lo); hi = vmax(hi, b.hi); }
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  /// Half the surface area (the SAH only needs ratios).
  float halfArea() const {
    if (empty()) return 0.f;
    const V3 e = hi - lo;
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

/// The builder's node (one box per node). Interior: count == 0 and `first` is the index of the first of two
/// adjacent children. Leaf: count > 0 and `first` indexes the first of `count` consecutive primitives.
/// Traversal uses WideNode (below), collapsed from these.
struct Node {
  float lo[3];
  int32_t first;
  float hi[3];
  int32_t count;
};

/// A ray prepared for slab tests.
struct TRay {
  V3 o, d, inv;
};
inline TRay prepare(V3 o, V3 d) { return {o, d, {1.f / d.x, 1.f / d.y, 1.f / d.z}}; }

/// max/min that ignore a NaN second operand (a zero direction component with the origin exactly on a slab
/// boundary gives 0·∞): the slab then simply does not constrain the interval, which is conservative.
inline float maxKeep(float a, float v) { return v > a ? v : a; }
inline float minKeep(float a, float v) { return v < a ? v : a; }

/// Entry distance of the ray into the node's box clipped to [tmin, tmax], or +∞ if it misses.
inline float boxEntry(const Node& n, const TRay& r, float tmin, float tmax) {
  const float x0 = (n.lo[0] - r.o.x) * r.inv.x, x1 = (n.hi[0] - r.o.x) * r.inv.x;
  const float y0 = (n.lo[1] - r.o.y) * r.inv.y, y1 = (n.hi[1] - r.o.y) * r.inv.y;
  const float z0 = (n.lo[2] - r.o.z) * r.inv.z, z1 = (n.hi[2] - r.o.z) * r.inv.z;
  float tn = maxKeep(maxKeep(maxKeep(tmin, std::min(x0, x1)), std::min(y0, y1)), std::min(z0, z1));
  float tf = minKeep(minKeep(minKeep(tmax, std::max(x0, x1)), std::max(y0, y1)), std::max(z0, z1));
  return tn <= tf * kRobustExit ? tn : kInf;
}

// ---- BVH builder (binned SAH), shared by the mesh level and the top level ----------------------------------
class BvhBuilder {
 public:
  /// `packet`: primitives tested together in a leaf (4 for SIMD triangle packets, 1 for objects); the SAH
  /// charges a leaf ⌈n / packet⌉ tests.
  BvhBuilder(const std::vector<Aabb>& boxes, const std::vector<V3>& centres, int packet, std::vector<Node>& nodes,
             std::vector<int>& order)
      : boxes_(boxes), centres_(centres), packet_(packet), nodes_(nodes), order_(order) {}

  void build() {
    const int n = static_cast<int>(boxes_.size());
    order_.resize(n);
    for (int i = 0; i < n; ++i) order_[i] = i;
    nodes_.clear();
    if (n == 0) return;
    nodes_.reserve(static_cast<size_t>(n) + 1);
    nodes_.resize(1);  // the root
    subdivide(0, 0, n, 0);
  }

 private:
  struct Bin {
    Aabb box;
    int count = 0;
  };

  void setBounds(Node& node, const Aabb& b) const {
    // Pad every box a little (relative to its size and position) so that flat boxes (a plane, a planar
    // mesh region) get a thickness and rounding in the frame change of the ray never loses a touching hit.
    const V3 e = b.hi - b.lo;
    const float mag = std::max({std::fabs(b.lo.x), std::fabs(b.lo.y), std::fabs(b.lo.z), std::fabs(b.hi.x),
                                std::fabs(b.hi.y), std::fabs(b.hi.z)});
    const float pad = 1e-5f * std::max({e.x, e.y, e.z}) + 1e-6f * mag + 1e-12f;
    node.lo[0] = b.lo.x - pad;
    node.lo[1] = b.lo.y - pad;
    node.lo[2] = b.lo.z - pad;
    node.hi[0] = b.hi.x + pad;
    node.hi[1] = b.hi.y + pad;
    node.hi[2] = b.hi.z + pad;
  }

  void makeLeaf(int node, int begin, int end) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
  }

  void subdivide(int node, int begin, int end, int depth) {
    Aabb bounds, cbounds;
    for (int i = begin; i < end; ++i) {
      bounds.grow(boxes_[order_[i]]);
      cbounds.grow(centres_[order_[i]]);
    }
    setBounds(nodes_[node], bounds);
    const int n = end - begin;
    if (n <= 1) return makeLeaf(node, begin, end);

    int mid = -1;
    if (depth < kMedianDepth) {
      // Binned SAH over all three axes. Cost in units of one primitive test; a traversal step costs 1.
      float bestCost = kInf;
      int bestAxis = -1, bestSplit = -1;
      for (int axis = 0; axis < 3; ++axis) {
        const float lo = comp(cbounds.lo, axis), ext = comp(cbounds.hi, axis) - lo;
        const float scale = kBins / ext;
        if (!(ext > 0.f) || !std::isfinite(scale)) continue;  // flat (or denormal) along this axis
        Bin bins[kBins];
        for (int i = begin; i < end; ++i) {
          const int p = order_[i];
          const int b = std::min(kBins - 1, static_cast<int>((comp(centres_[p], axis) - lo) * scale));
          bins[b].count++;
          bins[b].box.grow(boxes_[p]);
        }
        // Sweep from the right for the right-side costs, then from the left.
        float rightCost[kBins];
        Aabb acc;
        int cnt = 0;
        for (int b = kBins - 1; b > 0; --b) {
          acc.grow(bins[b].box);
          cnt += bins[b].count;
          rightCost[b] = tests(cnt) * acc.halfArea();
        }
        acc = Aabb();
        cnt = 0;
        for (int b = 0; b < kBins - 1; ++b) {
          acc.grow(bins[b].box);
          cnt += bins[b].count;
          if (cnt == 0 || cnt == n) continue;
          const float cost = tests(cnt) * acc.halfArea() + rightCost[b + 1];
          if (cost < bestCost) {
            bestCost = cost;
            bestAxis = axis;
            bestSplit = b;
          }
        }
      }
      if (bestAxis >= 0) {
        const float parentArea = bounds.halfArea();
        const float splitCost = 1.f + (parentArea > 0.f ? bestCost / parentArea : tests(n));
        if (n <= kMaxLeaf && tests(n) <= splitCost) return makeLeaf(node, begin, end);
        const float lo = comp(cbounds.lo, bestAxis);
        const float scale = kBins / (comp(cbounds.hi, bestAxis) - lo);
        const auto first = order_.begin() + begin, last = order_.begin() + end;
        // The same bin formula as above, so both sides are non-empty.
        mid = static_cast<int>(std::partition(first, last, [&](int p) {
                                 return std::min(kBins - 1, static_cast<int>((comp(centres_[p], bestAxis) - lo) *
                                                                             scale)) <= bestSplit;
                               }) -
                               order_.begin());
      } else if (n <= kMaxLeaf) {
        return makeLeaf(node, begin, end);  // all centroids coincide
      }
    } else if (n <= kMaxLeaf) {
      return makeLeaf(node, begin, end);
    }
    if (mid <= begin || mid >= end) {
      // Deep tree or coincident centroids: split at the median along the widest centroid axis (halves the
      // count, so the depth stays bounded).
      const V3 e = cbounds.hi - cbounds.lo;
      const int axis = (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
      mid = begin + n / 2;
      std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                       [&](int a, int b) { return comp(centres_[a], axis) < comp(centres_[b], axis); });
    }
    const int child = static_cast<int>(nodes_.size());
    nodes_.resize(nodes_.size() + 2);
    nodes_[node].first = child;
    nodes_[node].count = 0;
    subdivide(child, begin, mid, depth + 1);
    subdivide(child + 1, mid, end, depth + 1);
  }

  float tests(int n) const { return static_cast<float>((n + packet_ - 1) / packet_); }

  const std::vector<Aabb>& boxes_;
  const std::vector<V3>& centres_;
  const int packet_;
  std::vector<Node>& nodes_;
  std::vector<int>& order_;
};

// ---- traversal layout ------------------------------------------------------------------------------------
/// Traversal node: the binary SAH tree collapsed to 4 children per node (halving the depth and so the
/// dependent loads and mispredicted branches per ray). Boxes are SoA, one SSE vector per bound and axis;
/// the 4 slab tests of a node run together. A child reference is a WideNode index (count 0) or a leaf: the
/// first primitive (or triangle packet) and the count (1 … 4). Unused slots have bit k of `valid` clear.
struct alignas(64) WideNode {
  float lo[3][4];
  float hi[3][4];
  int32_t ref[4];
  int8_t count[4];
  int32_t valid;
};
static_assert(sizeof(WideNode) == 128, "a wide node is two cache lines");

/// A flattened BVH ready for traversal.
struct Tree {
  std::vector<WideNode> nodes;
  Node rootBox{{kInf, kInf, kInf}, 0, {-kInf, -kInf, -kInf}, 0};  ///< bounds of everything (no children)
  int32_t rootRef = 0, rootCount = 0;  ///< the root reference (a leaf when the whole tree is one leaf)
  bool empty = true;
};

/// Collapses the binary interior node `b` into a wide node (recursively); returns its index.
int32_t collapse(const std::vector<Node>& bin, int32_t b, std::vector<WideNode>& out) {
  // Start from the two children and repeatedly open the interior child with the largest surface area.
  int32_t child[4] = {bin[b].first, bin[b].first + 1, -1, -1};
  int n = 2;
  auto area = [&](int32_t i) {
    const Node& c = bin[i];
    const float ex = c.hi[0] - c.lo[0], ey = c.hi[1] - c.lo[1], ez = c.hi[2] - c.lo[2];
    return ex * ey + ey * ez + ez * ex;
  };
  while (n < 4) {
    int best = -1;
    for (int k = 0; k < n; ++k)
      if (bin[child[k]].count == 0 && (best < 0 || area(child[k]) > area(child[best]))) best = k;
    if (best < 0) break;
    const int32_t opened = child[best];
    child[best] = bin[opened].first;
    child[n++] = bin[opened].first + 1;
  }
  const int32_t self = static_cast<int32_t>(out.size());
  out.emplace_back();
  WideNode w{};
  for (int k = 0; k < 4; ++k) {
    if (k >= n) continue;  // unused slot: zero box, not valid
    const Node& c = bin[child[k]];
    for (int a = 0; a < 3; ++a) {
      w.lo[a][k] = c.lo[a];
      w.hi[a][k] = c.hi[a];
    }
    w.ref[k] = c.count == 0 ? collapse(bin, child[k], out) : c.first;
    w.count[k] = static_cast<int8_t>(c.count);
    w.valid |= 1 << k;
  }
  out[self] = w;
  return self;
}

/// Converts the builder's binary nodes into the wide traversal tree.
Tree flatten(const std::vector<Node>& bin) {
  Tree tree;
  if (bin.empty()) return tree;
  tree.empty = false;
  tree.nodes.reserve(bin.size() / 3 + 1);
  tree.rootBox = bin[0];
  tree.rootCount = bin[0].count;
  tree.rootRef = bin[0].count == 0 ? collapse(bin, 0, tree.nodes) : bin[0].first;
  return tree;
}

// ---- mesh data ------------------------------------------------------------------------------------------
/// A triangle prepared for Möller–Trumbore (vertex 0 and the two edges from it); packed into TriPackets
/// for the BVH, built on the fly from the source mesh by the brute-force oracle.
struct Tri {
  V3 v0, e1, e2;
  int32_t face;  ///< index into TriangleMesh::faces
};

/// The triangles of one BVH leaf (up to 4) in SoA form for the 4-wide test. Unused lanes are all-zero
/// triangles (det = 0: never hit) with face −1.
struct alignas(16) TriPacket {
  float v0[3][4], e1[3][4], e2[3][4];
  int32_t face[4];
};
static_assert(kMaxLeaf == 4, "a leaf is one 4-wide triangle packet");

struct MeshData {
  std::shared_ptr<const TriangleMesh> src;
  Tree tree;                      ///< leaf references index `packets`
  std::vector<TriPacket> packets;
  std::vector<int32_t> validFaces;  ///< non-degenerate faces in file order (the brute-force oracle)
  Aabb bounds;                    ///< object frame
};

/// The triangle of face `f` in the exact float arithmetic the BVH uses (so the oracle's t is identical).
inline Tri makeTri(const TriangleMesh& m, int f) {
  const auto& ix = m.faces[f];
  const V3 a = toV3(m.vertices[ix[0]]), b = toV3(m.vertices[ix[1]]), c = toV3(m.vertices[ix[2]]);
  return Tri{a, b - a, c - a, f};
}

/// Möller–Trumbore, double-sided. Accepts t ∈ (tmin, tmax].
inline bool hitTri(const Tri& tri, const TRay& r, float tmin, float tmax, float& t, float& b1, float& b2) {
  const V3 p = cross(r.d, tri.e2);
  const float det = dot(tri.e1, p);
  if (det == 0.f) return false;  // ray parallel to the triangle's plane
  const float inv = 1.f / det;
  const V3 s = r.o - tri.v0;
  const float u = dot(s, p) * inv;
  if (!(u >= 0.f && u <= 1.f)) return false;
  const V3 q = cross(s, tri.e1);
  const float v = dot(r.d, q) * inv;
  if (!(v >= 0.f && u + v <= 1.f)) return false;
  const float tt = dot(tri.e2, q) * inv;
  if (!(tt > tmin && tt <= tmax)) return false;
  t = tt;
  b1 = u;
  b2 = v;
  return true;
}

// ---- objects --------------------------------------------------------------------------------------------
/// The running best hit. Initialised with t = the largest float below the caller's tmax and object =
/// INT_MAX, so "t ≤ best.t and better()" implements t < tmax with the deterministic tie-break.
struct HitRec {
  float t;
  float b1 = 0.f, b2 = 0.f;
  int object = INT_MAX;
  int prim = INT_MAX;
};
inline bool better(float t, int object, int prim, const HitRec& h) {
  return t < h.t || (t == h.t && (object < h.object || (object == h.object && prim < h.prim)));
}
/// The largest float below `x` (std::nextafter without the libm call on the common paths).
inline float belowFloat(float x) {
  if (x == kInf) return std::numeric_limits<float>::max();
  if (x > 0.f && std::isfinite(x)) {
    uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    --bits;
    std::memcpy(&x, &bits, sizeof bits);
    return x;
  }
  return std::nextafter(x, -kInf);
}

/// Hot per-object data: world → object transform and the shape parameters.
struct Obj {
  float m[12];  ///< row-major 3×4: local = M · (world, 1)
  ShapeType type;
  float a, b, c;  ///< plane: half x, half y; box: half extents; sphere: r, r²; cylinder: r, r², half height
  const MeshData* mesh;
};

inline V3 toLocalPoint(const Obj& o, V3 p) {
  return {o.m[0] * p.x + o.m[1] * p.y + o.m[2] * p.z + o.m[3], o.m[4] * p.x + o.m[5] * p.y + o.m[6] * p.z + o.m[7],
          o.m[8] * p.x + o.m[9] * p.y + o.m[10] * p.z + o.m[11]};
}
inline V3 toLocalDir(const Obj& o, V3 d) {
  return {o.m[0] * d.x + o.m[1] * d.y + o.m[2] * d.z, o.m[4] * d.x + o.m[5] * d.y + o.m[6] * d.z,
          o.m[8] * d.x + o.m[9] * d.y + o.m[10] * d.z};
}
/// Object → world for a direction: R = (M's rotation)^T.
inline V3 toWorldDir(const Obj& o, V3 d) {
  return {o.m[0] * d.x + o.m[4] * d.y + o.m[8] * d.z, o.m[1] * d.x + o.m[5] * d.y + o.m[9] * d.z,
          o.m[2] * d.x + o.m[6] * d.y + o.m[10] * d.z};
}

// Analytic primitives in the object frame. Each returns the nearest t ∈ (tmin, tmax] and the face id.
inline bool hitPlane(const Obj& ob, V3 o, V3 d, float tmin, float tmax, float& t, int& prim) {
  if (d.z == 0.f) return false;  // parallel (a ray in the plane meets it in a segment of zero area: a miss)
  const float tt = -o.z / d.z;
  if (!(tt > tmin && tt <= tmax)) return false;
  const float x = o.x + tt * d.x, y = o.y + tt * d.y;
  if (!(std::fabs(x) <= ob.a && std::fabs(y) <= ob.b)) return false;
  t = tt;
  prim = 0;
  return true;
}

inline bool hitBox(const Obj& ob, V3 o, V3 d, float tmin, float tmax, float& t, int& prim) {
  const float h[3] = {ob.a, ob.b, ob.c};
  const float org[3] = {o.x, o.y, o.z}, dir[3] = {d.x, d.y, d.z};
  float tn = -kInf, tf = kInf;
  int fn = 0, ff = 0;
  for (int k = 0; k < 3; ++k) {
    if (dir[k] == 0.f) {
      if (org[k] < -h[k] || org[k] > h[k]) return false;
      continue;  // inside this slab for every t
    }
    const float inv = 1.f / dir[k];
    float t0 = (-h[k] - org[k]) * inv, t1 = (h[k] - org[k]) * inv;  // t0 on the −k face, t1 on the +k face
    int f0 = 2 * k + 1, f1 = 2 * k;
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(f0, f1);
    }
    if (t0 > tn) { tn = t0; fn = f0; }
    if (t1 < tf) { tf = t1; ff = f1; }
  }
  if (!(tn <= tf)) return false;
  if (tn > tmin && tn <= tmax) {
    t = tn;
    prim = fn;
    return true;
  }
  if (tn <= tmin && tf > tmin && tf <= tmax) {  // origin inside the box (or tmin cuts the entry): exit face
    t = tf;
    prim = ff;
    return true;
  }
  return false;
}

inline bool hitSphere(const Obj& ob, V3 o, V3 d, float tmin, float tmax, float& t, int& prim) {
  // Roots of |o + t d|² = r² with |d| = 1: t = −b ± √(r² − |o − b d|²), b = o·d. The discriminant from the
  // closest-approach vector is far more accurate in float than b² − c.
  const float b = dot(o, d);
  const V3 f = o - b * d;
  const float disc = ob.b - dot(f, f);
  if (disc < 0.f) return false;
  const float s = std::sqrt(disc);
  const float t0 = -b - s, t1 = -b + s;
  if (t0 > tmin && t0 <= tmax) { t = t0; prim = 0; return true; }
  if (t1 > tmin && t1 <= tmax) { t = t1; prim = 0; return true; }
  return false;
}

inline bool hitCylinder(const Obj& ob, V3 o, V3 d, float tmin, float tmax, float& t, int& prim) {
  const float r2 = ob.b, hh = ob.c;
  bool found = false;
  // Side: the same closest-approach form as the sphere, in the x–y projection.
  const float a = d.x * d.x + d.y * d.y;
  if (a > 0.f) {
    const float sa = std::sqrt(a);
    const float ux = d.x / sa, uy = d.y / sa;
    const float b = o.x * ux + o.y * uy;
    const float fx = o.x - b * ux, fy = o.y - b * uy;
    const float disc = r2 - (fx * fx + fy * fy);
    if (disc >= 0.f) {
      const float s = std::sqrt(disc);
      const float roots[2] = {(-b - s) / sa, (-b + s) / sa};
      for (float tt : roots) {
        if (tt > tmin && tt <= tmax && std::fabs(o.z + tt * d.z) <= hh) {
          t = tmax = tt;
          prim = 0;
          found = true;
          break;
        }
      }
    }
  }
  // Caps.
  if (d.z != 0.f) {
    const float inv = 1.f / d.z;
    const float tt0 = (hh - o.z) * inv, tt1 = (-hh - o.z) * inv;  // top (+z, face 1), bottom (−z, face 2)
    const float caps[2] = {tt0, tt1};
    for (int k = 0; k < 2; ++k) {
      const float tt = caps[k];
      if (!(tt > tmin && tt <= tmax)) continue;
      if (found && tt == tmax) continue;  // keep the lower face id on an exact tie (side = 0 < caps)
      const float x = o.x + tt * d.x, y = o.y + tt * d.y;
      if (x * x + y * y <= r2) {
        t = tmax = tt;
        prim = 1 + k;
        found = true;
      }
    }
  }
  return found;
}

#if defined(__SSE2__)
/// The ray broadcast for the 4-wide box test.
struct WideRay {
  explicit WideRay(const TRay& r)
      : ox(_mm_set1_ps(r.o.x)), oy(_mm_set1_ps(r.o.y)), oz(_mm_set1_ps(r.o.z)),
        ix(_mm_set1_ps(r.inv.x)), iy(_mm_set1_ps(r.inv.y)), iz(_mm_set1_ps(r.inv.z)) {}
  __m128 ox, oy, oz, ix, iy, iz;
};

/// Slab tests of the 4 children of `n`: returns the mask of children hit within [tmin, tmax] and their
/// entry distances in tn[0 … 3].
inline int testWide(const WideNode& n, const WideRay& r, __m128 tmin, float tmax, float* tn) {
  const __m128 ax = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.lo[0]), r.ox), r.ix);
  const __m128 bx = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.hi[0]), r.ox), r.ix);
  const __m128 ay = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.lo[1]), r.oy), r.iy);
  const __m128 by = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.hi[1]), r.oy), r.iy);
  const __m128 az = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.lo[2]), r.oz), r.iz);
  const __m128 bz = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.hi[2]), r.oz), r.iz);
  const __m128 tnear =
      _mm_max_ps(_mm_max_ps(_mm_min_ps(ax, bx), _mm_min_ps(ay, by)), _mm_max_ps(_mm_min_ps(az, bz), tmin));
  const __m128 tfar = _mm_mul_ps(
      _mm_min_ps(_mm_min_ps(_mm_max_ps(ax, bx), _mm_max_ps(ay, by)), _mm_min_ps(_mm_max_ps(az, bz), _mm_set1_ps(tmax))),
      _mm_set1_ps(kRobustExit));
  _mm_store_ps(tn, tnear);
  return _mm_movemask_ps(_mm_cmple_ps(tnear, tfar)) & n.valid;
}
#else
struct WideRay {
  explicit WideRay(const TRay& r) : ray(r) {}
  TRay ray;
};
inline int testWide(const WideNode& n, const WideRay& w, float tmin, float tmax, float* tn) {
  int mask = 0;
  for (int k = 0; k < 4; ++k) {
    const Node c{{n.lo[0][k], n.lo[1][k], n.lo[2][k]}, 0, {n.hi[0][k], n.hi[1][k], n.hi[2][k]}, 0};
    tn[k] = boxEntry(c, w.ray, tmin, tmax);
    if (tn[k] != kInf) mask |= 1 << k;
  }
  return mask & n.valid;
}
#endif

/// Stack entry: a deferred child reference and the distance at which the ray enters it.
struct StackEntry {
  int32_t ref, count;
  float t;
};

/// Visits the leaves of `tree` hit by `r` within (tmin, tmax], nearest child first. `tmax` is read through
/// the reference on every step, so a leaf callback that lowers it (a nearer hit) prunes the rest.
/// `leaf(first, count)` returns true to stop (any-hit queries). Returns whether it was stopped.
template <class LeafFn>
inline bool traverse(const Tree& tree, const TRay& r, float tmin, const float& tmax, LeafFn&& leaf) {
  if (tree.empty || boxEntry(tree.rootBox, r, tmin, tmax) == kInf) return false;
  const WideNode* nodes = tree.nodes.data();
  const WideRay wr(r);
#if defined(__SSE2__)
  const __m128 vtmin = _mm_set1_ps(tmin);
#else
  const float vtmin = tmin;
#endif
  StackEntry stack[kStackSize];
  int sp = 0;
  int32_t ref = tree.rootRef, count = tree.rootCount;
  for (;;) {
    if (count == 0) {
      const WideNode& n = nodes[ref];
      alignas(16) float tn[4];
      int mask = testWide(n, wr, vtmin, tmax, tn);
      if (mask != 0) {
        const int k0 = __builtin_ctz(mask);
        mask &= mask - 1;
        if (mask == 0) {  // one child hit: descend
          ref = n.ref[k0];
          count = n.count[k0];
          continue;
        }
        const int k1 = __builtin_ctz(mask);
        mask &= mask - 1;
        if (mask == 0) {  // two: descend into the nearer, defer the other
          const int nearK = tn[k1] < tn[k0] ? k1 : k0, farK = nearK == k0 ? k1 : k0;
          stack[sp++] = {n.ref[farK], n.count[farK], tn[farK]};
          ref = n.ref[nearK];
          count = n.count[nearK];
          continue;
        }
        // Three or four: push all, sort the pushed entries far → near, and continue with the nearest.
        const int base = sp;
        stack[sp++] = {n.ref[k0], n.count[k0], tn[k0]};
        stack[sp++] = {n.ref[k1], n.count[k1], tn[k1]};
        for (; mask; mask &= mask - 1) {
          const int k = __builtin_ctz(mask);
          stack[sp++] = {n.ref[k], n.count[k], tn[k]};
        }
        for (int i = base + 1; i < sp; ++i) {
          const StackEntry e = stack[i];
          int j = i;
          for (; j > base && stack[j - 1].t < e.t; --j) stack[j] = stack[j - 1];
          stack[j] = e;
        }
        const StackEntry& e = stack[--sp];
        ref = e.ref;
        count = e.count;
        continue;
      }
    } else if (leaf(ref, count)) {
      return true;
    }
    // Pop the nearest deferred child that can still hold a nearer hit.
    for (;;) {
      if (sp == 0) return false;
      const StackEntry& e = stack[--sp];
      if (e.t <= tmax) {
        ref = e.ref;
        count = e.count;
        break;
      }
    }
  }
}

#if defined(__SSE2__)
/// Möller–Trumbore on a packet of 4 triangles, in the same operation order as hitTri (so, without FMA
/// contraction, bit-identical to the scalar oracle). Returns the lanes hit with t ∈ (tmin, tmax] and their
/// t, b1, b2.
inline int hitPacket(const TriPacket& p, const WideRay& r, const __m128 dx, const __m128 dy, const __m128 dz,
                     __m128 tmin, float tmax, float* t, float* b1, float* b2) {
  const __m128 e1x = _mm_load_ps(p.e1[0]), e1y = _mm_load_ps(p.e1[1]), e1z = _mm_load_ps(p.e1[2]);
  const __m128 e2x = _mm_load_ps(p.e2[0]), e2y = _mm_load_ps(p.e2[1]), e2z = _mm_load_ps(p.e2[2]);
  // p = d × e2, det = e1 · p
  const __m128 px = _mm_sub_ps(_mm_mul_ps(dy, e2z), _mm_mul_ps(dz, e2y));
  const __m128 py = _mm_sub_ps(_mm_mul_ps(dz, e2x), _mm_mul_ps(dx, e2z));
  const __m128 pz = _mm_sub_ps(_mm_mul_ps(dx, e2y), _mm_mul_ps(dy, e2x));
  const __m128 det = _mm_add_ps(_mm_add_ps(_mm_mul_ps(e1x, px), _mm_mul_ps(e1y, py)), _mm_mul_ps(e1z, pz));
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f);
  const __m128 inv = _mm_div_ps(one, det);
  // s = o − v0, u = (s · p) / det
  const __m128 sx = _mm_sub_ps(r.ox, _mm_load_ps(p.v0[0]));
  const __m128 sy = _mm_sub_ps(r.oy, _mm_load_ps(p.v0[1]));
  const __m128 sz = _mm_sub_ps(r.oz, _mm_load_ps(p.v0[2]));
  const __m128 u = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(sx, px), _mm_mul_ps(sy, py)), _mm_mul_ps(sz, pz)), inv);
  // q = s × e1, v = (d · q) / det, t = (e2 · q) / det
  const __m128 qx = _mm_sub_ps(_mm_mul_ps(sy, e1z), _mm_mul_ps(sz, e1y));
  const __m128 qy = _mm_sub_ps(_mm_mul_ps(sz, e1x), _mm_mul_ps(sx, e1z));
  const __m128 qz = _mm_sub_ps(_mm_mul_ps(sx, e1y), _mm_mul_ps(sy, e1x));
  const __m128 v = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, qx), _mm_mul_ps(dy, qy)), _mm_mul_ps(dz, qz)), inv);
  const __m128 tt = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(e2x, qx), _mm_mul_ps(e2y, qy)), _mm_mul_ps(e2z, qz)), inv);
  // Ordered comparisons are false for NaN, like the scalar "!(…)" tests.
  __m128 ok = _mm_and_ps(_mm_cmpneq_ps(det, zero), _mm_and_ps(_mm_cmpge_ps(u, zero), _mm_cmple_ps(u, one)));
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpge_ps(v, zero), _mm_cmple_ps(_mm_add_ps(u, v), one)));
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(tt, tmin), _mm_cmple_ps(tt, _mm_set1_ps(tmax))));
  const int mask = _mm_movemask_ps(ok);
  if (mask) {
    _mm_store_ps(t, tt);
    _mm_store_ps(b1, u);
    _mm_store_ps(b2, v);
  }
  return mask;
}
#endif

/// Nearest hit in a mesh BVH, updating `best` (object-frame ray `r`, object index `obj`).
inline void traverseMeshNearest(const MeshData& m, const TRay& r, float tmin, int obj, HitRec& best) {
  const TriPacket* packets = m.packets.data();
#if defined(__SSE2__)
  const WideRay wr(r);
  const __m128 dx = _mm_set1_ps(r.d.x), dy = _mm_set1_ps(r.d.y), dz = _mm_set1_ps(r.d.z);
  const __m128 vtmin = _mm_set1_ps(tmin);
#endif
  traverse(m.tree, r, tmin, best.t, [&](int32_t first, int32_t) {
    const TriPacket& p = packets[first];
    alignas(16) float t[4], b1[4], b2[4];
#if defined(__SSE2__)
    int mask = hitPacket(p, wr, dx, dy, dz, vtmin, best.t, t, b1, b2);
#else
    int mask = 0;
    for (int k = 0; k < 4; ++k) {
      const Tri tri{{p.v0[0][k], p.v0[1][k], p.v0[2][k]}, {p.e1[0][k], p.e1[1][k], p.e1[2][k]},
                    {p.e2[0][k], p.e2[1][k], p.e2[2][k]}, p.face[k]};
      if (hitTri(tri, r, tmin, best.t, t[k], b1[k], b2[k])) mask |= 1 << k;
    }
#endif
    for (; mask; mask &= mask - 1) {
      const int k = __builtin_ctz(mask);
      if (better(t[k], obj, p.face[k], best)) {
        best.t = t[k];
        best.b1 = b1[k];
        best.b2 = b2[k];
        best.object = obj;
        best.prim = p.face[k];
      }
    }
    return false;
  });
}

/// Any hit in a mesh BVH with t ∈ (tmin, tmax].
inline bool traverseMeshAny(const MeshData& m, const TRay& r, float tmin, float tmax) {
  const TriPacket* packets = m.packets.data();
#if defined(__SSE2__)
  const WideRay wr(r);
  const __m128 dx = _mm_set1_ps(r.d.x), dy = _mm_set1_ps(r.d.y), dz = _mm_set1_ps(r.d.z);
  const __m128 vtmin = _mm_set1_ps(tmin);
#endif
  return traverse(m.tree, r, tmin, tmax, [&](int32_t first, int32_t) {
    const TriPacket& p = packets[first];
    alignas(16) float t[4], b1[4], b2[4];
#if defined(__SSE2__)
    return hitPacket(p, wr, dx, dy, dz, vtmin, tmax, t, b1, b2) != 0;
#else
    for (int k = 0; k < 4; ++k) {
      const Tri tri{{p.v0[0][k], p.v0[1][k], p.v0[2][k]}, {p.e1[0][k], p.e1[1][k], p.e1[2][k]},
                    {p.e2[0][k], p.e2[1][k], p.e2[2][k]}, p.face[k]};
      if (hitTri(tri, r, tmin, tmax, t[k], b1[k], b2[k])) return true;
    }
    return false;
#endif
  });
}

/// Nearest hit of one object (any type), updating `best`.
inline void hitObjectNearest(const Obj& ob, int index, V3 wo, V3 wd, float tmin, HitRec& best) {
  const V3 o = toLocalPoint(ob, wo), d = toLocalDir(ob, wd);
  float t = 0.f;
  int prim = 0;
  bool hit = false;
  switch (ob.type) {
    case ShapeType::kPlane: hit = hitPlane(ob, o, d, tmin, best.t, t, prim); break;
    case ShapeType::kBox: hit = hitBox(ob, o, d, tmin, best.t, t, prim); break;
    case ShapeType::kSphere: hit = hitSphere(ob, o, d, tmin, best.t, t, prim); break;
    case ShapeType::kCylinder: hit = hitCylinder(ob, o, d, tmin, best.t, t, prim); break;
    case ShapeType::kMesh: traverseMeshNearest(*ob.mesh, prepare(o, d), tmin, index, best); return;
  }
  if (hit && better(t, index, prim, best)) {
    best.t = t;
    best.object = index;
    best.prim = prim;
  }
}

/// Whether one object is hit with t ∈ (tmin, tmax].
inline bool hitObjectAny(const Obj& ob, V3 wo, V3 wd, float tmin, float tmax) {
  const V3 o = toLocalPoint(ob, wo), d = toLocalDir(ob, wd);
  float t;
  int prim;
  switch (ob.type) {
    case ShapeType::kPlane: return hitPlane(ob, o, d, tmin, tmax, t, prim);
    case ShapeType::kBox: return hitBox(ob, o, d, tmin, tmax, t, prim);
    case ShapeType::kSphere: return hitSphere(ob, o, d, tmin, tmax, t, prim);
    case ShapeType::kCylinder: return hitCylinder(ob, o, d, tmin, tmax, t, prim);
    case ShapeType::kMesh: return traverseMeshAny(*ob.mesh, prepare(o, d), tmin, tmax);
  }
  return false;
}

const char* typeName(ShapeType t) {
  switch (t) {
    case ShapeType::kPlane: return "plane";
    case ShapeType::kBox: return "box";
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kMesh: return "mesh";
  }
  return "?";
}

[[noreturn]] void fail(const std::string& name, ShapeType type, const std::string& what) {
  throw GeometryError("SceneGeometry::add: " + std::string(typeName(type)) + " '" + name + "': " + what);
}

/// Empty if `pose` is a usable rigid transform, else what is wrong with it.
std::string poseProblem(const Eigen::Isometry3f& pose) {
  if (!pose.matrix().allFinite()) return "pose is not finite";
  const Eigen::Matrix3f rtr = pose.linear().transpose() * pose.linear();
  if (!((rtr - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() < 1e-3f))
    return "pose rotation is not orthonormal (poses must be rigid transforms)";
  return {};
}

}  // namespace

// ---- SceneGeometry --------------------------------------------------------------------------------------
struct SceneGeometry::Impl {
  std::vector<Shape> shapes;       ///< as added (pose updated by setPose)
  std::vector<std::string> names;
  std::vector<Obj> objs;           ///< hot data, refreshed from `shapes` by build()
  std::vector<std::unique_ptr<MeshData>> meshes;
  std::unordered_map<const TriangleMesh*, MeshData*> meshByPtr;
  Tree top;                        ///< top-level BVH over world boxes
  std::vector<int32_t> topObjects; ///< leaf order → object index

  void refreshObject(int i);
  Aabb worldBox(int i) const;
  const MeshData* buildMesh(const Shape& s, const std::string& name);
  void finalize(const Ray& ray, const HitRec& rec, Hit& hit, bool needUv = true) const;

  /// `hint` ≥ 0: an object tested before the traversal (e.g. the one the neighbouring ray hit), so that a
  /// near hit prunes the traversal from the start. The result does not depend on it: hits are ordered by
  /// (t, object, primitive), a total order.
  bool nearest(const Ray& ray, float tmin, float tmax, HitRec& best, int hint = -1) const {
    best = HitRec();
    best.t = belowFloat(tmax);
    if (!(tmax > tmin)) return false;
    const V3 wo = toV3(ray.origin), wd = toV3(ray.dir);
    const Obj* ob = objs.data();
    const int32_t* ids = topObjects.data();
    if (hint >= 0 && hint < static_cast<int>(objs.size())) hitObjectNearest(ob[hint], hint, wo, wd, tmin, best);
    traverse(top, prepare(wo, wd), tmin, best.t, [&](int32_t first, int32_t count) {
      for (int k = first; k < first + count; ++k) hitObjectNearest(ob[ids[k]], ids[k], wo, wd, tmin, best);
      return false;
    });
    return best.object != INT_MAX;
  }
};

SceneGeometry::SceneGeometry() : impl_(std::make_unique<Impl>()) {}
SceneGeometry::~SceneGeometry() = default;
SceneGeometry::SceneGeometry(SceneGeometry&&) noexcept = default;
SceneGeometry& SceneGeometry::operator=(SceneGeometry&&) noexcept = default;

const MeshData* SceneGeometry::Impl::buildMesh(const Shape& s, const std::string& name) {
  if (!s.mesh) fail(name, s.type, "no mesh given");
  const auto found = meshByPtr.find(s.mesh.get());
  if (found != meshByPtr.end()) return found->second;  // already validated and built
  const TriangleMesh& m = *s.mesh;
  if (m.faces.empty()) fail(name, s.type, "mesh has no faces");
  if (!m.uvs.empty() && m.uvs.size() != m.vertices.size()) {
    std::ostringstream os;
    os << "mesh has " << m.uvs.size() << " uvs for " << m.vertices.size() << " vertices (need none or one each)";
    fail(name, s.type, os.str());
  }
  const int nv = static_cast<int>(m.vertices.size());
  auto md = std::make_unique<MeshData>();
  md->src = s.mesh;
  md->validFaces.reserve(m.faces.size());
  std::vector<Aabb> boxes;
  std::vector<V3> centres;
  std::vector<Tri> tris;
  boxes.reserve(m.faces.size());
  centres.reserve(m.faces.size());
  tris.reserve(m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = m.faces[f][k];
      if (v < 0 || v >= nv) {
        std::ostringstream os;
        os << "face " << f << " references vertex " << v << " but the mesh has " << nv << " vertices";
        fail(name, s.type, os.str());
      }
    }
    const Tri tri = makeTri(m, static_cast<int>(f));
    const V3 n = cross(tri.e1, tri.e2);
    if (!finite(tri.v0) || !finite(tri.e1) || !finite(tri.e2) || !(dot(n, n) > 0.f) || !std::isfinite(dot(n, n)))
      continue;  // degenerate (zero area) or non-finite: skipped
    md->validFaces.push_back(static_cast<int32_t>(f));
    Aabb b;
    b.grow(tri.v0);
    b.grow(tri.v0 + tri.e1);
    b.grow(tri.v0 + tri.e2);
    boxes.push_back(b);
    centres.push_back(0.5f * (b.lo + b.hi));
    tris.push_back(tri);
    md->bounds.grow(b);
  }
  if (tris.empty()) {
    std::ostringstream os;
    os << "all " << m.faces.size() << " faces are degenerate (zero area or non-finite vertices)";
    fail(name, s.type, os.str());
  }
  std::vector<int> order;
  std::vector<Node> bin;
  BvhBuilder(boxes, centres, kMaxLeaf, bin, order).build();
  // One packet per leaf; the leaf then references its packet.
  for (Node& leaf : bin) {
    if (leaf.count == 0) continue;
    TriPacket pk{};
    for (int k = 0; k < 4; ++k) pk.face[k] = -1;
    for (int k = 0; k < leaf.count; ++k) {
      const Tri& t = tris[order[leaf.first + k]];
      const V3* src[3] = {&t.v0, &t.e1, &t.e2};
      float(*dst[3])[4] = {pk.v0, pk.e1, pk.e2};
      for (int j = 0; j < 3; ++j) {
        dst[j][0][k] = src[j]->x;
        dst[j][1][k] = src[j]->y;
        dst[j][2][k] = src[j]->z;
      }
      pk.face[k] = t.face;
    }
    leaf.first = static_cast<int32_t>(md->packets.size());
    md->packets.push_back(pk);
  }
  md->tree = flatten(bin);
  const MeshData* out = md.get();
  meshByPtr.emplace(s.mesh.get(), md.get());
  meshes.push_back(std::move(md));
  return out;
}

void SceneGeometry::Impl::refreshObject(int i) {
  const Shape& s = shapes[i];
  Obj& ob = objs[i];
  const Eigen::Matrix3f rt = s.pose.linear().transpose();
  const Eigen::Vector3f it = -(rt * s.pose.translation());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) ob.m[4 * r + c] = rt(r, c);
    ob.m[4 * r + 3] = it(r);
  }
}

Aabb SceneGeometry::Impl::worldBox(int i) const {
  const Shape& s = shapes[i];
  Aabb local;
  switch (s.type) {
    case ShapeType::kPlane: local = {{-objs[i].a, -objs[i].b, 0.f}, {objs[i].a, objs[i].b, 0.f}}; break;
    case ShapeType::kBox: local = {{-objs[i].a, -objs[i].b, -objs[i].c}, {objs[i].a, objs[i].b, objs[i].c}}; break;
    case ShapeType::kSphere: local = {{-objs[i].a, -objs[i].a, -objs[i].a}, {objs[i].a, objs[i].a, objs[i].a}}; break;
    case ShapeType::kCylinder:
      local = {{-objs[i].a, -objs[i].a, -objs[i].c}, {objs[i].a, objs[i].a, objs[i].c}};
      break;
    case ShapeType::kMesh: local = objs[i].mesh->bounds; break;
  }
  Aabb w;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f p((k & 1) ? local.hi.x : local.lo.x, (k & 2) ? local.hi.y : local.lo.y,
                            (k & 4) ? local.hi.z : local.lo.z);
    w.grow(toV3(s.pose * p));
  }
  return w;
}

int SceneGeometry::add(const Shape& shape, const std::string& name) {
  Impl& im = *impl_;
  const std::string bad = poseProblem(shape.pose);
  if (!bad.empty()) fail(name, shape.type, bad);
  const Eigen::Vector3f& sz = shape.size;
  auto positive = [&](float v, const char* field) {
    if (!(v > 0.f) || !std::isfinite(v))
      fail(name, shape.type, std::string(field) + " must be positive and finite, got " + std::to_string(v));
  };
  Obj ob{};
  ob.type = shape.type;
  ob.mesh = nullptr;
  switch (shape.type) {
    case ShapeType::kPlane:
      positive(sz.x(), "size.x");
      positive(sz.y(), "size.y");
      ob.a = 0.5f * sz.x();
      ob.b = 0.5f * sz.y();
      break;
    case ShapeType::kBox:
      positive(sz.x(), "size.x");
      positive(sz.y(), "size.y");
      positive(sz.z(), "size.z");
      ob.a = 0.5f * sz.x();
      ob.b = 0.5f * sz.y();
      ob.c = 0.5f * sz.z();
      break;
    case ShapeType::kSphere:
      positive(sz.x(), "size.x (radius)");
      ob.a = sz.x();
      ob.b = sz.x() * sz.x();
      break;
    case ShapeType::kCylinder:
      positive(sz.x(), "size.x (radius)");
      positive(sz.z(), "size.z (height)");
      ob.a = sz.x();
      ob.b = sz.x() * sz.x();
      ob.c = 0.5f * sz.z();
      break;
    case ShapeType::kMesh: ob.mesh = im.buildMesh(shape, name); break;
    default: fail(name, shape.type, "unknown shape type");
  }
  im.shapes.push_back(shape);
  im.names.push_back(name);
  im.objs.push_back(ob);
  const int index = static_cast<int>(im.objs.size()) - 1;
  im.refreshObject(index);
  return index;
}

void SceneGeometry::setPose(int object, const Eigen::Isometry3f& pose) {
  if (object < 0 || object >= size()) throw std::out_of_range("SceneGeometry::setPose: no object " + std::to_string(object));
  Impl& im = *impl_;
  const std::string bad = poseProblem(pose);
  if (!bad.empty())
    throw GeometryError("SceneGeometry::setPose: " + std::string(typeName(im.shapes[object].type)) + " '" +
                        im.names[object] + "': " + bad);
  im.shapes[object].pose = pose;  // takes effect in build()
}

const Shape& SceneGeometry::shape(int object) const {
  if (object < 0 || object >= size()) throw std::out_of_range("SceneGeometry::shape: no object " + std::to_string(object));
  return impl_->shapes[object];
}

int SceneGeometry::size() const { return static_cast<int>(impl_->objs.size()); }

void SceneGeometry::build() {
  Impl& im = *impl_;
  const int n = size();
  std::vector<Aabb> boxes(n);
  std::vector<V3> centres(n);
  for (int i = 0; i < n; ++i) {
    im.refreshObject(i);
    boxes[i] = im.worldBox(i);
    centres[i] = 0.5f * (boxes[i].lo + boxes[i].hi);
  }
  std::vector<int> order;
  std::vector<Node> bin;
  BvhBuilder(boxes, centres, 1, bin, order).build();
  im.top = flatten(bin);
  im.topObjects.assign(order.begin(), order.end());
}

void SceneGeometry::Impl::finalize(const Ray& ray, const HitRec& rec, Hit& hit, bool needUv) const {
  const Obj& ob = objs[rec.object];
  const V3 o = toLocalPoint(ob, toV3(ray.origin)), d = toLocalDir(ob, toV3(ray.dir));
  const V3 p = o + rec.t * d;  // object-frame hit point
  V3 n{0.f, 0.f, 1.f};
  Eigen::Vector2f uv(0.f, 0.f);
  auto unit = [](float x) { return std::min(1.f, std::max(0.f, x)); };
  switch (ob.type) {
    case ShapeType::kPlane:
      if (needUv) uv = {unit(0.5f * p.x / ob.a + 0.5f), unit(0.5f * p.y / ob.b + 0.5f)};
      break;
    case ShapeType::kBox: {
      const int axis = rec.prim / 2;
      const float sign = (rec.prim % 2 == 0) ? 1.f : -1.f;
      n = {axis == 0 ? sign : 0.f, axis == 1 ? sign : 0.f, axis == 2 ? sign : 0.f};
      if (!needUv) break;
      const float h[3] = {ob.a, ob.b, ob.c};
      const int ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;  // in-face axes in x, y, z order
      uv = {unit(0.5f * comp(p, ua) / h[ua] + 0.5f), unit(0.5f * comp(p, va) / h[va] + 0.5f)};
      break;
    }
    case ShapeType::kSphere: {
      const float len = std::sqrt(dot(p, p));
      n = (1.f / len) * p;
      if (needUv)
        uv = {unit(std::atan2(n.y, n.x) / (2.f * kPi) + 0.5f),
            unit(std::asin(std::max(-1.f, std::min(1.f, n.z))) / kPi + 0.5f)};
      break;
    }
    case ShapeType::kCylinder:
      if (rec.prim == 0) {
        const float len = std::sqrt(p.x * p.x + p.y * p.y);
        n = {p.x / len, p.y / len, 0.f};
        if (needUv) uv = {unit(std::atan2(p.y, p.x) / (2.f * kPi) + 0.5f), unit(0.5f * p.z / ob.c + 0.5f)};
      } else {
        n = {0.f, 0.f, rec.prim == 1 ? 1.f : -1.f};
        if (needUv) uv = {unit(0.5f * p.x / ob.a + 0.5f), unit(0.5f * p.y / ob.a + 0.5f)};
      }
      break;
    case ShapeType::kMesh: {
      const TriangleMesh& m = *ob.mesh->src;
      const Tri tri = makeTri(m, rec.prim);
      const V3 c = cross(tri.e1, tri.e2);
      n = (1.f / std::sqrt(dot(c, c))) * c;
      if (!needUv) {
      } else if (!m.uvs.empty()) {
        const auto& ix = m.faces[rec.prim];
        uv = (1.f - rec.b1 - rec.b2) * m.uvs[ix[0]] + rec.b1 * m.uvs[ix[1]] + rec.b2 * m.uvs[ix[2]];
      } else {
        uv = {rec.b1, rec.b2};
      }
      break;
    }
  }
  if (dot(n, d) > 0.f) n = -1.f * n;  // face the ray origin
  const V3 nw = toWorldDir(ob, n);
  hit.t = rec.t;
  hit.object = rec.object;
  hit.primitive = rec.prim;
  hit.point = ray.origin + rec.t * ray.dir;
  hit.normal = Eigen::Vector3f(nw.x, nw.y, nw.z).normalized();
  hit.uv = uv;
}

bool SceneGeometry::intersect(const Ray& ray, Hit& hit, float tmin, float tmax) const {
  HitRec rec;
  if (!impl_->nearest(ray, tmin, tmax, rec)) return false;
  impl_->finalize(ray, rec, hit);
  return true;
}

bool SceneGeometry::intersect(const Ray& ray, Hit& hit, float tmin, float tmax, int hint) const {
  HitRec rec;
  if (!impl_->nearest(ray, tmin, tmax, rec, hint)) return false;
  impl_->finalize(ray, rec, hit);
  return true;
}

bool SceneGeometry::occluded(const Ray& ray, float tmin, float tmax) const {
  const Impl& im = *impl_;
  if (!(tmax > tmin)) return false;
  const float tlim = belowFloat(tmax);  // the primitive tests accept t ≤ limit: this makes it t < tmax
  const V3 wo = toV3(ray.origin), wd = toV3(ray.dir);
  const Obj* ob = im.objs.data();
  const int32_t* ids = im.topObjects.data();
  return traverse(im.top, prepare(wo, wd), tmin, tlim, [&](int32_t first, int32_t count) {
    for (int k = first; k < first + count; ++k)
      if (hitObjectAny(ob[ids[k]], wo, wd, tmin, tlim)) return true;
    return false;
  });
}

bool SceneGeometry::intersectBruteForce(const Ray& ray, Hit& hit, float tmin, float tmax) const {
  const Impl& im = *impl_;
  HitRec best;
  best.t = belowFloat(tmax);
  if (!(tmax > tmin)) return false;
  const V3 wo = toV3(ray.origin), wd = toV3(ray.dir);
  for (int i = 0; i < size(); ++i) {
    const Obj& ob = im.objs[i];
    if (ob.type != ShapeType::kMesh) {
      hitObjectNearest(ob, i, wo, wd, tmin, best);
      continue;
    }
    // Every (non-degenerate) face, rebuilt from the source mesh: no BVH, no leaf-order triangle array.
    const TRay r = prepare(toLocalPoint(ob, wo), toLocalDir(ob, wd));
    const TriangleMesh& m = *ob.mesh->src;
    for (const int f : ob.mesh->validFaces) {
      float t, b1, b2;
      if (hitTri(makeTri(m, f), r, tmin, best.t, t, b1, b2) && better(t, i, f, best)) {
        best.t = t;
        best.b1 = b1;
        best.b2 = b2;
        best.object = i;
        best.prim = f;
      }
    }
  }
  if (best.object == INT_MAX) return false;
  im.finalize(ray, best, hit);
  return true;
}

// ---- coherent primary rays (coherent.h) -------------------------------------------------------------------
void CoherentCaster::boundingSpheres(const SceneGeometry& g, std::vector<ObjectSphere>& out) {
  const SceneGeometry::Impl& im = *g.impl_;
  const int n = g.size();
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    const Shape& s = im.shapes[i];
    const Obj& ob = im.objs[i];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double r = 0;
    switch (ob.type) {
      case ShapeType::kPlane: r = std::hypot(double(ob.a), double(ob.b)); break;
      case ShapeType::kBox: r = std::sqrt(double(ob.a) * ob.a + double(ob.b) * ob.b + double(ob.c) * ob.c); break;
      case ShapeType::kSphere: r = ob.a; break;
      case ShapeType::kCylinder: r = std::hypot(double(ob.a), double(ob.c)); break;
      case ShapeType::kMesh: {
        const Aabb& b = ob.mesh->bounds;
        c = 0.5 * Eigen::Vector3d(double(b.lo.x) + b.hi.x, double(b.lo.y) + b.hi.y, double(b.lo.z) + b.hi.z);
        r = 0.5 * Eigen::Vector3d(double(b.hi.x) - b.lo.x, double(b.hi.y) - b.lo.y, double(b.hi.z) - b.lo.z).norm();
        break;
      }
    }
    const Eigen::Vector3d w = s.pose.cast<double>() * c;
    // Pad for the float arithmetic of the exact tests (relative to the size and the distance from the origin).
    const double pad = 1e-4 * r + 1e-5 * w.norm() + 1e-5;
    ObjectSphere& o = out[i];
    o.cx = w.x();
    o.cy = w.y();
    o.cz = w.z();
    o.r = r + pad;
    const Eigen::Matrix3d rt = s.pose.linear().cast<double>().transpose();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) o.rt[3 * a + b] = rt(a, b);
    o.px = s.pose.translation().x();
    o.py = s.pose.translation().y();
    o.pz = s.pose.translation().z();
    Aabb box;
    switch (ob.type) {
      case ShapeType::kPlane: box = {{-ob.a, -ob.b, 0.f}, {ob.a, ob.b, 0.f}}; break;
      case ShapeType::kBox: box = {{-ob.a, -ob.b, -ob.c}, {ob.a, ob.b, ob.c}}; break;
      case ShapeType::kSphere: box = {{-ob.a, -ob.a, -ob.a}, {ob.a, ob.a, ob.a}}; break;
      case ShapeType::kCylinder: box = {{-ob.a, -ob.a, -ob.c}, {ob.a, ob.a, ob.c}}; break;
      case ShapeType::kMesh: box = ob.mesh->bounds; break;
    }
    const double bpad = 1e-4 * r + 1e-5 * (w.norm() + r) + 1e-5;
    o.lo[0] = box.lo.x - bpad;
    o.lo[1] = box.lo.y - bpad;
    o.lo[2] = box.lo.z - bpad;
    o.hi[0] = box.hi.x + bpad;
    o.hi[1] = box.hi.y + bpad;
    o.hi[2] = box.hi.z + bpad;
  }
}

bool CoherentCaster::intersect(const SceneGeometry& g, const Ray& ray, Hit& hit, float tmin, float tmax, int hint,
                               const int* cand, const float* tlow, int n, const std::uint8_t* needUv) {
  const SceneGeometry::Impl& im = *g.impl_;
  HitRec best;
  best.t = belowFloat(tmax);
  if (!(tmax > tmin)) return false;
  const V3 wo = toV3(ray.origin), wd = toV3(ray.dir);
  const Obj* ob = im.objs.data();
  if (hint >= 0 && hint < static_cast<int>(im.objs.size())) hitObjectNearest(ob[hint], hint, wo, wd, tmin, best);
  for (int k = 0; k < n; ++k) {
    if (tlow[k] > best.t) break;
    const int i = cand[k];
    if (i != hint) hitObjectNearest(ob[i], i, wo, wd, tmin, best);
  }
  if (best.object == INT_MAX) return false;
  im.finalize(ray, best, hit, needUv[best.object] != 0);
  return true;
}

}  // namespace sim
}  // namespace tricam
