// The mixed-pixel detector's candidate pass compiled for AVX2 (the same comparisons as the baseline copy).
#include "../mixed_candidates.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {
TRICAM_MIXED_CANDIDATES(mixedCandidatesAvx2, TRICAM_TARGET_AVX2)
}  // namespace

namespace isa {
void addMixedCandidatesAvx2(Kernels& k) { k.mixed_candidates = mixedCandidatesAvx2; }
}  // namespace isa
}  // namespace tricam
#endif
