// The mixed-pixel detector's candidate pass compiled for AVX-512 (the same comparisons as the baseline copy).
#include "../mixed_candidates.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {
TRICAM_MIXED_CANDIDATES(mixedCandidatesAvx512, TRICAM_TARGET_AVX512)
}  // namespace

namespace isa {
void addMixedCandidatesAvx512(Kernels& k) { k.mixed_candidates = mixedCandidatesAvx512; }
}  // namespace isa
}  // namespace tricam
#endif
