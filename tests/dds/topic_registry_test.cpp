#include "sa/dds/topic_registry.hpp"

#include <set>

#include <gtest/gtest.h>

TEST(TopicRegistry, NamesAreUniqueLowerCaseAndSlashSeparated) {
  std::set<std::string> seen;
  for (const auto& t : sa::dds::all_topics()) {
    EXPECT_TRUE(seen.insert(std::string(t.pattern)).second) << t.pattern;
    EXPECT_EQ(t.pattern.substr(0, 3), "sa/") << t.pattern;
    for (char c : t.pattern) {
      EXPECT_TRUE(std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) ||
                  c == '/' || c == '_' || c == '{' || c == '}')
          << t.pattern;
    }
    EXPECT_FALSE(t.type_name.empty());
  }
}

TEST(TopicRegistry, FindsConcreteAndTemplatedNames) {
  const auto* w = sa::dds::find_topic("sa/follower/ee_wrench");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->type_name, "sa::msg::Wrench");
  EXPECT_EQ(w->qos, sa::dds::QosProfile::control);
  const auto* img = sa::dds::find_topic("sa/camera/left/image");
  ASSERT_NE(img, nullptr);
  EXPECT_EQ(img->type_name, "foxglove::CompressedImage");
  EXPECT_EQ(*sa::dds::template_argument(*img, "sa/camera/left/image"), "left");
  EXPECT_EQ(sa::dds::find_topic("sa/camera//image"), nullptr);
  EXPECT_EQ(sa::dds::find_topic("sa/nope"), nullptr);
  EXPECT_EQ(sa::dds::topics::camera_image("right").name, "sa/camera/right/image");
}

TEST(TopicRegistry, NearMatchesSuggestTheIntendedTopic) {
  auto near = sa::dds::near_topic_names("sa/follower/ee_wrnch", 1);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0], "sa/follower/ee_wrench");
}
