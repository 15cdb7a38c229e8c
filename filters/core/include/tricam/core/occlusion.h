// tricam — occlusion detection kernels on plain buffers (no I/O, no PCL, no allocation).
//
// One kernel serves every camera. The caller turns the camera's projected coordinates into a "key" that must
// increase along the scan for points the camera sees in order (paper: the order constraint), and hands the
// kernel one scan line at a time; where the key moves backwards, the camera's view of those points is
// blocked by the nearer surface that moved the key forward.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace tricam {

/// Per-point, per-camera state. Values are stable: they are stored in files.
enum PointStatus : std::uint8_t {
  kNoDepth = 0,   ///< no valid 3-D point (NaN, zero or negative depth)
  kOutside = 1,   ///< behind the camera or projects outside its image
  kVisible = 2,   ///< projects into the image and is not occluded
  kOccluded = 3,  ///< projects into the image but a nearer surface hides it
};

enum class OcclusionMethod {
  kNone,      ///< no detection: every in-image point counts as visible
  kPaper,     ///< the paper's steps 1–5, exactly (strict comparisons, NaN as IEEE compares it)
  kImproved,  ///< surface segments along the scan; a point is hidden when a nearer segment covers its key
  kZBuffer,   ///< splat each point's footprint into a min-depth buffer at colour resolution
  kMesh,      ///< rasterise the ToF grid as triangles into an inverse-depth buffer at colour resolution
  kVisibility,  ///< exact 1-D visibility along each scan line at ToF resolution (the default)
};

/// "none", "paper", "improved", "zbuffer", "mesh", "visibility" ("default" = visibility). Throws
/// std::invalid_argument naming the accepted values.
OcclusionMethod parseOcclusionMethod(const std::string& name);
const char* toString(OcclusionMethod m);

struct OcclusionParams {
  OcclusionMethod method = OcclusionMethod::kVisibility;
  /// Run-proportional widening: a run of k points is marked over ⌊k(1+α)+0.5⌋ points (paper: α ∈ [0, 1]).
  float alpha = 0.0f;
  /// Improved: extra points marked after each occluded run ends (the far edge). Middlebury's exact ground
  /// truth prefers 0; noisy ToF edges may want 1.
  int dilation = 0;
  /// Improved: a pixel covers half a pixel either side of its centre, so a key within `margin` ToF-pixel
  /// footprints of a nearer surface's interval is hidden by it (converted with the kernel's `footprint`).
  float margin = 0.35f;
  /// Improved: the hiding surface must be nearer by more than this parallax (colour pixels); a surface less
  /// than a pixel nearer gives the same colour sample, and a left/right consistency check within one pixel
  /// calls such points visible.
  float min_parallax = 1.0f;
  /// Improved: pixel ownership — a point is hidden when the colour pixel nearest its projection lies within a
  /// nearer surface's pixel span (keys rounded to whole pixels; `margin` is then not used).
  bool quantize = false;
  /// Improved: consecutive visible points whose key advances by at most this many footprints are one
  /// surface and hide what falls between them; a larger jump is a depth edge with a gap behind it.
  float connect = 2.0f;
  /// Improved: backward key steps smaller than this (colour pixels) are noise, not a new surface piece.
  float tolerance = 0.05f;
  /// Improved: a point nearer than both scan neighbours by more than this fraction of their depth is an
  /// isolated outlier and is not used as an occluder. 0 = off.
  float outlier_guard = 0.1f;
  /// Z-buffer and mesh: a point is occluded when the buffer at its colour pixel holds a surface nearer by more
  /// than this parallax (colour pixels; needs the rig's parallax scale, see detectOcclusionZBuffer) ...
  float zbuffer_tolerance_px = 1.0f;
  /// ... and deeper than the buffer by more than this fraction of the buffer's depth (0 = no relative test) ...
  float zbuffer_tolerance = 0.0f;
  /// ... and by more than this absolute depth (metres; 0 = no absolute test).
  float zbuffer_tolerance_abs = 0.0f;
  /// Z-buffer: footprint scale (1 = one ToF pixel's projected size).
  float zbuffer_footprint = 1.0f;
  /// Mesh: no triangle joins two ToF neighbours whose parallax differs by more than this (colour pixels):
  /// such a pair straddles a depth discontinuity.
  float mesh_discontinuity_px = 1.0f;
  /// Visibility: a point is occluded when a nearer surface covers its colour pixel's centre and lies more
  /// than this parallax (colour pixels) in front of it.
  float visibility_tolerance_px = 1.0f;
  /// Visibility: two neighbouring points of a scan line are one surface unless their parallax differs by more
  /// than this many ToF-pixel footprints (a depth discontinuity) ...
  float visibility_discontinuity = 1.0f;
  /// ... or, when > 0, the step continues the slope of a neighbouring step within this many footprints (a
  /// steep surface, sampled sparsely by the ToF camera, stays one surface). 0 = no slope continuation.
  float visibility_slope = 0.5f;
  /// Visibility: the first and last point of each surface cover this many footprints beyond their centre
  /// (0.5 = the ToF pixel's own extent; 0.25, chosen once on the 13 Middlebury scenes, lies between the mesh (0) and that).
  float visibility_extent = 0.25f;
  /// Visibility: a single point nearer than both scan neighbours by more than the discontinuity is an
  /// isolated outlier and is left out (it hides nothing; its neighbours are joined across it).
  bool visibility_guard = true;
};

