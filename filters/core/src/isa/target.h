// tricam — private: the function attributes of the kernels' instruction-set copies. Every AVX2 and AVX-512 copy
// is compiled with one of these (GCC's target attribute), so the library itself is built for baseline x86-64 and
// runs anywhere; src/isa/dispatch.cpp picks the copy once, from what the CPU supports.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define TRICAM_X86 1
#include <immintrin.h>
/// AVX2 (Haswell and later, Zen).
#define TRICAM_TARGET_AVX2 __attribute__((target("avx2,popcnt")))
/// AVX-512 F/VL/BW/DQ with 512-bit vectors (GCC otherwise prefers 256-bit ones for AVX-512 targets).
#define TRICAM_TARGET_AVX512 \
  __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,prefer-vector-width=512")))
/// TRICAM_TARGET_AVX512 plus VBMI (byte permutes: Ice Lake, Zen 4 and later).
#define TRICAM_TARGET_AVX512_VBMI \
  __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi,prefer-vector-width=512")))
#else
#define TRICAM_X86 0
#endif
