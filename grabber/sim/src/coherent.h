// tricam — virtual rig, private: coherent primary rays. A camera's rays through a small tile of pixels lie in
// a narrow cone; the objects whose bounding spheres meet that cone (a conservative list, computed once per
// tile and frame) are the only ones any of the tile's rays can hit, so those rays test the list (nearest
// bound first, stopping once the bound passes the best hit) instead of traversing the top-level BVH. The
// result is the same as SceneGeometry::intersect() (hits are totally ordered by (t, object, primitive)).
#pragma once
#include <cstdint>
#include <vector>

#include <tricam/sim/raycast.h>

namespace tricam {
namespace sim {

/// A conservative world bounding sphere of one object.
struct ObjectSphere {
  double cx, cy, cz, r;
  double rt[9];         ///< world → object rotation (row-major R^T)
  double px, py, pz;    ///< object origin in the world
  double lo[3], hi[3];  ///< object-frame bounding box, padded
};

struct CoherentCaster {
  /// Bounding spheres of every object (index = object), padded for rounding.
  static void boundingSpheres(const SceneGeometry& g, std::vector<ObjectSphere>& out);
  /// Nearest hit over `hint` (tested first, may be −1) and the candidates `cand[0 … n)` sorted by `tlow`
  /// (a lower bound on the distance of any hit on that object). Same result as intersect(ray, hit, tmin,
  /// tmax) when every object the ray can hit is a candidate. `hit.uv` is only computed for objects with
  /// needUv[object] != 0 (else zero).
  static bool intersect(const SceneGeometry& g, const Ray& ray, Hit& hit, float tmin, float tmax, int hint,
                        const int* cand, const float* tlow, int n, const std::uint8_t* needUv);
};

}  // namespace sim
}  // namespace tricam
