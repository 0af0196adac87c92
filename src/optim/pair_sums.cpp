#include "optim/pair_sums.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "core/cpu.hpp"
#include "core/vector_math.hpp"

// The 256-bit vectors pass between always-inlined helpers only, inside the
// AVX2 build: no call crosses the ABI GCC warns about.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace vitruvian::optim {

namespace {

// W doubles per vector (4: one AVX register, or two SSE2/NEON ones; 2: one
// SSE2/NEON register).
template <int W>
struct Vec {
  using D = typename simd::Vec<double, W>::V;
  using I = typename simd::Vec<double, W>::I;
};

template <typename V>
inline __attribute__((always_inline)) V load(const double* p) {
  return simd::load<V>(p);
}

template <PairProfile P, typename V, typename VI>
inline __attribute__((always_inline)) V profile(const V& r, double support) {
  const V zero{};
  const VI inside = r <= zero + support;
  if constexpr (P == PairProfile::kGaussian) {
    return inside ? simd::exp_nonpositive<double, sizeof(V) / 8>(r * -0.5) : zero;
  } else if constexpr (P == PairProfile::kEpanechnikov) {
    return inside ? 1.0 - r : zero;
  } else {
    return inside ? zero + 1.0 : zero;
  }
}

// The profile k(|x_i - p_j|^2) of 8 points (i0 .. i0 + 7) and sample j, as
// two vectors of W = 4 or four of W = 2.
template <int W, PairProfile P, int kVectors>
inline __attribute__((always_inline)) void profiles(const PairBlock& b, Eigen::Index i0,
                                                    Eigen::Index j, double support,
                                                    typename Vec<W>::D (&k)[kVectors]) {
  using V = typename Vec<W>::D;
  const double* pj = b.p + j * b.dims;
  V r[kVectors] = {};
  for (Eigen::Index d = 0; d < b.dims; ++d) {
    const double c = pj[d];
    const double* row = b.x_t + d * b.ld_x + i0;
    for (int v = 0; v < kVectors; ++v) {
      const V t = load<V>(row + v * W) - c;
      r[v] += t * t;
    }
  }
  for (int v = 0; v < kVectors; ++v) k[v] = profile<P, V, typename Vec<W>::I>(r[v], support);
}

// NC (1 .. 4, a constant, so that the sums stay in registers) weight columns
// from f0 on (the prior's drifts, a density): 8 points per pass.
template <int W, PairProfile P, int NC>
inline __attribute__((always_inline)) void pair_sums_columns(double support, const PairBlock& b,
                                                             Eigen::Index f0) {
  using V = typename Vec<W>::D;
  constexpr int kLanes = kPairLanes, kVectors = kLanes / W;
  for (Eigen::Index i0 = 0; i0 < b.nx; i0 += kLanes) {
    V acc[NC][kVectors] = {};
    for (Eigen::Index j = 0; j < b.np; ++j) {
      V k[kVectors];
      profiles<W, P, kVectors>(b, i0, j, support, k);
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
template <int W, PairProfile P>
inline __attribute__((always_inline)) void pair_sums_few(double support, const PairBlock& b) {
  for (Eigen::Index f0 = 0; f0 < b.nf; f0 += 4) {
    switch (std::min<Eigen::Index>(4, b.nf - f0)) {
      case 1:
        pair_sums_columns<W, P, 1>(support, b, f0);
        break;
      case 2:
        pair_sums_columns<W, P, 2>(support, b, f0);
        break;
      case 3:
        pair_sums_columns<W, P, 3>(support, b, f0);
        break;
      default:
        pair_sums_columns<W, P, 4>(support, b, f0);
        break;
    }
  }
}

// sums(f0 + c, i0 + l) over the profiles k of nj samples for lanes l < lanes,
// two points at a time, NV whole vectors of columns (a constant, so that the
// sums stay in registers) and the rest of the nc columns one by one.
template <int W, int NV, int kVectors>
inline __attribute__((always_inline)) void accumulate_columns(
    const PairBlock& b, const typename Vec<W>::D (*k)[kVectors], Eigen::Index j0, Eigen::Index nj,
    Eigen::Index i0, Eigen::Index lanes, Eigen::Index f0, Eigen::Index nc) {
  using V = typename Vec<W>::D;
  for (Eigen::Index l = 0; l < lanes; l += 2) {
    V acc[2][NV > 0 ? NV : 1] = {};
    double rest[2][W] = {};
    for (Eigen::Index j = 0; j < nj; ++j) {
      const double* uj = b.u + (j0 + j) * b.nf + f0;
      const double ka = k[j][l / W][l % W], kb = k[j][(l + 1) / W][(l + 1) % W];
      for (int c = 0; c < NV; ++c) {
        const V u = load<V>(uj + c * W);
        acc[0][c] += ka * u;
        acc[1][c] += kb * u;
      }
      for (Eigen::Index c = NV * W; c < nc; ++c) {
        rest[0][c - NV * W] += ka * uj[c];
        rest[1][c - NV * W] += kb * uj[c];
      }
    }
    for (int q = 0; q < 2 && l + q < lanes; ++q) {
      double* s = b.sums + f0 * b.ld_sums + i0 + l + q;
      for (int c = 0; c < NV; ++c)
        for (int w = 0; w < W; ++w) s[(c * W + w) * b.ld_sums] += acc[q][c][w];
      for (Eigen::Index c = NV * W; c < nc; ++c) s[c * b.ld_sums] += rest[q][c - NV * W];
    }
  }
}

// Many weight columns (the mean shift's numerators and denominator): the
// profiles of 8 points and up to 64 samples first, then for two points at a
// time the columns as vectors, each sample's weight row loaded once for both
// (the columns' sums of 8 points would not fit in the registers).
template <int W, PairProfile P>
inline __attribute__((always_inline)) void pair_sums_many(double support, const PairBlock& b) {
  using V = typename Vec<W>::D;
  constexpr int kLanes = kPairLanes, kVectors = kLanes / W, kSamples = 64, kColumns = 16;
  V k[kSamples][kVectors];
  for (Eigen::Index f0 = 0; f0 < b.nf; f0 += kColumns) {
    const Eigen::Index nc = std::min<Eigen::Index>(kColumns, b.nf - f0);
    for (Eigen::Index i0 = 0; i0 < b.nx; i0 += kLanes) {
      const Eigen::Index lanes = std::min<Eigen::Index>(kLanes, b.nx - i0);
      for (Eigen::Index j0 = 0; j0 < b.np; j0 += kSamples) {
        const Eigen::Index nj = std::min<Eigen::Index>(kSamples, b.np - j0);
        for (Eigen::Index j = 0; j < nj; ++j)
          profiles<W, P, kVectors>(b, i0, j0 + j, support, k[j]);
          // Whole vectors of columns, 0 .. 16 / W, as a constant (no lambda
          // here: it would leave the AVX2 build's target).
#define VITRUVIAN_COLUMNS(n)                                           \
  accumulate_columns<W, n, kVectors>(b, k, j0, nj, i0, lanes, f0, nc); \
  break
        switch (nc / W) {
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
            VITRUVIAN_COLUMNS(kColumns / W);
        }
#undef VITRUVIAN_COLUMNS
      }
    }
  }
}

template <int W, PairProfile P>
inline __attribute__((always_inline)) void pair_sums(double support, const PairBlock& b) {
  if (b.nf <= 4)
    pair_sums_few<W, P>(support, b);
  else
    pair_sums_many<W, P>(support, b);
}

template <int W>
inline __attribute__((always_inline)) void dispatch(PairProfile profile, double support,
                                                    const PairBlock& b) {
  switch (profile) {
    case PairProfile::kGaussian:
      return pair_sums<W, PairProfile::kGaussian>(support, b);
    case PairProfile::kEpanechnikov:  // 1 - r is a density up to r = 1
      return pair_sums<W, PairProfile::kEpanechnikov>(std::min(support, 1.0), b);
    case PairProfile::kFlat:
      return pair_sums<W, PairProfile::kFlat>(support, b);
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

RowMajorMatrix dimension_major(const Eigen::Ref<const RowMajorMatrix>& points) {
  RowMajorMatrix x_t = RowMajorMatrix::Zero(points.cols(), points.rows() + kPairLanes);
  x_t.leftCols(points.rows()) = points.transpose();
  return x_t;
}

std::vector<SimdBuild> available_simd_builds() {
  std::vector<SimdBuild> builds{SimdBuild::kPortable};
  if (cpu_has_avx2_fma()) builds.push_back(SimdBuild::kAvx2);
  return builds;
}

const char* to_string(SimdBuild build) { return build == SimdBuild::kAvx2 ? "avx2" : "portable"; }

void add_pair_sums(SimdBuild build, PairProfile profile, double support, const PairBlock& block) {
  build_of(build)(profile, support, block);
}

void add_pair_sums(PairProfile profile, double support, const PairBlock& block) {
  static const PairSums run = build_of(available_simd_builds().back());
  run(profile, support, block);
}

double exp_nonpositive(double v) {
  using V = Vec<2>::D;
  return simd::exp_nonpositive<double, 2>(V{v, v})[0];
}

}  // namespace vitruvian::optim
