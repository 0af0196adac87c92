#include "optim/detail/pair_sums.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "optim/random.hpp"

namespace vitruvian::optim {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

TEST(PairSums, ExponentialAgreesWithTheLibraryToFloatPrecision) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const float v = -87.0f * static_cast<float>(i) / 200000.0f;
    const double ref = std::exp(double(v));
    worst = std::max(worst, std::abs(exp_nonpositive(v) - ref) / ref);
  }
  EXPECT_LT(worst, 3e-7);  // 2.5 float epsilons
  EXPECT_EQ(exp_nonpositive(0.0f), 1.0f);
  EXPECT_EQ(exp_nonpositive(-88.0f), 0.0f);  // below the normal floats: nothing
  EXPECT_EQ(exp_nonpositive(-1e30f), 0.0f);
  EXPECT_EQ(exp_nonpositive(-std::numeric_limits<float>::infinity()), 0.0f);
}

double plain_profile(PairProfile profile, double support, double r) {
  if (r > support) return 0.0;
  switch (profile) {
    case PairProfile::kGaussian:
      return std::exp(-0.5 * r);
    case PairProfile::kEpanechnikov:
      return r <= 1.0 ? 1.0 - r : 0.0;
    case PairProfile::kFlat:
      return 1.0;
  }
  return 0.0;
}

/// sums(f, i) = sum_j k(|x_i - p_j|^2) u(j, f), the plain way.
Eigen::MatrixXd reference(PairProfile profile, double support, const Eigen::MatrixXd& x,
                          const Eigen::MatrixXd& p, const Eigen::MatrixXd& u) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(u.cols(), x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index j = 0; j < p.rows(); ++j)
      s.col(i) += plain_profile(profile, support, (x.row(i) - p.row(j)).squaredNorm()) *
                  u.row(j).transpose();
  return s;
}

TEST(PairSums, EveryBuildAndProfileGivesThePlainSumsOverEveryShape) {
  constexpr double kAll = std::numeric_limits<double>::infinity();
  const std::array<std::pair<PairProfile, double>, 5> profiles{
      {{PairProfile::kGaussian, kAll},
       {PairProfile::kGaussian, 4.0},  // a truncated Gaussian
       {PairProfile::kEpanechnikov, 1.0},
       {PairProfile::kEpanechnikov, kAll},  // zero beyond 1 all the same
       {PairProfile::kFlat, 1.0}}};
  // Point counts around the loop's 8 lanes, weight columns around its 4
  // (registers) and 16 (vectors of columns), samples past its 64 at a time.
  for (const auto& [nx, np, nf, dims] : {std::array<int, 4>{1, 1, 1, 1},
                                         {7, 5, 3, 14},
                                         {8, 9, 15, 14},
                                         {13, 40, 17, 3},
                                         {64, 64, 4, 14}}) {
    Eigen::MatrixXd x(nx, dims), p(np, dims), u(np, nf);
    Rng rng(7, Purpose::kUser, static_cast<std::uint64_t>(nx), static_cast<std::uint64_t>(nf));
    // Spread so that every profile has pairs inside and outside its support.
    const double spread = 1.0 / std::sqrt(double(dims));
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = spread * rng.normal();
    for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = spread * rng.normal();
    for (Eigen::Index i = 0; i < u.size(); ++i) u.data()[i] = rng.uniform();
    FloatRows xt = FloatRows::Zero(dims, nx + 8);  // dimension-major, 8 spare columns
    xt.leftCols(nx) = x.transpose().cast<float>();
    const FloatRows pr = p.cast<float>();
    const RowMajor ur = u;
    for (const auto& [profile, support] : profiles) {
      const Eigen::MatrixXd ref = reference(profile, support, x, p, u);
      std::vector<RowMajor> results;
      for (SimdBuild build : available_simd_builds()) {
        RowMajor sums = RowMajor::Constant(nf, nx + 3, 1.0);  // adds to what is there
        add_pair_sums(build, profile, support,
                      {xt.data(), xt.cols(), nx, dims, pr.data(), np, ur.data(), nf, sums.data(),
                       sums.cols()});
        // Distances in floats: r within 1e-6, the profiles within 1e-5 relative.
        for (int f = 0; f < nf; ++f) {
          for (int i = 0; i < nx; ++i)
            EXPECT_NEAR(sums(f, i) - 1.0, ref(f, i), 1e-5 * (1.0 + ref(f, i)))
                << to_string(build) << " profile " << int(profile) << " nx " << nx << " f " << f;
          for (int i = nx; i < nx + 3; ++i) EXPECT_EQ(sums(f, i), 1.0) << "past the last point";
        }
        results.push_back(sums);
      }
      // The builds agree to float rounding (the AVX2 one fuses multiply-adds).
      for (const RowMajor& r : results)
        EXPECT_LT((r - results.front()).cwiseAbs().maxCoeff(),
                  1e-6 * results.front().cwiseAbs().maxCoeff());
    }
  }
}

TEST(PairSums, TheDefaultBuildIsTheFastestAvailable) {
  const std::vector<SimdBuild> builds = available_simd_builds();
  ASSERT_FALSE(builds.empty());
  EXPECT_EQ(builds.front(), SimdBuild::kPortable);
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) {
    EXPECT_EQ(builds.back(), SimdBuild::kAvx2);
  }
#endif
  const float x[9] = {0.5f}, p[1] = {0.0f};
  const double u[1] = {2.0};
  double s[1] = {0.0};
  add_pair_sums(PairProfile::kGaussian, std::numeric_limits<double>::infinity(),
                {x, 9, 1, 1, p, 1, u, 1, s, 1});
  EXPECT_NEAR(s[0], 2.0 * std::exp(-0.125), 1e-7);
}

}  // namespace
}  // namespace vitruvian::optim
