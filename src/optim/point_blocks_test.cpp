#include "optim/detail/point_blocks.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "optim/random.hpp"

namespace vitruvian::optim {
namespace {

StateMatrix clustered_points(int n, int dims, std::uint64_t seed) {
  // Four tight clusters far apart, as a particle set after mean shift.
  StateMatrix p(n, dims);
  for (int i = 0; i < n; ++i) {
    Rng rng(seed, Purpose::kUser, 0, static_cast<std::uint64_t>(i));
    const double centre = 10.0 * (i % 4);
    for (int j = 0; j < dims; ++j) p(i, j) = centre + (j == 0 ? 0.0 : j) + rng.normal() * 0.3;
  }
  return p;
}

TEST(PointBlocks, EveryPointOnceInABlockWhoseBoxHoldsIt) {
  const StateMatrix p = clustered_points(203, 5, 1);
  const PointBlocks blocks(p, Eigen::VectorXd::Constant(5, 0.5), 16);
  std::vector<int> seen(203, 0);
  ASSERT_GE(blocks.count(), 203 / 16);
  EXPECT_EQ(blocks.begin(0), 0);
  EXPECT_EQ(blocks.end(blocks.count() - 1), 203);
  for (Eigen::Index b = 0; b < blocks.count(); ++b) {
    EXPECT_GT(blocks.end(b), blocks.begin(b));
    EXPECT_LE(blocks.end(b) - blocks.begin(b), 16);
    for (Eigen::Index r = blocks.begin(b); r < blocks.end(b); ++r) {
      ++seen[static_cast<std::size_t>(blocks.index(r))];
      EXPECT_EQ(blocks.points().row(r), p.row(blocks.index(r)));
      EXPECT_TRUE((blocks.points().row(r).array() >= blocks.lower(b).array()).all());
      EXPECT_TRUE((blocks.points().row(r).array() <= blocks.upper(b).array()).all());
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  // Median splits keep a cluster's points together: no block spans two
  // clusters (10 apart in every dimension).
  for (Eigen::Index b = 0; b < blocks.count(); ++b)
    EXPECT_LT(blocks.upper(b)[0] - blocks.lower(b)[0], 5.0) << b;
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(203, 0, 202);
  const Eigen::VectorXd r = blocks.reorder(v);
  for (Eigen::Index i = 0; i < r.size(); ++i) EXPECT_EQ(r[i], double(blocks.index(i)));
}

TEST(PointBlocks, BoxGapIsALowerBoundOfEveryPairsDistance) {
  const StateMatrix a = clustered_points(64, 3, 2), b = clustered_points(64, 3, 3);
  const PointBlocks ba(a, {}, 8), bb(b, {}, 8);
  const Eigen::Vector3d shift(0.7, -1.0, 0.2), scale(0.5, 1.0, 2.0);
  bool some_positive = false;
  for (Eigen::Index s = 0; s < ba.count(); ++s)
    for (Eigen::Index t = 0; t < bb.count(); ++t) {
      const double gap =
          box_gap_squared(ba.lower(s), ba.upper(s), bb.lower(t), bb.upper(t), shift, scale);
      some_positive = some_positive || gap > 0;
      double nearest = 1e300;
      for (Eigen::Index i = ba.begin(s); i < ba.end(s); ++i)
        for (Eigen::Index k = bb.begin(t); k < bb.end(t); ++k) {
          const Eigen::RowVector3d d = ba.points().row(i) - bb.points().row(k) - shift.transpose();
          nearest = std::min(nearest, d.cwiseQuotient(scale.transpose()).squaredNorm());
        }
      EXPECT_LE(gap, nearest + 1e-12);
    }
  EXPECT_TRUE(some_positive);
}

TEST(PointBlocks, BoxSumsEqualTheSumOverEveryPair) {
  // Clusters far apart (blocks apart), tight ones inside a wide box (blocks
  // counted whole) and the pairs in between (tested one by one).
  const StateMatrix x = clustered_points(300, 4, 4), p = clustered_points(250, 4, 5);
  Eigen::VectorXd w(250);
  for (int i = 0; i < 250; ++i) w[i] = 1.0 + i % 5;
  ThreadPool pool(2);
  for (double half : {0.4, 2.5}) {
    const Eigen::VectorXd h = Eigen::VectorXd::Constant(4, half);
    const PointBlocks xb(x, h, 16), pb(p, h, 16);
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(300);
    add_box_sums(xb, pb, pb.reorder(w), h, acc, pool);
    double total = 0.0;
    for (Eigen::Index r = 0; r < 300; ++r) {
      double ref = 0.0;
      for (int l = 0; l < 250; ++l)
        if (((x.row(xb.index(r)) - p.row(l)).array().abs() <= half).all()) ref += w[l];
      EXPECT_DOUBLE_EQ(acc[r], ref) << r << " half " << half;
      total += ref;
    }
    EXPECT_GT(total, 0.0);
  }
}

}  // namespace
}  // namespace vitruvian::optim
