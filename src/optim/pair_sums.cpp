#include "optim/detail/pair_sums.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/cpu.hpp"
#include "core/enum_names.hpp"
#include "core/vector_math.hpp"

// The 256-bit vectors pass between always-inlined helpers only, inside the
// AVX2 build: no call crosses the ABI GCC warns about.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace vitruvian::optim {

namespace {

// The 8 lanes' distances and profiles in vectors of 2 WD floats, the sums in
// vectors of WD doubles (WD = 4: AVX registers; 2: SSE2/NEON ones).
template <int WD>
struct Wide {
  using F = typename simd::Vec<float, 2 * WD>::V;
  using FI = typename simd::Vec<float, 2 * WD>::I;
  using D = typename simd::Vec<double, WD>::V;
  using H = typename simd::Vec<float, WD>::V;  // WD floats, to convert to D
  static constexpr int kFloats = kPairLanes / (2 * WD), kDoubles = kPairLanes / WD;
};

template <typename V>
inline __attribute__((always_inline)) V load(const void* p) {
  return simd::load<V>(p);
}

template <PairProfile P, typename F, typename FI>
inline __attribute__((always_inline)) F profile(const F& r, float support) {
  const F zero{};
  const FI inside = r <= zero + support;
  if constexpr (P == PairProfile::kGaussian) {
    return inside ? simd::exp_nonpositive<float, sizeof(F) / 4>(r * -0.5f) : zero;
  } else if constexpr (P == PairProfile::kEpanechnikov) {
    return inside ? 1.0f - r : zero;
  } else {
    return inside ? zero + 1.0f : zero;
  }
}

// The profile k(|x_i - p_j|^2) of the 8 points i0 .. i0 + 7 and sample j. Two
// partial sums over the dimensions halve the chains of dependent additions.
template <int WD, PairProfile P>
inline __attribute__((always_inline)) void profiles(const PairBlock& b, Eigen::Index i0,
                                                    Eigen::Index j, float support,
                                                    typename Wide<WD>::F (&k)[Wide<WD>::kFloats]) {
  using F = typename Wide<WD>::F;
  constexpr int kV = Wide<WD>::kFloats, kW = 2 * WD;
  const float* pj = b.p + j * b.dims;
  const float* x = b.x_t + i0;
  F r[2][kV] = {};
  Eigen::Index d = 0;
  for (; d + 1 < b.dims; d += 2)
    for (int v = 0; v < kV; ++v) {
      const F t0 = load<F>(x + d * b.ld_x + v * kW) - pj[d];
      const F t1 = load<F>(x + (d + 1) * b.ld_x + v * kW) - pj[d + 1];
      r[0][v] += t0 * t0;
      r[1][v] += t1 * t1;
    }
  if (d < b.dims)
    for (int v = 0; v < kV; ++v) {
      const F t = load<F>(x + d * b.ld_x + v * kW) - pj[d];
      r[0][v] += t * t;
    }
  for (int v = 0; v < kV; ++v)
    k[v] = profile<P, F, typename Wide<WD>::FI>(r[0][v] + r[1][v], support);
}

// The 8 lanes of k as vectors of doubles.
template <int WD>
inline __attribute__((always_inline)) void widen(const typename Wide<WD>::F (&k)[Wide<WD>::kFloats],
                                                 typename Wide<WD>::D (&out)[Wide<WD>::kDoubles]) {
  float lanes[kPairLanes];
  std::memcpy(lanes, k, sizeof lanes);
  for (int v = 0; v < Wide<WD>::kDoubles; ++v)
    out[v] =
        __builtin_convertvector(load<typename Wide<WD>::H>(lanes + v * WD), typename Wide<WD>::D);
}

// NC (1 .. 4, a constant, so that the sums stay in registers) weight columns
// from f0 on (the prior's drifts, a density): 8 points per pass.
template <int WD, PairProfile P, int NC>
inline __attribute__((always_inline)) void pair_sums_columns(float support, const PairBlock& b,
                                                             Eigen::Index f0) {
  using D = typename Wide<WD>::D;
  constexpr int kLanes = kPairLanes, kVectors = Wide<WD>::kDoubles;
  for (Eigen::Index i0 = 0; i0 < b.nx; i0 += kLanes) {
    D acc[NC][kVectors] = {};
    for (Eigen::Index j = 0; j < b.np; ++j) {
      typename Wide<WD>::F kf[Wide<WD>::kFloats];
      profiles<WD, P>(b, i0, j, support, kf);
      D k[kVectors];
      widen<WD>(kf, k);
      const double* uj = b.u + j * b.nf + f0;
      for (int f = 0; f < NC; ++f)
        for (int v = 0; v < kVectors; ++v) acc[f][v] += k[v] * uj[f];
    }
    const Eigen::Index lanes = std::min<Eigen::Index>(kLanes, b.nx - i0);
    for (int f = 0; f < NC; ++f) {
      double out[kLanes];
      std::memcpy(out, acc[f], sizeof out);
      double* s = b.sums + (f0 + f) * b.ld_sums + i0;
      for (Eigen::Index l = 0; l < lanes; ++l) s[l] += out[l];
    }
  }
}

// Up to 4 weight columns at a time.
template <int WD, PairProfile P>
inline __attribute__((always_inline)) void pair_sums_few(float support, const PairBlock& b) {
  for (Eigen::Index f0 = 0; f0 < b.nf; f0 += 4) {
    switch (std::min<Eigen::Index>(4, b.nf - f0)) {
      case 1:
        pair_sums_columns<WD, P, 1>(support, b, f0);
        break;
      case 2:
        pair_sums_columns<WD, P, 2>(support, b, f0);
        break;
      case 3:
        pair_sums_columns<WD, P, 3>(support, b, f0);
        break;
      default:
        pair_sums_columns<WD, P, 4>(support, b, f0);
        break;
    }
  }
}

// sums(f0 + c, i0 + l) over the profiles k of nj samples for lanes l < lanes,
// two points at a time, NV whole vectors of columns (a constant, so that the
// sums stay in registers) and the rest of the nc columns one by one.
template <int WD, int NV>
inline __attribute__((always_inline)) void accumulate_columns(const PairBlock& b,
                                                              const float (*k)[kPairLanes],
                                                              Eigen::Index j0, Eigen::Index nj,
                                                              Eigen::Index i0, Eigen::Index lanes,
                                                              Eigen::Index f0, Eigen::Index nc) {
  using D = typename Wide<WD>::D;
  for (Eigen::Index l = 0; l < lanes; l += 2) {
    D acc[2][NV > 0 ? NV : 1] = {};
    double rest[2][WD] = {};
    for (Eigen::Index j = 0; j < nj; ++j) {
      const double* uj = b.u + (j0 + j) * b.nf + f0;
      const double ka = k[j][l], kb = k[j][l + 1];
      for (int c = 0; c < NV; ++c) {
        const D u = load<D>(uj + c * WD);
        acc[0][c] += ka * u;
        acc[1][c] += kb * u;
      }
      for (Eigen::Index c = NV * WD; c < nc; ++c) {
        rest[0][c - NV * WD] += ka * uj[c];
        rest[1][c - NV * WD] += kb * uj[c];
      }
    }
    for (int q = 0; q < 2 && l + q < lanes; ++q) {
      double* s = b.sums + f0 * b.ld_sums + i0 + l + q;
      for (int c = 0; c < NV; ++c)
        for (int w = 0; w < WD; ++w) s[(c * WD + w) * b.ld_sums] += acc[q][c][w];
      for (Eigen::Index c = NV * WD; c < nc; ++c) s[c * b.ld_sums] += rest[q][c - NV * WD];
    }
  }
}

// Many weight columns (the mean shift's numerators and denominator): the
// profiles of 8 points and up to 64 samples first, then for two points at a
// time the columns as vectors, each sample's weight row loaded once for both
// (the columns' sums of 8 points would not fit in the registers).
template <int WD, PairProfile P>
inline __attribute__((always_inline)) void pair_sums_many(float support, const PairBlock& b) {
  constexpr int kLanes = kPairLanes, kSamples = 64, kColumns = 16;
  float k[kSamples][kLanes];
  for (Eigen::Index f0 = 0; f0 < b.nf; f0 += kColumns) {
    const Eigen::Index nc = std::min<Eigen::Index>(kColumns, b.nf - f0);
    for (Eigen::Index i0 = 0; i0 < b.nx; i0 += kLanes) {
      const Eigen::Index lanes = std::min<Eigen::Index>(kLanes, b.nx - i0);
      for (Eigen::Index j0 = 0; j0 < b.np; j0 += kSamples) {
        const Eigen::Index nj = std::min<Eigen::Index>(kSamples, b.np - j0);
        for (Eigen::Index j = 0; j < nj; ++j) {
          typename Wide<WD>::F kj[Wide<WD>::kFloats];
          profiles<WD, P>(b, i0, j0 + j, support, kj);
          std::memcpy(k[j], kj, sizeof kj);
        }
        // Whole vectors of columns, 0 .. 16 / WD, as a constant (no lambda
        // here: it would leave the AVX2 build's target).
#define VITRUVIAN_COLUMNS(n)                                  \
  accumulate_columns<WD, n>(b, k, j0, nj, i0, lanes, f0, nc); \
  break
        switch (nc / WD) {
          case 0:
            VITRUVIAN_COLUMNS(0);
          case 1:
            VITRUVIAN_COLUMNS(1);
          case 2:
            VITRUVIAN_COLUMNS(2);
          case 3:
            VITRUVIAN_COLUMNS(3);
          case 4:
            VITRUVIAN_COLUMNS(4);
          case 5:
            VITRUVIAN_COLUMNS(5);
          case 6:
            VITRUVIAN_COLUMNS(6);
          case 7:
            VITRUVIAN_COLUMNS(7);
          default:
            VITRUVIAN_COLUMNS(kColumns / WD);
        }
#undef VITRUVIAN_COLUMNS
      }
    }
  }
}

template <int WD, PairProfile P>
inline __attribute__((always_inline)) void pair_sums(float support, const PairBlock& b) {
  if (b.nf <= 4)
    pair_sums_few<WD, P>(support, b);
  else
    pair_sums_many<WD, P>(support, b);
}

template <int WD>
inline __attribute__((always_inline)) void dispatch(PairProfile profile, double support,
                                                    const PairBlock& b) {
  // A support beyond float's range is as good as infinite (and converting it
  // as it is would be undefined).
  const float s = support < std::numeric_limits<float>::max()
                      ? static_cast<float>(support)
                      : std::numeric_limits<float>::infinity();
  switch (profile) {
    case PairProfile::kGaussian:
      return pair_sums<WD, PairProfile::kGaussian>(s, b);
    case PairProfile::kEpanechnikov:  // 1 - r is a density up to r = 1
      return pair_sums<WD, PairProfile::kEpanechnikov>(std::min(s, 1.0f), b);
    case PairProfile::kFlat:
      return pair_sums<WD, PairProfile::kFlat>(s, b);
  }
}

void pair_sums_portable(PairProfile profile, double support, const PairBlock& b) {
  dispatch<2>(profile, support, b);
}

#ifdef VITRUVIAN_AVX2_BUILD
__attribute__((target("avx2,fma"))) void pair_sums_avx2(PairProfile profile, double support,
                                                        const PairBlock& b) {
  dispatch<4>(profile, support, b);
}
#endif

using PairSums = void (*)(PairProfile, double, const PairBlock&);

PairSums build_of(SimdBuild build) {
#ifdef VITRUVIAN_AVX2_BUILD
  if (build == SimdBuild::kAvx2 && cpu_has_avx2_fma()) return pair_sums_avx2;
#endif
  if (build != SimdBuild::kPortable)
    throw std::invalid_argument(std::string("add_pair_sums: no ") + to_string(build) +
                                " build on this processor");
  return pair_sums_portable;
}

}  // namespace

