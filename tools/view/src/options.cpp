#include <tricam/view/options.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include <tricam/cli/cli.h>

namespace tricam::view {

namespace {

bool parseDouble(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(v);
}

bool parseInt(const std::string& s, long& v) {
  char* end = nullptr;
  v = std::strtol(s.c_str(), &end, 10);
  return !s.empty() && *end == '\0';
}

}  // namespace

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, ',')) out.push_back(item);
  if (!s.empty() && s.back() == ',') out.emplace_back();
  return out;
}

ModeSpec parseMode(const std::string& s) {
  ModeSpec m;
  if (s == "rgb") m.mode = Mode::kRgb;
  else if (s == "validity") m.mode = Mode::kValidity;
  else if (s == "source") m.mode = Mode::kSource;
  else if (s == "overlay") m.mode = Mode::kOverlay;
  else if (s == "depth") m = {Mode::kDepth, "z"};
  else if (s == "amplitude") m = {Mode::kAmplitude, "amplitude"};
  else if (s.rfind("field:", 0) == 0 && s.size() > 6) m = {Mode::kField, s.substr(6)};
  else
    throw cli::UsageError("--mode: unknown mode '" + s +
                          "' (expected one of rgb, validity, source, depth, amplitude, overlay, field:NAME)");
  return m;
}

std::string toString(const ModeSpec& m) {
  switch (m.mode) {
    case Mode::kRgb: return "rgb";
    case Mode::kValidity: return "validity";
    case Mode::kSource: return "source";
    case Mode::kDepth: return "depth";
    case Mode::kAmplitude: return "amplitude";
    case Mode::kOverlay: return "overlay";
    case Mode::kField: return "field:" + m.field;
  }
  return "?";
}

ViewSpec parseView(const std::string& s) {
  ViewSpec v;
  if (s == "tof") return v;
  if (s == "grid") {
    v.kind = ViewKind::kGrid;
    return v;
  }
  if (s.rfind("orbit:", 0) == 0) {
    const std::vector<std::string> parts = splitList(s.substr(6));
    if (parts.size() != 2 || !parseDouble(parts[0], v.azimuth_deg) || !parseDouble(parts[1], v.elevation_deg))
      throw cli::UsageError("--view: expected orbit:AZ,EL in degrees (e.g. orbit:30,20), got '" + s + "'");
    v.kind = ViewKind::kOrbit;
    return v;
  }
  if (s.empty() || s.find_first_of(":,") != std::string::npos)
    throw cli::UsageError("--view: unknown view '" + s +
                          "' (expected tof, grid, orbit:AZ,EL or a camera of the rig such as left, right)");
  v.kind = ViewKind::kCamera;
  v.camera = s;
  return v;
}

void parseSize(const std::string& s, const std::string& option, int& width, int& height) {
  const auto x = s.find('x');
  long w = 0, h = 0;
  if (x == std::string::npos || !parseInt(s.substr(0, x), w) || !parseInt(s.substr(x + 1), h) || w < 1 ||
      h < 1 || w > 16384 || h > 16384)
    throw cli::UsageError("--" + option + ": expected WxH (1..16384 each), got '" + s + "'");
  width = static_cast<int>(w);
  height = static_cast<int>(h);
}

Rgb parseColour(const std::string& s, const std::string& option) {
  const std::vector<std::string> parts = splitList(s);
  long c[3] = {0, 0, 0};
  bool ok = parts.size() == 3;
  for (std::size_t k = 0; ok && k < 3; ++k) ok = parseInt(parts[k], c[k]) && c[k] >= 0 && c[k] <= 255;
  if (!ok) throw cli::UsageError("--" + option + ": expected R,G,B with 0..255 each, got '" + s + "'");
  return {static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]), static_cast<std::uint8_t>(c[2])};
}

}  // namespace tricam::view
