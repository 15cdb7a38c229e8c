// tricam — which instruction-set copies of the kernels run on this CPU (shared by every library).
#pragma once

namespace tricam {
namespace detail {

/** \brief The widest instruction set the kernels may use here: 0 = the baseline the libraries are built for
 * (x86-64 with SSE2, no -march), 1 = AVX2, 2 = AVX-512 (F, VL, BW, DQ, with POPCNT). Kernels compiled with
 * __attribute__((target(...))) copies of the same source are picked from it; every copy gives the same bits.
 * Evaluated once. The environment variable TRICAM_SIMD=sse2|avx2 caps the level, so that the tests can check
 * every path on one machine. Always 0 off x86-64. */
int simdLevel();

}  // namespace detail
}  // namespace tricam
