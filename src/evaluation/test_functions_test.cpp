#include "evaluation/detail/test_functions.hpp"

#include <gtest/gtest.h>

namespace vitruvian::evaluation {
namespace {

TEST(Levy5, GlobalMaximumOfTheScaledFunctionIsWhereTheThesisSays) {
  // Fine grid search over [-2, 2]^2.
  double best = -1e9, bx = 0, by = 0;
  for (int i = 0; i <= 4000; ++i)
    for (int j = 0; j <= 4000; j += 1) {
      const double x = -2 + 4.0 * i / 4000, y = -2 + 4.0 * j / 4000;
      const double v = levy5_scaled(x, y);
      if (v > best) best = v, bx = x, by = y;
    }
  EXPECT_NEAR(best, kLevy5Maximum, 0.01);
  EXPECT_NEAR(bx, -1.31, 0.01);
  EXPECT_NEAR(by, -1.42, 0.01);
}

TEST(GaussianMixture, ComponentsAreSeparatedAndSampled) {
  const auto m = GaussianMixture::random(6, 5, 10.0, 8.0, 3);
  ASSERT_EQ(m.means.size(), 5u);
  for (std::size_t a = 0; a < 5; ++a)
    for (std::size_t b = a + 1; b < 5; ++b) EXPECT_GE((m.means[a] - m.means[b]).norm(), 8.0);
  const auto s = m.sample(1000, 1);
  EXPECT_EQ(s.rows(), 1000);
}

TEST(MultimodalTrack, TheTruthIsTheHighestPeak) {
  MultimodalTrack p(14, 2);
  optim::StateMatrix x(3, 14);
  x.row(0) = p.truth(10).transpose();
  x.row(1) = (p.truth(10) + p.false_peak_offsets[0]).transpose();
  x.row(2) = (p.truth(10) + p.false_peak_offsets[1]).transpose();
  Eigen::VectorXd v(3);
  p.likelihood(10, x, v);
  EXPECT_GT(v[0], v[1]);
  EXPECT_GT(v[1], v[2]);
  EXPECT_NEAR(v[1], 0.7, 0.05);
}

}  // namespace
}  // namespace vitruvian::evaluation
