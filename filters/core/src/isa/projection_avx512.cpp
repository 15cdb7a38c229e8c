// Projector::project's batch compiled for AVX-512 (16 lanes; mask registers make the selects and the compare
// chains single instructions), without FMA: the same float operations, in the same order, as the baseline copy
// and Projector::projectPoint.
#include "../projection.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {
TRICAM_PROJECT_ALL(projectAllAvx512, TRICAM_TARGET_AVX512)
}  // namespace

namespace isa {
void addProjectionAvx512(Kernels& k) { k.project = projectAllAvx512; }
}  // namespace isa
}  // namespace tricam
#endif
