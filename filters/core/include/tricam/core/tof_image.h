// tricam — one SR4000 frame as the device (or the virtual rig) delivers it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <tricam/core/aligned.h>
#include <tricam/core/mapping.h>

namespace tricam {

/** \brief One SR4000 frame (planar buffers, width × height, row-major).
 * - `x, y, z`: the point in the ToF optical frame (x right, y down, z forward; metres); NaN where invalid.
 *   (The SR4000's own axes are x left, y up: a hardware device converts once, x = −x_SR, y = −y_SR.)
 * - `distance`: radial distance, raw = round(d / range_m · 0xFFFF) with the two reserved LSBs clear;
 *   0 = invalid, ≥ 0xFFF8 = saturated.
 * - `amplitude`: value << 2, bit 15 = saturated. `confidence`: 0xFFFF = best.
 * The buffers are 64-byte aligned (tricam::AlignedVector), as the fusion kernels read them 64 bytes at a time. */
struct TofImage {
  int width = 0, height = 0;
  double range_m = 5.0;
  AlignedVector<float> x, y, z;
  AlignedVector<std::uint16_t> distance, amplitude, confidence;
  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  void resize(int w, int h);
  /// The planar points as the fusion kernels take them (no copy).
  XyzView xyzView() const { return planarXyz(x.data(), y.data(), z.data(), width, height); }
  /// Decoded radial distance of pixel i in metres (0 when invalid or saturated).
  float distanceMetres(std::size_t i) const;
};

}  // namespace tricam
