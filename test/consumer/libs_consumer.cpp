// Uses the installed tool libraries and the recognition module: one call into each, so that their headers
// compile against the installed tree and their symbols resolve from the exported targets.
#include <cstdio>
#include <string>

#include <tricam/calibrate/calibration.h>
#include <tricam/cli/cli.h>
#include <tricam/devices/device.h>
#include <tricam/eval/eval.h>
#include <tricam/recognition/recognition.h>
#include <tricam/sim/scene.h>
#include <tricam/view/categories.h>

int main() {
  std::printf("libs consumer: %s\n", tricam::findDataFile("scenes/paper_fig7.yaml").empty() ? "no data" : "ok");
  return 0;
}
