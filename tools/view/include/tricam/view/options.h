// tricam-view — what to draw (colour mode) and from where (view), parsed from the command line.
#pragma once

#include <string>
#include <vector>

#include <tricam/view/categories.h>

namespace tricam::view {

/** \brief Colour modes.
 * - kRgb: the point's colour; points without one (source 0, or alpha 0 when there is no source field) grey.
 * - kValidity: the validity category (see Category), with a legend.
 * - kSource: the camera that coloured the point (field `source`), with a legend.
 * - kDepth: colormap of z (metres, ToF frame), with a colour bar; kAmplitude: of field `amplitude`;
 *   kField: of any numeric scalar field. NaN values grey. The range is common to all clouds of one image.
 * - kOverlay: the occlusion-mask overlay: rgb, with points occluded in camera 0 / in another camera blended
 *   50 % with the kOccludedFirst / kOccludedOther colours.
 */
enum class Mode { kRgb, kValidity, kSource, kDepth, kAmplitude, kField, kOverlay };

struct ModeSpec {
  Mode mode = Mode::kRgb;
  std::string field;  ///< the scalar field of kDepth ("z"), kAmplitude ("amplitude") and kField
};

/// Parses rgb|validity|source|depth|amplitude|overlay|field:NAME; throws cli::UsageError naming the option.
ModeSpec parseMode(const std::string& s);
std::string toString(const ModeSpec& m);

/** \brief Viewpoints.
 * - kTof: the ToF camera (origin, looking +z, y down; intrinsics from the rig or kDefaultTof).
 * - kCamera: colour camera `camera` of the rig (its pose and intrinsics).
 * - kOrbit: looking at the centroid of the clouds, from azimuth/elevation (degrees) relative to the ToF's
 *   viewing direction (orbit:0,0 looks along +z with y down, like the ToF; positive azimuth moves the eye to
 *   the right (+x), positive elevation moves it up (−y)).
 * - kGrid: no 3-D rendering: the organized cloud as an image at its own resolution (one pixel per point,
 *   optionally upscaled by an integer factor); needs no X display.
 */
enum class ViewKind { kTof, kCamera, kOrbit, kGrid };

struct ViewSpec {
  ViewKind kind = ViewKind::kTof;
  std::string camera;  ///< kCamera: the rig camera's name ("left", "right", …)
  double azimuth_deg = 0, elevation_deg = 0;
};

/// Parses tof|grid|orbit:AZ,EL|<camera name> (left, right, or any name; resolved against the rig later).
ViewSpec parseView(const std::string& s);

/// "WxH" → width, height (each 1..16384); throws cli::UsageError naming `option`.
void parseSize(const std::string& s, const std::string& option, int& width, int& height);
/// "R,G,B" with 0..255 each.
Rgb parseColour(const std::string& s, const std::string& option);
/// "A,B,C" → {"A", "B", "C"} (empty entries kept).
std::vector<std::string> splitList(const std::string& s);

}  // namespace tricam::view