FloatRows dimension_major(const Eigen::Ref<const RowMajorMatrix>& points) {
  FloatRows x_t = FloatRows::Zero(points.cols(), points.rows() + kPairLanes);
  x_t.leftCols(points.rows()) = points.transpose().cast<float>();
  return x_t;
}

FloatRows sample_rows(const Eigen::Ref<const RowMajorMatrix>& samples) {
  return samples.cast<float>();
}

std::vector<SimdBuild> available_simd_builds() {
  std::vector<SimdBuild> builds{SimdBuild::kPortable};
  if (cpu_has_avx2_fma()) builds.push_back(SimdBuild::kAvx2);
  return builds;
}

namespace {
constexpr EnumNames<SimdBuild, 2> kSimdBuildNames{
    {{SimdBuild::kPortable, "portable"}, {SimdBuild::kAvx2, "avx2"}}};
}  // namespace

const char* to_string(SimdBuild build) { return enum_name(kSimdBuildNames, build); }

void add_pair_sums(SimdBuild build, PairProfile profile, double support, const PairBlock& block) {
  build_of(build)(profile, support, block);
}

void add_pair_sums(PairProfile profile, double support, const PairBlock& block) {
  static const PairSums run = build_of(available_simd_builds().back());
  run(profile, support, block);
}

float exp_nonpositive(float v) {
  using V = simd::Vec<float, 4>::V;
  return simd::exp_nonpositive<float, 4>(V{v, v, v, v})[0];
}

}  // namespace vitruvian::optim
