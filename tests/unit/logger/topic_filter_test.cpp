#include "sa/logger/topic_filter.hpp"

#include <gtest/gtest.h>

namespace sa::logger {
namespace {

TEST(GlobMatch, ExactNamesAndSingleLevelStars) {
  EXPECT_TRUE(glob_match("sa/event", "sa/event"));
  EXPECT_FALSE(glob_match("sa/event", "sa/events"));
  EXPECT_FALSE(glob_match("sa/event", "sa/even"));
  EXPECT_TRUE(glob_match("sa/follower/*", "sa/follower/joint_state"));
  EXPECT_FALSE(glob_match("sa/follower/*", "sa/follower"));
  // '*' stops at '/': it does not reach into deeper levels.
  EXPECT_FALSE(glob_match("sa/*", "sa/camera/left/image"));
  EXPECT_TRUE(glob_match("sa/camera/*/image", "sa/camera/left/image"));
  EXPECT_FALSE(glob_match("sa/camera/*/image", "sa/camera/left/frame_info"));
  EXPECT_TRUE(glob_match("sa/*/joint_state", "sa/leader/joint_state"));
  EXPECT_TRUE(glob_match("sa/follower/ee_*", "sa/follower/ee_wrench"));
  EXPECT_TRUE(glob_match("sa/follower/ee_*", "sa/follower/ee_"));
}

TEST(GlobMatch, DoubleStarCrossesLevels) {
  EXPECT_TRUE(glob_match("**", "sa/camera/left/image"));
  EXPECT_TRUE(glob_match("sa/**", "sa/event"));
  EXPECT_TRUE(glob_match("sa/**", "sa/camera/left/image"));
  EXPECT_TRUE(glob_match("sa/**/image", "sa/camera/left/image"));
  EXPECT_TRUE(glob_match("sa/**/event", "sa/event"));  // "**/" also matches zero levels
  EXPECT_FALSE(glob_match("sa/**/image", "sa/camera/left/info"));
  EXPECT_FALSE(glob_match("other/**", "sa/event"));
}

TEST(GlobMatch, QuestionMarkIsOneCharacterButNotASlash) {
  EXPECT_TRUE(glob_match("sa/tas?", "sa/task"));
  EXPECT_FALSE(glob_match("sa/tas?", "sa/tas"));
  EXPECT_FALSE(glob_match("sa?event", "sa/event"));
}

TEST(TopicFilter, ExcludeWinsAndEmptyIncludeMeansAll) {
  TopicFilter all;
  EXPECT_TRUE(all.matches("sa/anything"));
  TopicFilter f({"sa/follower/*", "sa/camera/**"}, {"sa/camera/*/image", "sa/follower/tdpa"});
  EXPECT_TRUE(f.matches("sa/follower/joint_state"));
  EXPECT_FALSE(f.matches("sa/follower/tdpa"));
  EXPECT_TRUE(f.matches("sa/camera/left/frame_info"));
  EXPECT_FALSE(f.matches("sa/camera/left/image"));
  EXPECT_FALSE(f.matches("sa/leader/joint_state"));
  TopicFilter only_exclude({}, {"sa/status"});
  EXPECT_TRUE(only_exclude.matches("sa/event"));
  EXPECT_FALSE(only_exclude.matches("sa/status"));
}

TEST(SplitList, TrimsAndDropsEmptyItems) {
  EXPECT_EQ(split_list("a, b ,c,,"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(split_list("").empty());
  EXPECT_EQ(split_list("sa/event"), (std::vector<std::string>{"sa/event"}));
}

}  // namespace
}  // namespace sa::logger
