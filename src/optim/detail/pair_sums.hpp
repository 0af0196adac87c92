// Internal to optim (its mean shift, kernel densities and optim/mixture_density.hpp);
// other modules use those.
// Kernel pair sums, the inner loop of the kernel particle filter (thesis
// 3.3.2): its prior (Eq. 3.31), the mean shift (Eq. 3.28) and the kernel
// densities (Eq. 3.26, 3.30) all sum a kernel profile over pairs of points
// and samples, with one or several weights per sample:
//
//   sums(f, i) += sum_j k(|x_i - p_j|^2) u(j, f)
//
// for a block of points x and a block of samples p, both already in units of
// the kernel's bandwidth. The profiles are those of optim/kernels.hpp: the
// Gaussian's exp(-r / 2) (its exponential a polynomial evaluated on whole
// vectors of pairs), the Epanechnikov's 1 - r and the flat one, each zero
// beyond a support.
//
// Distances and profiles are single precision, weights and sums double: the
// points are centred and in bandwidth units, where float's 24 bits put r
// within 1e-6 of its value and the profile within 1e-5 relative (the
// densities weigh particles; the mean shift's positions are sums of the
// double weights), and 8 pairs go through one AVX register instead of two.
// The Gaussian is 0 below exp(-87) (r > 174), far below the exp(-30) beyond
// which the callers skip whole blocks of pairs. On x86-64 processors with
// AVX2 and FMA a build of the loop for 256-bit vectors with fused
// multiply-adds is chosen at run time; the default build keeps to the x86-64
// baseline (SSE2) or the target's own vectors. The two agree to rounding.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace vitruvian::optim {

/// Row-major, the layout of the pair sums' weights and sums.
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Row-major floats, the layout of the pair sums' points and samples.
using FloatRows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

enum class PairProfile {
  kGaussian,      ///< exp(-r / 2)
  kEpanechnikov,  ///< 1 - r (zero beyond r = 1)
  kFlat,          ///< 1
};

/// The points the loop reads at a time.
constexpr int kPairLanes = 8;

/// The operands: points dimension-major, `x_t[d * ld_x + i]`, readable up to
/// column nx + kPairLanes - 1 of each dimension (the loop drops the extra
/// columns' sums; dimension_major() makes such a copy); samples
/// `p[j * dims + d]` (sample_rows()) and weights `u[j * nf + f]` row-major;
/// sums `sums[f * ld_sums + i]`.
struct PairBlock {
  const float* x_t;
  Eigen::Index ld_x, nx, dims;
  const float* p;
  Eigen::Index np;
  const double* u;
  Eigen::Index nf;
  double* sums;
  Eigen::Index ld_sums;
};

/// The points (one per row) dimension-major in floats with kPairLanes zero
/// columns after the last point: the `x_t` of a PairBlock, `ld_x` its cols().
FloatRows dimension_major(const Eigen::Ref<const RowMajorMatrix>& points);
/// The samples (one per row) in floats: the `p` of a PairBlock.
FloatRows sample_rows(const Eigen::Ref<const RowMajorMatrix>& samples);

/// Adds k(r) u over the pairs with r = |x_i - p_j|^2 <= support.
void add_pair_sums(PairProfile profile, double support, const PairBlock& block);

/// exp(v) for v <= 0 by the loop's polynomial (0 below -87), for tests.
float exp_nonpositive(float v);

/// The builds of the loop: the portable one and, where the processor has it,
/// the AVX2 + FMA one; add_pair_sums runs the last of them.
enum class SimdBuild { kPortable, kAvx2 };
std::vector<SimdBuild> available_simd_builds();
const char* to_string(SimdBuild build);
/// add_pair_sums with a given build (one of available_simd_builds()).
void add_pair_sums(SimdBuild build, PairProfile profile, double support, const PairBlock& block);

}  // namespace vitruvian::optim
