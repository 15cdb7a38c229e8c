// Passes 1 and 2 of the fusion's colouring compiled for AVX2.
#include "../status_passes.h"
#include "dispatch.h"
#include "target.h"

#if TRICAM_X86
namespace tricam {
namespace {
TRICAM_TARGET_AVX2 void statusPassesAvx2(const isa::StatusPassPlan& plan, std::uint8_t* vis, std::uint8_t* occ,
                                        std::uint8_t* src, std::size_t n) {
  statusPassesBody(plan, vis, occ, src, n);
}
}  // namespace

namespace isa {
void addStatusPassesAvx2(Kernels& k) { k.status_passes = statusPassesAvx2; }
}  // namespace isa
}  // namespace tricam
#endif
