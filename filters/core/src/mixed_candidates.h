// tricam — private: the mixed-pixel detector's candidate pass (MixedPixelDetector::detect), shared by the
// baseline copy in mixed_pixels.cpp and the instruction-set copies in isa/.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

/// Defines `NAME` with function attributes ATTR: for every point of a w × h frame, cand = 1 when its depth is
/// valid and further than abs_tol + rel_tol · z from both neighbours along its row or its column (NaN
/// neighbours compare false), else 0. Branch-free, so that it vectorizes.
#define TRICAM_MIXED_CANDIDATES(NAME, ATTR)                                                                  \
  ATTR void NAME(const float* z, int w, int h, float abs_tol, float rel_tol, std::uint8_t* cand) {           \
    for (int r = 0; r < h; ++r) {                                                                             \
      const float* const zr = z + static_cast<std::ptrdiff_t>(r) * w;                                        \
      std::uint8_t* const cr = cand + static_cast<std::ptrdiff_t>(r) * w;                                    \
      const bool vert = r > 0 && r + 1 < h;                                                                   \
      const float* const up = vert ? zr - w : zr;                                                             \
      const float* const down = vert ? zr + w : zr;                                                           \
      cr[0] = cr[w - 1] = 0;                                                                                  \
      for (int c = 1; c + 1 < w; ++c) {                                                                       \
        const float zi = zr[c], t = abs_tol + rel_tol * zi;                                                   \
        const bool horizontal = (std::fabs(zr[c - 1] - zi) > t) & (std::fabs(zr[c + 1] - zi) > t);           \
        const bool vertical = (std::fabs(up[c] - zi) > t) & (std::fabs(down[c] - zi) > t);                   \
        cr[c] = static_cast<std::uint8_t>((zi > 0.0f) & (horizontal | vertical));                            \
      }                                                                                                       \
      if (vert) { /* the first and last column: only the column test */                                      \
        for (int c = 0; c < w; c += (w > 1 ? w - 1 : 1)) {                                                    \
          const float zi = zr[c], t = abs_tol + rel_tol * zi;                                                 \
          cr[c] = static_cast<std::uint8_t>((zi > 0.0f) & (std::fabs(up[c] - zi) > t) &                      \
                                            (std::fabs(down[c] - zi) > t));                                   \
        }                                                                                                     \
      }                                                                                                       \
    }                                                                                                         \
  }
