#include "optim/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace vitruvian::optim {
namespace {

TEST(Philox, KnownAnswerOfRandom123) {
  // Random123 kat_vectors: philox4x32 10, zero counter and key.
  const auto out = philox4x32_10({0, 0, 0, 0}, {0, 0});
  EXPECT_EQ(out[0], 0x6627e8d5u);
  EXPECT_EQ(out[1], 0xe169c58du);
  EXPECT_EQ(out[2], 0xbc57ac4cu);
  EXPECT_EQ(out[3], 0x9b00dbd8u);
}

TEST(Rng, SameStreamSameNumbersOtherStreamOthers) {
  Rng a(42, Purpose::kPredict, 7, 3), b(42, Purpose::kPredict, 7, 3);
  Rng c(42, Purpose::kPredict, 7, 4), d(42, Purpose::kSelect, 7, 3), e(43, Purpose::kPredict, 7, 3);
  std::set<std::uint32_t> firsts;
  for (int i = 0; i < 100; ++i) {
    const auto va = a(), vb = b();
    EXPECT_EQ(va, vb);
  }
  firsts.insert(Rng(42, Purpose::kPredict, 7, 3)());
  firsts.insert(c());
  firsts.insert(d());
  firsts.insert(e());
  EXPECT_EQ(firsts.size(), 4u);
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(1, 99);
  const int n = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    su2 += u * u;
    const double z = rng.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(su2 / n - 0.25, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.015);
}

TEST(Rng, BelowStaysInRange) {
  Rng rng(5, 1);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) ++counts[rng.below(7)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace vitruvian::optim
