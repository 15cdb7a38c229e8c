// tricam-view — a PCD file loaded into planar arrays, and its per-point colours for a mode.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <tricam/view/categories.h>
#include <tricam/view/options.h>

namespace tricam::view {

/// Bad input (unreadable file, missing field, empty cloud, …): the message names the file and the field.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief One cloud as planar arrays (point i of an organized cloud is pixel (i % width, i / width)).
 * Any PCD works: PointFused, PointXYZRGBA, PointXYZRGB, or anything with x, y, z. */
struct Cloud {
  std::string path;                      ///< file name (or a label), used in every message
  std::uint32_t width = 0, height = 0;   ///< PCD WIDTH/HEIGHT; height > 1 = organized
  std::vector<std::string> field_names;  ///< all fields of the file, in file order
  std::vector<float> x, y, z;            ///< metres in the cloud's frame (the ToF frame for tricam clouds)
  std::vector<std::uint32_t> rgba;       ///< 0xAARRGGBB from field rgba or rgb; empty when neither exists
  bool has_alpha = false;                ///< true for an `rgba` field (alpha 0 = no colour)
  std::map<std::string, std::vector<float>> scalars;  ///< the scalar fields loaded on request

  std::size_t size() const { return x.size(); }
  bool organized() const { return height > 1; }
  bool hasField(const std::string& name) const;
  /// The loaded scalar field; throws InputError naming the file and the field if it is absent.
  const std::vector<float>& scalar(const std::string& name) const;
  /// Number of points with finite x, y and z.
  std::size_t finiteCount() const;
};

/** \brief Loads `path` with PCL's PCD reader (ascii, binary, binary_compressed), x, y, z, colour if present
 * and the numeric count-1 fields in `scalar_fields` (converted to float). Throws InputError for an unreadable
 * file, a missing x/y/z or requested field ("FILE: no field 'NAME' (fields: …)"), or an empty cloud. */
Cloud loadCloud(const std::string& path, const std::vector<std::string>& scalar_fields);

/// The field names of a PCD file's header; throws InputError if the file cannot be read as a PCD.
std::vector<std::string> readFieldNames(const std::string& path);

/// The default mode for a file: rgb when it has an rgb/rgba field, else depth.
ModeSpec defaultModeFor(const std::string& path);

/// The scalar fields (beyond x, y, z, colour) a mode needs; `optional` ones are loaded when present.
void fieldsForMode(const ModeSpec& mode, std::vector<std::string>& required, std::vector<std::string>& optional);

/// Loads the fields `mode` needs; checks required fields and that at least one point is finite.
Cloud loadCloudForMode(const std::string& path, const ModeSpec& mode);

/// What the colouring of several clouds shares: camera count, names, the scalar range.
struct ColourContext {
  int num_cameras = 2;                    ///< "every camera" of kSeenByAll
  std::vector<std::string> camera_names;  ///< for legend labels (may be empty)
  double min = 0, max = 1;                ///< scalar range for the colormap modes
};

/// Builds the context: camera count from the rig (rig_cameras > 0) or max(2, highest mask bit + 1); for the
/// scalar modes the finite min/max over every cloud's points with finite xyz (or `range` when given, min < max).
ColourContext makeContext(const std::vector<Cloud>& clouds, const ModeSpec& mode, int rig_cameras,
                          const std::vector<std::string>& camera_names, const double* range = nullptr);

/// Per-point colours of `cloud` for `mode` (size() entries, also for non-finite points).
std::vector<Rgb> colourise(const Cloud& cloud, const ModeSpec& mode, const ColourContext& ctx);

/// Legend of an image: labelled swatches, or a colour bar (min, max, label).
struct Legend {
  std::vector<std::pair<std::string, Rgb>> entries;
  bool bar = false;
  std::string bar_label;
  double min = 0, max = 1;
  bool empty() const { return entries.empty() && !bar; }
};

/// The legend of `mode`: validity (every category), source (none + each camera), overlay, colour bar for the
/// scalar modes; rgb: only the "no colour" swatch.
Legend makeLegend(const ModeSpec& mode, const ColourContext& ctx);

}  // namespace tricam::view
