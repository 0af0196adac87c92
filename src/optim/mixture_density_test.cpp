#include "optim/mixture_density.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "optim/random.hpp"

namespace vitruvian::optim {
namespace {

StateMatrix random_states(int n, int dims, double spread, std::uint64_t seed) {
  StateMatrix s(n, dims);
  for (int i = 0; i < n; ++i) {
    Rng rng(seed, Purpose::kUser, 0, static_cast<std::uint64_t>(i));
    for (int j = 0; j < dims; ++j) s(i, j) = (i % 3) * 2.0 + spread * rng.normal();
  }
  return s;
}

/// The prior of mixture_density.hpp, pair by pair.
double brute_force(const DriftMixture& m, const Eigen::RowVectorXd& x, const StateMatrix& prev,
                   const Eigen::VectorXd& w) {
  double total = 0;
  for (Eigen::Index l = 0; l < prev.rows(); ++l) {
    double noise = 1, drifts = 0;
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      const double d = x[j] - prev(l, j);
      noise *= m.uniform_noise ? (std::abs(d) <= m.noise[j] ? 0.5 / m.noise[j] : 0.0)
                               : std::exp(-0.5 * d * d / (m.noise[j] * m.noise[j])) /
                                     (std::sqrt(2 * std::numbers::pi) * m.noise[j]);
    }
    for (const auto& drift : m.drifts) {
      double p = 1;
      for (Eigen::Index j = 0; j < x.size(); ++j) {
        const double z = (x[j] - prev(l, j) - drift.v[j]) / m.sigma[j];
        p *= std::exp(-0.5 * z * z) / (std::sqrt(2 * std::numbers::pi) * m.sigma[j]);
      }
      drifts += drift.share * p;
    }
    total += w[l] * (m.noise_share * noise + drifts);
  }
  return total;
}

void expect_brute_force(bool uniform) {
  const int dims = 4;
  DriftMixture m;
  m.uniform_noise = uniform;
  m.noise = Eigen::VectorXd::Constant(dims, 0.6);
  m.sigma = Eigen::VectorXd::Constant(dims, 0.3);
  m.noise_share = 0.4;
  // A short drift (shared exponentials) and a long one of some 30 sigma (summed on its own).
  m.drifts.push_back({0.35, Eigen::VectorXd::Constant(dims, 0.2)});
  Eigen::VectorXd far = Eigen::VectorXd::Zero(dims);
  far[1] = 9.0;
  m.drifts.push_back({0.25, far});
  const StateMatrix prev = random_states(150, dims, 0.4, 1);
  StateMatrix x = random_states(170, dims, 0.5, 2);
  for (Eigen::Index i = 0; i < x.rows(); i += 5) x(i, 1) += 9.0;  // some where the long drift leads
  const Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(prev.rows(), 1.0, 2.0) / 225.0;
  ThreadPool pool(2);
  Eigen::VectorXd out(x.rows());
  drift_mixture_density(m, x, prev, w, out, pool);
  double largest = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) largest = std::max(largest, out[i]);
  ASSERT_GT(largest, 0);
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    EXPECT_NEAR(out[i], brute_force(m, x.row(i), prev, w), 1e-5 * largest) << "state " << i;
}

TEST(DriftMixtureDensity, UniformNoiseAndDriftsMatchThePairByPairSum) { expect_brute_force(true); }

TEST(DriftMixtureDensity, GaussianNoiseAndDriftsMatchThePairByPairSum) {
  expect_brute_force(false);
}

TEST(DriftMixtureDensity, NoiseAloneWithoutDrifts) {
  DriftMixture m;
  m.noise = Eigen::VectorXd::Constant(2, 1.0);
  m.sigma = Eigen::VectorXd::Constant(2, 0.5);
  StateMatrix prev(1, 2), x(2, 2);
  prev << 0, 0;
  x << 0.5, -0.5, 1.5, 0;  // inside the unit box; outside it
  Eigen::VectorXd out(2);
  ThreadPool pool(1);
  drift_mixture_density(m, x, prev, Eigen::VectorXd::Ones(1), out, pool);
  EXPECT_DOUBLE_EQ(out[0], 0.25);  // 1 / (2 x 2)
  EXPECT_DOUBLE_EQ(out[1], 0.0);
}

}  // namespace
}  // namespace vitruvian::optim
