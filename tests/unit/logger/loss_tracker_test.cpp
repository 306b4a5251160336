#include "sa/logger/loss_tracker.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace sa::logger {
namespace {

TEST(SequenceTracker, CountsGapsPerWriterAfterItsFirstSample) {
  SequenceTracker t;
  // The first sample of a writer is its baseline: a logger started late loses nothing.
  EXPECT_EQ(t.observe(1, "a", 100), 0u);
  EXPECT_EQ(t.observe(1, "a", 101), 0u);
  EXPECT_EQ(t.observe(1, "a", 105), 3u);  // 102, 103, 104
  EXPECT_EQ(t.lost(), 3u);
  // A second writer interleaved: its own baseline and gaps.
  EXPECT_EQ(t.observe(2, "b", 1), 0u);
  EXPECT_EQ(t.observe(1, "a", 106), 0u);
  EXPECT_EQ(t.observe(2, "b", 3), 1u);
  EXPECT_EQ(t.lost(), 4u);
  EXPECT_EQ(t.writers(), 2u);
  EXPECT_EQ(t.worst_source(), "a");
}

TEST(SequenceTracker, RestartedWriterIsNotLossButOutOfOrder) {
  SequenceTracker t;
  t.observe(7, "x", 50);
  EXPECT_EQ(t.observe(7, "x", 1), 0u);  // same handle going back: counted, not lost
  EXPECT_EQ(t.out_of_order(), 1u);
  EXPECT_EQ(t.observe(7, "x", 2), 0u);
  EXPECT_EQ(t.lost(), 0u);
  // A restarted process has a new publication handle: a fresh baseline.
  EXPECT_EQ(t.observe(8, "x", 1), 0u);
  EXPECT_EQ(t.lost(), 0u);
}

TEST(SequenceTracker, RandomDropsAreCountedExactly) {
  std::mt19937 rng(11);
  SequenceTracker t;
  uint64_t dropped = 0;
  bool first = true;
  for (uint64_t s = 1; s <= 20000; ++s) {
    const bool drop = !first && rng() % 17 == 0 && s != 20000;
    if (drop) {
      ++dropped;
      continue;
    }
    t.observe(3, "w", s);
    first = false;
  }
  EXPECT_EQ(t.lost(), dropped);
}

TEST(ImageLossTracker, MatchedImagesAndInfosLoseNothing) {
  ImageLossTracker t;
  for (int64_t k = 0; k < 100; ++k) {
    t.on_image(k * 33);
    t.on_info(k * 33, 0);
  }
  t.finish();
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.matched(), 100u);
}

TEST(ImageLossTracker, InfoBeforeItsImageStillMatches) {
  // Two readers taken one after the other: an info may be seen before its image.
  ImageLossTracker t;
  for (int64_t k = 0; k < 50; ++k) {
    t.on_info(k, 0);
    t.on_image(k);
  }
  t.finish();
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.matched(), 50u);
}

TEST(ImageLossTracker, LostImagesAreCountedWhateverHappenedToTheirInfo) {
  // Frames 0..99. Images of frames in `lost_images` never arrive; infos of frames in
  // `lost_infos` never arrive (the info tracker reports them as a gap at the next info).
  const std::set<int> lost_images = {5, 6, 40, 41, 42, 77, 99};
  const std::set<int> lost_infos = {6, 20, 41, 60, 61};
  ImageLossTracker t;
  uint64_t gap = 0;
  for (int k = 0; k < 100; ++k) {
    if (!lost_images.count(k)) t.on_image(k * 1000);
    if (lost_infos.count(k)) {
      ++gap;
      continue;
    }
    t.on_info(k * 1000, gap);
    gap = 0;
  }
  t.finish();
  EXPECT_EQ(t.lost(), lost_images.size());
}

TEST(ImageLossTracker, ImagesBeforeTheFirstInfoAreTheBaseline) {
  ImageLossTracker t;
  t.on_image(1);
  t.on_image(2);  // the info reader matched later
  t.on_info(3, 0);
  t.on_image(3);
  t.finish();
  EXPECT_EQ(t.lost(), 0u);
}

}  // namespace
}  // namespace sa::logger
