#include <tricam/view/categories.h>

#include <algorithm>
#include <cmath>

namespace tricam::view {

namespace {

unsigned toMask(float v) { return std::isfinite(v) && v > 0.0f ? static_cast<unsigned>(v) : 0u; }

/// Lowest set bit of `mask` (mask != 0).
int lowestBit(unsigned mask) {
  int c = 0;
  while (!((mask >> c) & 1u)) ++c;
  return c;
}

std::string cameraName(const std::vector<std::string>& names, int c) {
  if (c < static_cast<int>(names.size()) && !names[c].empty()) return names[c];
  return c == 0 ? "left" : "right";
}

}  // namespace

Category classify(unsigned visible, unsigned occluded, unsigned source, int num_cameras) {
  const unsigned projected = visible | occluded;
  if (source > 0 && projected != 0) {
    const int first = lowestBit(projected);
    if (static_cast<int>(source) - 1 != first && ((occluded >> first) & 1u)) return Category::kCompensated;
  }
  if (occluded & 1u) return Category::kOccludedFirst;
  if (occluded & ~1u) return Category::kOccludedOther;
  if (source == 0) return Category::kNoColour;
  const int n = std::clamp(num_cameras, 1, 8);
  const unsigned all = (1u << n) - 1u;
  return (visible & all) == all ? Category::kSeenByAll : Category::kSeenBySome;
}

Category classify(float visible, float occluded, float source, int num_cameras, float mixed) {
  if (mixed > 0.0f) return Category::kMixed;
  return classify(toMask(visible), toMask(occluded), toMask(source), num_cameras);
}

Rgb categoryColour(Category c) {
  switch (c) {
    case Category::kSeenByAll: return {60, 180, 75};      // green
    case Category::kSeenBySome: return {0, 130, 200};     // blue
    case Category::kOccludedFirst: return {230, 25, 75};  // red
    case Category::kOccludedOther: return {245, 130, 48}; // orange
    case Category::kCompensated: return {240, 50, 230};   // magenta
    case Category::kNoColour: return kNoColour;
    case Category::kMixed: return {255, 225, 25};          // yellow
  }
  return kNoColour;
}

std::string categoryLabel(Category c, const std::vector<std::string>& names) {
  switch (c) {
    case Category::kSeenByAll: return "seen by every camera";
    case Category::kSeenBySome: return "outside some image";
    case Category::kOccludedFirst: return "occluded in " + cameraName(names, 0);
    case Category::kOccludedOther:
      return names.size() > 2 ? "occluded in another camera" : "occluded in " + cameraName(names, 1);
    case Category::kCompensated: return "compensated";
    case Category::kNoColour: return "no colour";
    case Category::kMixed: return "mixed (flying) pixel";
  }
  return "?";
}

Rgb sourceColour(unsigned source) {
  static const Rgb kCameras[8] = {{0, 114, 178},  {230, 159, 0},  {0, 158, 115},  {204, 121, 167},
                                  {86, 180, 233}, {213, 94, 0},   {240, 228, 66}, {255, 255, 255}};
  return source == 0 ? kNoColour : kCameras[(source - 1) % 8];
}

Rgb colormap(double t) {
  // Stops at t = 0, .25, .5, .75, 1: blue, cyan, green, yellow, red.
  static const double kStops[5][3] = {{0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  if (!(t > 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  const double s = t * 4.0;
  const int k = std::min(3, static_cast<int>(s));
  const double f = s - k;
  auto channel = [&](int ch) {
    return static_cast<std::uint8_t>(std::lround(kStops[k][ch] + f * (kStops[k + 1][ch] - kStops[k][ch])));
  };
  return {channel(0), channel(1), channel(2)};
}

Rgb blend(Rgb a, Rgb b, double w) {
  auto mix = [w](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround((1.0 - w) * x + w * y));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

}  // namespace tricam::view
