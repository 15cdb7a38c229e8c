// tricam — private: what the vector colour samplers of the fusion (isa/sampler_*.cpp) take from
// Fuser::colourRange.
#pragma once

#include <tricam/core/mapping.h>

#include <cstdint>

namespace tricam {
namespace isa {

/// Per-camera constants of the vector samplers, indexed by camera number c (its points have source c + 1);
/// the kernel picks each point's entries with lane permutes, so all cameras share one pass.
struct alignas(64) SamplerTables {
  std::int32_t xmax[16] = {}, ymax[16] = {};  // width − 2, height − 2
  std::int32_t step[16] = {}, chans[16] = {};
  std::int64_t base[8] = {};   // address of the image's first byte
  std::int64_t down[8] = {};   // from a point's row-y0 run to its row-(y0 + 1) run: step − early
  std::uint8_t sampled[16] = {};  // by source: 1 = the kernel colours these points (index 0: uncoloured)
  std::int64_t dummy = 0;         // address of 8 readable bytes, fetched for the lanes that sample nothing
};


/// True when the vector samplers may sample this image: 3 or 4 channels, at least 2 × 2 pixels, and byte offsets
/// (up to the last row's start plus a row) that fit in int32.
inline bool vectorSampling(const ImageView& img) {
  if (!img.data || (img.channels != 3 && img.channels != 4) || img.width < 2 || img.height < 2) return false;
  return static_cast<double>(img.step) * img.height + 8.0 < 2147483647.0;
}


}  // namespace isa
}  // namespace tricam
