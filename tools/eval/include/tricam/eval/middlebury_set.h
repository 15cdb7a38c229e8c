// tricam — every Middlebury scene folder under a directory, scored and timed for several detectors.
#pragma once

#include <string>
#include <vector>

#include <tricam/eval/eval.h>

namespace tricam {

/// One detector of a set run: its name in the report and its parameters.
struct NamedDetector {
  std::string name;
  OcclusionParams params;
};

struct MiddleburySetResult {
  std::vector<std::string> scenes;                    ///< folder names, sorted
  std::vector<double> scales;                         ///< per scene
  std::vector<std::vector<MiddleburyResult>> result;  ///< [scene][detector]
  std::vector<std::vector<double>> detect_us;         ///< [scene][detector]: detection time per frame (us)
};

/** \brief The scene folders under `dir` (those with a disparity_left.png), sorted by name. */
std::vector<std::string> middleburySceneDirs(const std::string& dir);

/** \brief The disparity scale of a scene folder: its `scale` file, else the known scale of its name
 * (tsukuba 16, venus 8, teddy 4); throws std::runtime_error naming the folder otherwise. */
double middleburyScale(const std::string& scene_dir);

/** \brief Scores every detector on every scene and times its detection (the projection left out) over
 * `repeats` frames of the scene. */
MiddleburySetResult evaluateMiddleburySet(const std::string& dir, const std::vector<NamedDetector>& detectors,
                                          int repeats = 5);

}  // namespace tricam
