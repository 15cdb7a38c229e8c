// tricam — the comparison the z-buffer detectors share: is a point clearly behind the buffer's surface?
#pragma once

#include <tricam/core/occlusion.h>

namespace tricam {
namespace detail {

/** \brief True when a point at depth `z` is hidden by the buffer's surface at depth `zbuf`: nearer by more
 * than p.zbuffer_tolerance_px of parallax (parallax_scale / depth is parallax in colour pixels; skipped when
 * parallax_scale ≤ 0), and by more than the relative and absolute depth tolerances that are set. */
inline bool hiddenBehind(float z, float zbuf, const OcclusionParams& p, float parallax_scale) {
  if (!(z > zbuf) || !(zbuf > 0.0f)) return false;  // nothing nearer there (an empty buffer holds +inf)
  if (parallax_scale > 0.0f && !(parallax_scale / zbuf - parallax_scale / z > p.zbuffer_tolerance_px)) return false;
  if (p.zbuffer_tolerance > 0.0f && !(z > zbuf * (1.0f + p.zbuffer_tolerance))) return false;
  if (p.zbuffer_tolerance_abs > 0.0f && !(z - zbuf > p.zbuffer_tolerance_abs)) return false;
  return true;
}

}  // namespace detail
}  // namespace tricam
