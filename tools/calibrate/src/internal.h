// Helpers shared by the calibration sources (not installed).
#pragma once

#include <tricam/calibrate/calibration.h>

namespace tricam::calib {

/// The rig of a calibration: the reference camera as the ToF entry, each pair's camera with its pose.
Rig buildRig(const RigCalibration& cal);

}  // namespace tricam::calib
