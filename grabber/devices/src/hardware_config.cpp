// tricam — HardwareConfig::load: the `devices` node of a rig file, read strictly. A typo in a key or a value the
// SR4000 cannot take must stop the program with the file and the field named, not run with a silent default.
#include <tricam/devices/device.h>

#include <cmath>
#include <sstream>

#include <opencv2/core.hpp>

#include <tricam/core/file_storage.h>
#include "mesa_library.h"

namespace tricam {

namespace {

const char* const kKeys[] = {"tof",          "cameras",         "modulation_mhz", "integration_time",
                             "acquire_mode", "camera_width",    "camera_height",  "camera_exposure"};

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

/// What a node holds, for "expected …, got …" messages.
std::string describe(const cv::FileNode& n) {
  switch (n.type()) {
    case cv::FileNode::INT: return std::to_string(static_cast<int>(n));
    case cv::FileNode::REAL: return fmt(static_cast<double>(n));
    case cv::FileNode::STRING: return "\"" + static_cast<std::string>(n) + "\"";
    case cv::FileNode::SEQ: return "a list";
    case cv::FileNode::MAP: return "a mapping";
    default: return "nothing";
  }
}

/// Reads the rig file's `devices` node; `field_` prefixes every message ("rig.yaml: devices").
class DevicesReader {
 public:
  DevicesReader(const cv::FileNode& node, std::string prefix) : node_(node), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(prefix_ + "." + key + ": " + what);
  }

  void checkKeys() const {
    for (const std::string& key : node_.keys()) {
      bool known = false;
      for (const char* k : kKeys) known = known || key == k;
      if (known) continue;
      std::string list;
      for (const char* k : kKeys) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(key, "unknown key (expected one of " + list + ")");
    }
  }

  bool has(const char* key) const {
    const cv::FileNode n = detail::child(node_, key);
    return !n.empty() && !n.isNone();
  }

  std::string string(const char* key) const {
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isString() || static_cast<std::string>(n).empty())
      fail(key, "expected a non-empty string, got " + describe(n));
    return static_cast<std::string>(n);
  }

  std::vector<std::string> strings(const char* key) const {
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isSeq()) fail(key, "expected a list of strings, got " + describe(n));
    std::vector<std::string> out;
    for (int i = 0; i < static_cast<int>(n.size()); ++i) {
      const cv::FileNode e = n[i];
      if (!e.isString() || static_cast<std::string>(e).empty())
        fail(std::string(key) + "[" + std::to_string(i) + "]", "expected a non-empty string, got " + describe(e));
      out.push_back(static_cast<std::string>(e));
    }
    return out;
  }

  double real(const char* key) const {
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isInt() && !n.isReal()) fail(key, "expected a number, got " + describe(n));
    const double v = static_cast<double>(n);
    if (!std::isfinite(v)) fail(key, "expected a finite number, got " + fmt(v));
    return v;
  }

  int integer(const char* key, int lo, int hi, const std::string& what) const {
    const cv::FileNode n = detail::child(node_, key);
    if (!n.isInt()) fail(key, "expected an integer " + what + ", got " + describe(n));
    const int v = static_cast<int>(n);
    if (v < lo || v > hi) fail(key, "expected an integer " + what + ", got " + std::to_string(v));
    return v;
  }

 private:
  cv::FileNode node_;
  std::string prefix_;
};

std::string modulationList() {
  std::string s;
  for (const auto& m : mesa::kSr4000Modulations) s += (s.empty() ? "" : ", ") + fmt(m.mhz);
  return s;
}

}  // namespace

static HardwareConfig readHardwareConfig(const std::string& rig_path) {
  cv::FileStorage fs;
  if (const std::string err = detail::openForReading(rig_path, "rig", fs); !err.empty())
    throw ConfigError(rig_path + ": " + err);

  HardwareConfig c;
  const cv::FileNode devices = detail::child(fs.root(), "devices");
  if (devices.empty() || devices.isNone()) return c;  // a rig without hardware: the defaults
  if (!devices.isMap()) throw ConfigError(rig_path + ": devices: expected a mapping, got " + describe(devices));

  const DevicesReader r(devices, rig_path + ": devices");
  r.checkKeys();
  if (r.has("tof")) c.tof = r.string("tof");
  if (r.has("cameras")) {
    c.cameras = r.strings("cameras");
    // One device per rig camera, in the rig's order: a miscount would pair a device with the wrong calibration.
    const cv::FileNode rig_cameras = detail::child(fs.root(), "cameras");
    if (rig_cameras.isSeq() && c.cameras.size() != rig_cameras.size())
      r.fail("cameras", "expected " + std::to_string(rig_cameras.size()) + " device strings (one per rig camera), got " +
                            std::to_string(c.cameras.size()));
  }
  if (r.has("modulation_mhz")) {
    c.modulation_mhz = r.real("modulation_mhz");
    if (!mesa::findModulation(c.modulation_mhz))
      r.fail("modulation_mhz", "expected one of " + modulationList() + " MHz; got " + fmt(c.modulation_mhz));
  }
  if (r.has("integration_time"))
    c.integration_time = r.integer("integration_time", 0, 255, "register value 0..255 (0.3 ms + n · 0.1 ms)");
  if (r.has("acquire_mode")) {
    c.acquire_mode = r.strings("acquire_mode");
    for (std::size_t i = 0; i < c.acquire_mode.size(); ++i)
      if (mesa::acquireFlag(c.acquire_mode[i]) < 0)
        r.fail("acquire_mode[" + std::to_string(i) + "]",
               "unknown flag \"" + c.acquire_mode[i] + "\" (expected one of " + mesa::acquireFlagNames() + ")");
  }
  if (r.has("camera_width")) c.camera_width = r.integer("camera_width", 1, 16384, "width 1..16384 px");
  if (r.has("camera_height")) c.camera_height = r.integer("camera_height", 1, 16384, "height 1..16384 px");
  if (r.has("camera_exposure")) c.camera_exposure = r.real("camera_exposure");
  return c;
}

HardwareConfig HardwareConfig::load(const std::string& rig_path) {
  try {
    return readHardwareConfig(rig_path);
  } catch (const cv::Exception& e) {
    throw ConfigError(rig_path + ": malformed rig file: " + detail::errorText(e));
  }
}

}  // namespace tricam
