// tricam-view — per-point colour classification: validity categories, source colours, colormaps.
// Pure functions on plain values: no PCL, no VTK, no OpenCV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tricam::view {

/// An 8-bit sRGB colour (packed: arrays of Rgb are fed to VTK as 3-component unsigned char data).
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb& a, const Rgb& b) { return !(a == b); }
};
static_assert(sizeof(Rgb) == 3, "Rgb must be packed");

/// The "no colour" grey: points without a colour in rgb mode, NaN values in scalar modes, source 0.
constexpr Rgb kNoColour{128, 128, 128};

/** \brief Validity category of a tricam::PointFused point (fields visible, occluded, source).
 *
 * Camera c of the rig is bit c of `visible`/`occluded`; camera 0 is the first in priority order (left in our
 * rigs), camera 1 the second (right). The *first camera* of a point is the lowest-index camera whose image it
 * projects into (visible or occluded bit set). Precedence, first match wins:
 *  0. kMixed          — the mixed-pixel detector marked the point (field `mixed` = 1): a flying pixel.
 *  1. kCompensated    — coloured (source > 0) by a camera other than its first camera, and the first camera's
 *                       occluded bit is set: the occlusion was found and the colour taken from another camera.
 *  2. kOccludedFirst  — occluded in camera 0 (left) and not compensated (typically: no colour).
 *  3. kOccludedOther  — occluded in any camera ≥ 1 (right), not in camera 0.
 *  4. kNoColour       — source 0 and not occluded anywhere (outside every image, or not coloured).
 *  5. kSeenByAll      — coloured and the visible bit of every one of the rig's cameras is set.
 *  6. kSeenBySome     — coloured, occluded nowhere, but outside the image of at least one camera.
 * Points with non-finite x/y/z are not drawn at all. The masks are read as integers (floor of the float).
 * Clouds fused with a non-default priority order are classified in rig order (the cloud does not store it).
 */
enum class Category : std::uint8_t {
  kSeenByAll,
  kSeenBySome,
  kOccludedFirst,
  kOccludedOther,
  kCompensated,
  kNoColour,
  kMixed,
};
constexpr int kCategoryCount = 7;

/// Classifies one point; `num_cameras` (1..8) defines "every camera".
Category classify(unsigned visible, unsigned occluded, unsigned source, int num_cameras);
/// Float-field version (NaN or negative masks count as 0); `mixed` > 0 classifies the point as kMixed.
Category classify(float visible, float occluded, float source, int num_cameras, float mixed = 0.0f);

/// The fixed colour of each category (distinct from each other, from kNoColour only for kNoColour itself).
Rgb categoryColour(Category c);
/// Legend label; `camera_names` (may be empty) names camera 0 and 1 ("left"/"right" when not given).
std::string categoryLabel(Category c, const std::vector<std::string>& camera_names = {});

/// Colour of source value s: 0 → kNoColour, s = c + 1 → camera c's colour (a fixed table of 8; cycles).
Rgb sourceColour(unsigned source);

/// Colormap (our own 5-stop "jet": blue, cyan, green, yellow, red, linear in between) at t ∈ [0, 1], clamped.
Rgb colormap(double t);

/// rgb mixed with `tint` by weight w ∈ [0, 1] (rounded to nearest): the occlusion-mask overlay.
Rgb blend(Rgb rgb, Rgb tint, double w);

/// Unpacks PCL's 0xAARRGGBB.
inline Rgb fromPacked(std::uint32_t rgba) {
  return Rgb{static_cast<std::uint8_t>((rgba >> 16) & 0xff), static_cast<std::uint8_t>((rgba >> 8) & 0xff),
             static_cast<std::uint8_t>(rgba & 0xff)};
}

}  // namespace tricam::view
