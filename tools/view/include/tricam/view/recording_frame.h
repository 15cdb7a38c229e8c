// tricam-view — a frame set of a tricam recording, fused, as a cloud to render.
#pragma once
#include <string>

#include <tricam/core/fusion.h>
#include <tricam/core/rig.h>
#include <tricam/view/cloud.h>

namespace tricam::view {

/// True if `arg` names a recording (a directory with index.csv) or one of its frame sets ("DIR#N").
bool isRecordingFrame(const std::string& arg);

/** \brief Reads frame set N of the recording ("DIR#N", N = 0 without "#"), fuses it with `options` and returns
 * it as a cloud with every PointFused field (x y z rgba visible occluded source amplitude confidence); `rig`
 * receives the recording's rig. Throws InputError naming the recording and the frame. */
Cloud loadRecordingFrame(const std::string& arg, const FusionOptions& options, Rig& rig);
/// The rig of the recording `arg` names.
Rig recordingRig(const std::string& arg);

}  // namespace tricam::view