/// Throws std::invalid_argument if a parameter is out of range (α ∉ [0, 1] for paper mode, negative values).
void validate(const OcclusionParams& p);

/** \brief How a camera's scan lines run over the organized ToF grid; derived from the rig geometry
 * (see scanPlanFor in <tricam/core/mapping.h>), never from a camera's name. */
struct ScanPlan {
  bool along_rows = true;  ///< true: lines are rows and the key is the projected u; false: columns and v
  bool reverse = false;    ///< true: scan from the last column (row) to the first, key = −u (−v)
};

/** \brief The order-constraint kernel over one scan line.
 *
 * Line element i lives at index `start + i * stride` of every array. `key` must be finite for points that
 * have a projection (NaN otherwise). `depth` is the point's depth (used by the outlier guard; may be null
 * for paper mode). Only points whose status is kVisible are turned into kOccluded; other states are left
 * as they are. `sign` (+1 or −1) multiplies the key. `footprint` is one ToF pixel's extent in key units
 * (colour focal length / ToF focal length along the scan), used by the improved mode's margin.
 */
void detectOcclusionLine(const float* key, float sign, const float* depth, std::uint8_t* status,
                         std::ptrdiff_t start, std::ptrdiff_t stride, int n, const OcclusionParams& p,
                         float footprint = 1.0f);

/** \brief Runs detectOcclusionLine over every scan line of a width × height organized grid.
 * `u` and `v` are the projected colour-camera coordinates (NaN where there is no projection). */
void detectOcclusionScan(const float* u, const float* v, const float* depth, std::uint8_t* status, int width,
                         int height, const ScanPlan& plan, const OcclusionParams& p, float footprint = 1.0f);

/** \brief Z-buffer comparison detector. Each point covers the colour pixels whose centres lie inside its
 * footprint, u − fx < x ≤ u + fx (likewise y), `footprint_x/y` being half extents in colour pixels (NaN or
 * ≤ 0 ⇒ the pixel its projection falls in); the buffer keeps the nearest depth. A point is then tested at its
 * own pixel (⌊u + ½⌋, ⌊v + ½⌋). `parallax_scale` = colour focal length × baseline along the scan, so that
 * parallax_scale / depth is a point's parallax in colour pixels; ≤ 0 ⇒ no parallax test (depth tolerances
 * only). `zbuf` is caller-provided scratch of image_width × image_height floats. */
void detectOcclusionZBuffer(const float* u, const float* v, const float* depth, const float* footprint_x,
                            const float* footprint_y, std::uint8_t* status, std::size_t n, int image_width,
                            int image_height, const OcclusionParams& p, float* zbuf, float parallax_scale = 0.0f);

/** \brief Mesh z-buffer detector over a width × height organized grid: every 2 × 2 block of valid points is
 * drawn into the colour image as two triangles with interpolated inverse depth (a triangle whose corners'
 * parallax differs by more than p.mesh_discontinuity_px along an edge is left out), keeping the nearest
 * surface per pixel; then each point is tested at its own pixel as in detectOcclusionZBuffer. `buf` is
 * caller-provided scratch of image_width × image_height floats. `parallax_scale` as for the z-buffer (≤ 0 ⇒
 * parallax in units of inverse depth). */
void detectOcclusionMesh(const float* u, const float* v, const float* depth, std::uint8_t* status, int width,
                         int height, int image_width, int image_height, const OcclusionParams& p, float* buf,
                         float parallax_scale);

/** \brief Exact 1-D visibility along one scan line (method kVisibility), arguments as detectOcclusionLine. */
void detectVisibilityLine(const float* key, float sign, std::uint8_t* status, std::ptrdiff_t start,
                          std::ptrdiff_t stride, int n, const OcclusionParams& p, float footprint);

namespace detail {
/** \brief The improved scan (detectOcclusionLine with method kImproved) in its plain formulation, one point at a
 * time: the reference that every optimized copy matches state for state. Same arguments as detectOcclusionLine. */
void improvedOcclusionLineReference(const float* key, float sign, const float* depth, std::uint8_t* status,
                                    std::ptrdiff_t start, std::ptrdiff_t stride, int n, const OcclusionParams& p,
                                    float footprint);
}  // namespace detail

}  // namespace tricam
