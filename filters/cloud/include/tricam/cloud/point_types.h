// tricam — the registered point type carrying per-point validity, and the PCL cloud builders.
#pragma once

// A translation unit that runs PCL's own templated algorithms on PointFused (pcl::PassThrough, …) must
// define PCL_NO_PRECOMPILE before its first PCL include, as PCL documents for custom point types.
#include <pcl/memory.h>
#include <pcl/pcl_macros.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

namespace tricam {

/** \brief A fused point: position, colour and the validity channel (fields of float type so that
 * pcl_viewer, pcl::PassThrough and pcl_passthrough_filter can use them).
 *
 * | field      | meaning                                                                              |
 * |------------|--------------------------------------------------------------------------------------|
 * | x y z      | metres in the ToF frame; NaN where the ToF has no valid depth                          |
 * | rgba       | colour; alpha 255 = valid colour, 0 = none (rgb 0). Not authoritative: see `source`     |
 * | visible    | bit mask (as a float holding an integer): bit c set = colour camera c sees the point    |
 * | occluded   | bit mask: bit c set = the point projects into camera c's image but is occluded there   |
 * | source     | camera that coloured the point: 0 = none, c + 1 = camera c (the authoritative flag)    |
 * | amplitude  | ToF amplitude (raw units; NaN if not given)                                            |
 * | confidence | ToF confidence (raw units; NaN if not given)                                           |
 * | mixed      | 1 = a mixed (flying) pixel: its depth lies between two surfaces (see detectMixedPixels), 0 else |
 *
 * A point is "compensated" when its source is not the first camera in priority order that it projects
 * into, i.e. that camera's occluded bit is set and another camera coloured it.
 */
struct EIGEN_ALIGN16 PointFused {
  PCL_ADD_POINT4D;
  PCL_ADD_RGB;
  float visible;
  float occluded;
  float source;
  float amplitude;
  float confidence;
  float mixed;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace tricam

POINT_CLOUD_REGISTER_POINT_STRUCT(tricam::PointFused,
                                  (float, x, x)(float, y, y)(float, z, z)(std::uint32_t, rgba, rgba)(
                                      float, visible, visible)(float, occluded, occluded)(float, source, source)(
                                      float, amplitude, amplitude)(float, confidence, confidence)(float, mixed, mixed))
