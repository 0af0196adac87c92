#include "optim/types.hpp"

#include <gtest/gtest.h>

namespace vitruvian::optim {
namespace {

TEST(DistinctRows, GroupsEqualRowsInTheOrderTheyFirstOccur) {
  StateMatrix s(6, 3);
  s << 1, 2, 3,                  //
      4, 5, 6,                   //
      1, 2, 3,                   //
      1, 2, 3.0000000000000004,  // one bit apart: another state
      4, 5, 6,                   //
      7, 8, 9;
  const DistinctRows d = distinct_rows(s);
  EXPECT_EQ(d.count(), 4);
  EXPECT_EQ(d.first, (std::vector<Eigen::Index>{0, 1, 3, 5}));
  EXPECT_EQ(d.group, (std::vector<Eigen::Index>{0, 1, 0, 2, 1, 3}));
  const StateMatrix g = gather_rows(s, d.first);
  ASSERT_EQ(g.rows(), 4);
  for (Eigen::Index r = 0; r < s.rows(); ++r)
    EXPECT_EQ(s.row(r), g.row(d.group[static_cast<std::size_t>(r)]));
}

TEST(DistinctRows, AnEmptyBatchHasNoGroups) {
  const DistinctRows d = distinct_rows(StateMatrix(0, 4));
  EXPECT_EQ(d.count(), 0);
  EXPECT_TRUE(d.group.empty());
}

}  // namespace
}  // namespace vitruvian::optim
