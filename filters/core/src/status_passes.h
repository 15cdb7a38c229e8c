// tricam — private: passes 1 and 2 of the fusion's colouring (Fuser::colourRange), shared by the baseline copy
// in fusion.cpp and the instruction-set copies in isa/ (byte loops that vectorize; the copies differ only in
// vector width, and the results are integers).
#pragma once

#include <tricam/core/occlusion.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace tricam {
namespace isa {

/// What the status passes of Fuser::colourRange need for one frame.
struct StatusPassPlan {
  const std::uint8_t* status[8] = {};  ///< per camera, from the band's first point; null: no image this frame
  int ncams = 0;
  int select[8] = {};  ///< cameras that may colour, in the order their selects apply (the last one wins)
  int nselect = 0;
};

inline constexpr std::size_t kStatusBlock = 2048;  ///< points per block: a block's masks stay in L1 for the selects

}  // namespace isa

namespace {
/** \brief Passes 1 and 2 of Fuser::colourRange over points [0, n): the visible and occluded bit masks and,
 * when `src` is not null, each point's source: 0, then for each camera of plan.select in turn, c + 1 where
 * its visible bit is set. Block by block, so that the selects read masks still in L1. Byte loops that
 * vectorize; the instruction-set copies differ only in vector width (the results are integers). */
__attribute__((always_inline)) inline void statusPassesBody(const isa::StatusPassPlan& plan, std::uint8_t* vis,
                                                            std::uint8_t* occ, std::uint8_t* src, std::size_t n) {
  for (std::size_t i0 = 0; i0 < n; i0 += isa::kStatusBlock) {
    const std::size_t m = std::min(isa::kStatusBlock, n - i0);
    std::uint8_t* __restrict vo = vis + i0;
    std::uint8_t* __restrict oo = occ + i0;
    bool first = true;
    for (int c = 0; c < plan.ncams; ++c) {
      if (!plan.status[c]) continue;
      const std::uint8_t* __restrict st = plan.status[c] + i0;
      const auto bit = static_cast<std::uint8_t>(1u << c);
      if (first) {
        for (std::size_t i = 0; i < m; ++i) {
          vo[i] = st[i] == kVisible ? bit : std::uint8_t{0};
          oo[i] = st[i] == kOccluded ? bit : std::uint8_t{0};
        }
      } else {
        for (std::size_t i = 0; i < m; ++i) {
          vo[i] |= st[i] == kVisible ? bit : std::uint8_t{0};
          oo[i] |= st[i] == kOccluded ? bit : std::uint8_t{0};
        }
      }
      first = false;
    }
    if (first) {
      std::memset(vo, 0, m);
      std::memset(oo, 0, m);
    }
    if (!src) continue;
    std::uint8_t* __restrict so = src + i0;
    std::memset(so, 0, m);
    for (int k = 0; k < plan.nselect; ++k) {
      const auto bit = static_cast<std::uint8_t>(1u << plan.select[k]);
      const auto t = static_cast<std::uint8_t>(plan.select[k] + 1);
      for (std::size_t i = 0; i < m; ++i) so[i] = (vo[i] & bit) ? t : so[i];
    }
  }
}

}  // namespace
}  // namespace tricam
