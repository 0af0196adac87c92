// Whole vectors of floating-point numbers through GCC/Clang vector
// extensions, for the hot loops that the compiler would not vectorise by
// itself (optim/pair_sums, the feature maps' normalisation): a vector type of
// W elements, unaligned loads, and exp(x) for x <= 0 as a polynomial.
// A W wider than the target's registers is split into several of them (a
// vector of 4 doubles is one AVX register or two SSE2/NEON ones).
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

// Vectors wider than the baseline's registers pass between always-inlined
// helpers only, inside a build for the wider registers: no call crosses the
// ABI GCC warns about.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace vitruvian::simd {

/// The vector of W elements of T (float or double) and the same-sized
/// integer vector that comparisons return.
template <typename T, int W>
struct Vec {
  using Int = std::conditional_t<sizeof(T) == 8, std::int64_t, std::int32_t>;
  typedef T V __attribute__((vector_size(sizeof(T) * W)));
  typedef Int I __attribute__((vector_size(sizeof(T) * W)));
};

template <typename V>
inline __attribute__((always_inline)) V load(const void* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// exp(x) for x <= 0 on a vector of T: x = k ln 2 + r with |r| <= ln 2 / 2
/// (Cody-Waite, ln 2 in two parts), exp(r) by its Taylor polynomial (degree
/// 13 for double, truncation below 2e-16; degree 7 for float, 1e-8), times 2^k
/// put into the exponent bits. Below the normal numbers' range (x < -708 for
/// double, -87 for float) the result is 0.
template <typename T, int W>
inline __attribute__((always_inline)) typename Vec<T, W>::V exp_nonpositive(
    const typename Vec<T, W>::V& x) {
  using V = typename Vec<T, W>::V;
  using I = typename Vec<T, W>::I;
  using Int = typename Vec<T, W>::Int;
  constexpr bool kDouble = sizeof(T) == 8;
  constexpr T kLowest = kDouble ? T(-708) : T(-87);
  constexpr T kLog2e = T(1.4426950408889634);
  // ln 2 = hi + lo, hi with its low bits zero so that k hi is exact.
  constexpr T kLn2Hi = kDouble ? T(6.93147180369123816490e-01) : T(0.693359375);
  constexpr T kLn2Lo = kDouble ? T(1.90821492927058770002e-10) : T(-2.12194440e-4);
  constexpr int kMantissa = kDouble ? 52 : 23;
  constexpr Int kBias = kDouble ? 1023 : 127;
  // 1.5 * 2^mantissa: adding it rounds to an integer held in the low bits.
  constexpr T kShift = T(1.5) * T(Int{1} << kMantissa);
  constexpr int kDegree = kDouble ? 13 : 7;
  const V zero{};
  const V lowest = zero + kLowest;
  const I inside = x >= lowest;
  const V v = inside ? x : lowest;
  const V t = v * kLog2e + kShift;
  const V k = t - kShift;
  const V r = (v - k * kLn2Hi) - k * kLn2Lo;
  // Horner from 1 / degree! down to 1.
  T coefficient[kDegree + 1];
  coefficient[0] = T(1);
  for (int n = 1; n <= kDegree; ++n) coefficient[n] = coefficient[n - 1] / T(n);
  V p = zero + coefficient[kDegree];
  for (int n = kDegree - 1; n >= 0; --n) p = p * r + coefficient[n];
  // t's bits, as an integer, are those of 1.5 * 2^mantissa plus k; 2^k has
  // the exponent field k + bias.
  I bits;
  std::memcpy(&bits, &t, sizeof bits);
  Int shift_bits;
  std::memcpy(&shift_bits, &kShift, sizeof shift_bits);
  bits = (bits - shift_bits + kBias) << kMantissa;
  V scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return inside ? p * scale : zero;
}

}  // namespace vitruvian::simd

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
