// tricam — private: the function attributes of the kernels' instruction-set copies. Every AVX2 and AVX-512 copy
// is compiled with one of these (GCC's target attribute), so the library itself is built for baseline x86-64 and
// runs anywhere; src/isa/dispatch.cpp picks the copy once, from what the CPU supports.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define TRICAM_X86 1
#include <immintrin.h>
/// AVX2 (Haswell and later, Zen).
#define TRICAM_TARGET_AVX2 __attribute__((target("avx2,popcnt")))
/// AVX-512 F/VL/BW/DQ with 512-bit vectors (GCC otherwise prefers 256-bit ones for AVX-512 targets; clang has no
/// such target option, and its -mprefer-vector-width is per file, so the hand-written 512-bit intrinsics
/// decide there).
#if defined(__clang__)
#define TRICAM_TARGET_AVX512 __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq")))
#define TRICAM_TARGET_AVX512_VBMI __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi")))
#else
#define TRICAM_TARGET_AVX512 \
  __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,prefer-vector-width=512")))
/// TRICAM_TARGET_AVX512 plus VBMI (byte permutes: Ice Lake, Zen 4 and later).
#define TRICAM_TARGET_AVX512_VBMI \
  __attribute__((target("avx2,popcnt,avx512f,avx512vl,avx512bw,avx512dq,avx512vbmi,prefer-vector-width=512")))
#endif
#else
#define TRICAM_X86 0
#endif
