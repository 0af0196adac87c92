#include "optim/resampling.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace vitruvian::optim {
namespace {

std::vector<int> counts(const std::vector<int>& idx, int n) {
  std::vector<int> c(static_cast<std::size_t>(n), 0);
  for (int i : idx) ++c[static_cast<std::size_t>(i)];
  return c;
}

TEST(Resampling, EverySchemeFollowsTheWeights) {
  Eigen::VectorXd w(5);
  w << 0.1, 0.0, 0.4, 0.2, 0.3;
  for (auto s : {ResamplingScheme::kMultinomial, ResamplingScheme::kSystematic,
                 ResamplingScheme::kStratified, ResamplingScheme::kResidual}) {
    Rng rng(4, 1);
    const int m = 100000;
    const auto idx = resample(w, m, s, rng);
    ASSERT_EQ(static_cast<int>(idx.size()), m);
    const auto c = counts(idx, 5);
    EXPECT_EQ(c[1], 0) << to_string(s);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(c[i] / double(m), w[i], 0.006) << to_string(s);
  }
}

TEST(Resampling, SystematicAndResidualGiveFloorOrCeilingOfTheExpectedCount) {
  // Stochastic universal sampling (Fig. 3.11) never strays further than one.
  for (int trial = 0; trial < 200; ++trial) {
    Rng wr(trial, 2);
    Eigen::VectorXd w(9);
    for (int i = 0; i < 9; ++i) w[i] = wr.uniform() * (i % 3 == 0 ? 5.0 : 1.0);
    const int m = 13;
    for (auto s : {ResamplingScheme::kSystematic, ResamplingScheme::kResidual}) {
      Rng rng(trial, 3);
      const auto c = counts(resample(w, m, s, rng), 9);
      for (int i = 0; i < 9; ++i) {
        const double expected = m * w[i] / w.sum();
        if (s == ResamplingScheme::kSystematic) {
          EXPECT_TRUE(c[i] == std::floor(expected) || c[i] == std::ceil(expected))
              << "trial " << trial << " i " << i << " count " << c[i] << " expected " << expected;
        } else {
          EXPECT_GE(c[i], std::floor(expected));  // residual: at least the floor
        }
      }
    }
  }
}

TEST(Resampling, SchemeNamesRoundTrip) {
  for (auto s : {ResamplingScheme::kMultinomial, ResamplingScheme::kSystematic,
                 ResamplingScheme::kStratified, ResamplingScheme::kResidual})
    EXPECT_EQ(parse_resampling_scheme(to_string(s), "resampling"), s) << to_string(s);
  try {
    parse_resampling_scheme("none", "filter.resampling");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "filter.resampling");
    EXPECT_STREQ(e.what(),
                 "option 'filter.resampling': unknown resampling scheme 'none' "
                 "(multinomial, systematic, stratified, residual)");
  }
}

TEST(Resampling, EffectiveSampleSizeAndNormalisation) {
  EXPECT_NEAR(effective_sample_size(Eigen::VectorXd::Constant(10, 0.1)), 10.0, 1e-12);
  Eigen::VectorXd peaked = Eigen::VectorXd::Zero(10);
  peaked[3] = 1.0;
  EXPECT_NEAR(effective_sample_size(peaked), 1.0, 1e-12);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  EXPECT_FALSE(normalize_weights(z));
  EXPECT_NEAR(z.sum(), 1.0, 1e-12);
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(3);
  Rng rng(1, 1);
  EXPECT_THROW(resample(bad, 3, ResamplingScheme::kSystematic, rng), std::invalid_argument);
}

}  // namespace
}  // namespace vitruvian::optim
