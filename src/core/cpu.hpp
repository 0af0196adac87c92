// What the processor can do beyond the build's baseline, asked once at run
// time: the hot loops (optim/pair_sums, the feature maps' normalisation) keep
// a build for 256-bit vectors with fused multiply-adds beside the portable one.
#pragma once

/// Defined where the compiler can build a function for AVX2 + FMA beside the
/// baseline (`__attribute__((target("avx2,fma")))`): GCC or Clang on x86-64.
#if defined(__x86_64__) && defined(__GNUC__)
#define VITRUVIAN_AVX2_BUILD 1
#endif

namespace vitruvian {

/// True on an x86-64 processor with AVX2 and FMA3 (and a GCC or Clang build
/// that can target them).
inline bool cpu_has_avx2_fma() {
#ifdef VITRUVIAN_AVX2_BUILD
  static const bool yes = (__builtin_cpu_init(), __builtin_cpu_supports("avx2") != 0 &&
                                                     __builtin_cpu_supports("fma") != 0);
  return yes;
#else
  return false;
#endif
}

}  // namespace vitruvian
