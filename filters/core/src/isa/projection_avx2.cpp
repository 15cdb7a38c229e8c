// Projector::project's batch compiled for AVX2 (8 lanes), without FMA: the same float operations, in the
// same order, as the baseline copy and Projector::projectPoint.
#include "../projection.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {
TRICAM_PROJECT_ALL(projectAllAvx2, TRICAM_TARGET_AVX2)
}  // namespace

namespace isa {
void addProjectionAvx2(Kernels& k) { k.project = projectAllAvx2; }
}  // namespace isa
}  // namespace tricam
#endif
