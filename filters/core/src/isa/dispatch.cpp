// The one place where an instruction set is chosen: the CPU's features (and the TRICAM_SIMD cap) decide the
// level once, and the level decides which copies fill the kernel table.
#include <tricam/core/simd.h>

#include <cstdlib>
#include <cstring>

#include "dispatch.h"
#include "target.h"

namespace tricam {

namespace detail {
int simdLevel() {
#if TRICAM_X86
  static const int level = [] {
    int l = 0;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) l = 1;
    if (l == 1 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq"))
      l = 2;
    if (const char* cap = std::getenv("TRICAM_SIMD")) {
      if (std::strcmp(cap, "sse2") == 0) l = 0;
      if (std::strcmp(cap, "avx2") == 0 && l > 1) l = 1;
    }
    return l;
  }();
  return level;
#else
  return 0;
#endif
}
}  // namespace detail

namespace isa {

const Kernels& kernels() {
  static const Kernels table = [] {
    Kernels k;
    k.level = detail::simdLevel();
#if TRICAM_X86
    if (k.level >= 1) {
      addProjectionAvx2(k);
      addStatusPassesAvx2(k);
      addSamplerAvx2(k);
      addInterleaveAvx2(k);
      addOcclusionAvx2(k);
      addMixedCandidatesAvx2(k);
    }
    if (k.level >= 2) {  // the AVX-512 copies replace the AVX2 ones where they exist
      addProjectionAvx512(k);
      addStatusPassesAvx512(k);
      addInterleaveAvx512(k);
      addOcclusionAvx512(k);
      addMixedCandidatesAvx512(k);
      if (__builtin_cpu_supports("avx512vbmi")) addSamplerAvx512Vbmi(k);
    }
#endif
    return k;
  }();
  return table;
}

}  // namespace isa
}  // namespace tricam
