#include <tricam/cloud/cloud.h>

#include <cfloat>
#include <cstddef>
#include <cmath>
#include <limits>

#include <tricam/core/interleave.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tricam {

namespace {

inline bool finite(float a) { return std::fabs(a) <= FLT_MAX; }  // false for ±inf and NaN, like std::isfinite

/// Sizes `out` and writes every point's xyz (NaN where the depth is invalid), then `extra(i, point)` for the
/// other fields, in one pass over the cloud. Fields other than x, y, z and those `extra` sets are not touched.
template <typename PointT, typename Extra>
void fill(const XyzView& xyz, pcl::PointCloud<PointT>& out, Extra extra) {
  const std::size_t n = xyz.size();
  if (out.size() != n) out.resize(n);
  out.width = static_cast<std::uint32_t>(xyz.width);
  out.height = static_cast<std::uint32_t>(xyz.height);
  out.is_dense = false;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const float* const xs = xyz.x;
  const float* const ys = xyz.y;
  const float* const zs = xyz.z;
  const std::ptrdiff_t s = xyz.stride;
  PointT* const pts = out.points.data();
  std::size_t i = 0;
#if defined(__SSE2__)
  if (s == 1) {  // planar input: four points at a time (x, y, z are the first three floats of every PCL point)
    const __m128 vnan = _mm_set1_ps(nan), zero = _mm_setzero_ps(), fmax = _mm_set1_ps(FLT_MAX);
    const __m128 absmask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    for (; i + 4 <= n; i += 4) {
      const __m128 x = _mm_loadu_ps(xs + i), y = _mm_loadu_ps(ys + i), z = _mm_loadu_ps(zs + i);
      __m128 ok = _mm_and_ps(_mm_cmpgt_ps(z, zero), _mm_cmple_ps(_mm_and_ps(z, absmask), fmax));
      ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmple_ps(_mm_and_ps(x, absmask), fmax),
                                     _mm_cmple_ps(_mm_and_ps(y, absmask), fmax)));
      const __m128 X = _mm_or_ps(_mm_and_ps(ok, x), _mm_andnot_ps(ok, vnan));
      const __m128 Y = _mm_or_ps(_mm_and_ps(ok, y), _mm_andnot_ps(ok, vnan));
      const __m128 Z = _mm_or_ps(_mm_and_ps(ok, z), _mm_andnot_ps(ok, vnan));
      const __m128 xy01 = _mm_unpacklo_ps(X, Y), xy23 = _mm_unpackhi_ps(X, Y);
      PointT* const p = pts + i;
      _mm_storel_pi(reinterpret_cast<__m64*>(&p[0].x), xy01);
      _mm_storeh_pi(reinterpret_cast<__m64*>(&p[1].x), xy01);
      _mm_storel_pi(reinterpret_cast<__m64*>(&p[2].x), xy23);
      _mm_storeh_pi(reinterpret_cast<__m64*>(&p[3].x), xy23);
      _mm_store_ss(&p[0].z, Z);
      _mm_store_ss(&p[1].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(1, 1, 1, 1)));
      _mm_store_ss(&p[2].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(2, 2, 2, 2)));
      _mm_store_ss(&p[3].z, _mm_shuffle_ps(Z, Z, _MM_SHUFFLE(3, 3, 3, 3)));
      for (int j = 0; j < 4; ++j) extra(i + j, p[j]);
    }
  }
#endif
  for (; i < n; ++i) {
    const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(i) * s;
    const float x = xs[k], y = ys[k], z = zs[k];
    const bool ok = (z > 0.0f) & finite(z) & finite(x) & finite(y);  // branch-free select
    PointT& p = pts[i];
    p.x = ok ? x : nan;
    p.y = ok ? y : nan;
    p.z = ok ? z : nan;
    extra(i, p);
  }
}


/// Under MixedPolicy::kDrop, the mixed points' xyz become NaN (the cloud stays organized).
template <typename PointT>
void dropMixed(const FusedFrame& fused, pcl::PointCloud<PointT>& out) {
  if (fused.mixed_policy != MixedPolicy::kDrop || fused.mixed.size() != out.size()) return;
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < out.size(); ++i)
    if (fused.mixed[i]) out.points[i].x = out.points[i].y = out.points[i].z = nan;
}

}  // namespace

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, pcl::PointCloud<pcl::PointXYZRGBA>& out) {
  const std::uint32_t* const rgba = fused.rgba.data();
  const std::size_t n = xyz.size();
  static_assert(sizeof(pcl::PointXYZRGBA) == 32 && offsetof(pcl::PointXYZRGBA, rgba) == 16,
                "PointXYZRGBA: x, y, z, 1, then rgba and padding");
  if (xyz.stride == 1 && fused.rgba.size() >= n) {  // planar input: whole points from the core's kernel
    if (out.size() != n) out.resize(n);
    out.width = static_cast<std::uint32_t>(xyz.width);
    out.height = static_cast<std::uint32_t>(xyz.height);
    out.is_dense = false;
    interleaveXyzRgba(xyz.x, xyz.y, xyz.z, rgba, n, reinterpret_cast<float*>(out.points.data()));
  } else {
    fill(xyz, out, [rgba](std::size_t i, pcl::PointXYZRGBA& p) { p.rgba = rgba[i]; });
  }
  dropMixed(fused, out);
}

void toPointCloud(const XyzView& xyz, const FusedFrame& fused, const float* amplitude, const float* confidence,
                  pcl::PointCloud<PointFused>& out) {
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  const std::uint32_t* const rgba = fused.rgba.data();
  const std::uint8_t* const vis = fused.visible.data();
  const std::uint8_t* const occ = fused.occluded.data();
  const std::uint8_t* const src = fused.source.data();
  const std::uint8_t* const mixed = fused.mixed.size() == xyz.size() ? fused.mixed.data() : nullptr;
  fill(xyz, out, [&](std::size_t i, PointFused& p) {
    p.rgba = rgba[i];
    p.visible = vis[i];
    p.occluded = occ[i];
    p.source = src[i];
    p.amplitude = amplitude ? amplitude[i] : nan;
    p.confidence = confidence ? confidence[i] : nan;
    p.mixed = mixed && mixed[i] ? 1.0f : 0.0f;
  });
  dropMixed(fused, out);
}

void toPointCloud(const XyzView& xyz, pcl::PointCloud<pcl::PointXYZ>& out) {
  fill(xyz, out, [](std::size_t, pcl::PointXYZ&) {});
}

}  // namespace tricam
