// The "did you mean" distance: insertions, deletions and substitutions cost 1 each.
#include <gtest/gtest.h>

#include "sa/common/edit_distance.hpp"

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(sa::edit_distance("", ""), 0u);
  EXPECT_EQ(sa::edit_distance("", "abc"), 3u);
  EXPECT_EQ(sa::edit_distance("abc", ""), 3u);
  EXPECT_EQ(sa::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(sa::edit_distance("sa/leader/joint_state", "sa/leader/joint_stat"), 1u);
  EXPECT_EQ(sa::edit_distance("sa/folower/ee_pose", "sa/follower/ee_pose"), 1u);
  EXPECT_EQ(sa::edit_distance("EePose", "EePose"), 0u);
  EXPECT_EQ(sa::edit_distance("ab", "ba"), 2u);  // no transpositions
}
