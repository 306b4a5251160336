// The files source: playback rate and order, looping, bad files skipped and counted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sa/camera_relay/frame_source.hpp"
#include "sa/camera_relay/image_io.hpp"
#include "sa/common/error.hpp"
#include "sa/common/time.hpp"

namespace {

using namespace sa::camera_relay;
namespace fs = std::filesystem;

std::string fresh_dir(const std::string& tag) {
  const fs::path p = fs::path(::testing::TempDir()) / ("sa_files_source_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

RgbImage solid(int w, int h, Rgb c) {
  RgbImage im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = im.row(y) + 3 * x;
      p[0] = c.r;
      p[1] = c.g;
      p[2] = c.b;
    }
  }
  return im;
}

void write_jpeg(const std::string& path, const RgbImage& im) {
  JpegEncoder enc(90, im.width, im.height);
  std::span<const uint8_t> b;
  ASSERT_TRUE(enc.encode_rgb(im.pixels.data(), im.width, im.height, b));
  write_bytes(path, b.data(), b.size());
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Colour of a frame's centre pixel, matched against the palette (JPEG is lossy).
int palette_index(const Frame& f, const std::vector<Rgb>& palette) {
  const uint8_t* p = f.data + 3 * (static_cast<size_t>(f.height / 2) * f.width + f.width / 2);
  for (size_t i = 0; i < palette.size(); ++i) {
    if (std::abs(p[0] - palette[i].r) < 12 && std::abs(p[1] - palette[i].g) < 12 && std::abs(p[2] - palette[i].b) < 12) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

const std::vector<Rgb> kPalette = {{220, 30, 30}, {30, 200, 30}, {30, 30, 220}, {220, 220, 30}, {30, 220, 220}};

TEST(FilesSource, PlaysAFolderInNameOrderAtTheConfiguredRateAndSkipsBadFiles) {
  const std::string dir = fresh_dir("play");
  write_jpeg(dir + "/frame_000.jpg", solid(64, 48, kPalette[0]));
  write_jpeg(dir + "/frame_001.jpg", solid(64, 48, kPalette[1]));
  write_text(dir + "/frame_001b.jpg", "this is not a JPEG");                 // unreadable
  write_png(dir + "/frame_002.png", solid(64, 48, kPalette[2]));
  {
    // A JPEG cut in half: the header is fine, the data is not.
    JpegEncoder enc(90, 64, 48);
    const RgbImage im = solid(64, 48, {1, 2, 3});
    std::span<const uint8_t> b;
    ASSERT_TRUE(enc.encode_rgb(im.pixels.data(), 64, 48, b));
    write_bytes(dir + "/frame_002b.jpg", b.data(), b.size() / 2);
  }
  write_jpeg(dir + "/frame_003.JPG", solid(64, 48, kPalette[3]));
  write_png(dir + "/frame_004.png", solid(64, 48, kPalette[4]));
  write_text(dir + "/notes.txt", "ignored: not an image extension");

  FilesSource src({dir, 10.0, true});
  EXPECT_EQ(src.file_count(), 7u);
  // Call at 30 Hz for 2 s of deployment time: frames are due every 100 ms.
  std::vector<int64_t> times;
  std::vector<int> colours;
  const int64_t t0 = 5 * sa::kNsPerSec;
  for (int i = 0; i < 60; ++i) {
    const int64_t now = t0 + i * sa::kNsPerSec / 30;
    Frame f;
    const CaptureStatus st = src.capture(now, 0, f);
    ASSERT_NE(st, CaptureStatus::error);
    if (st == CaptureStatus::frame) {
      EXPECT_EQ(f.capture_ns, now);
      EXPECT_EQ(f.width, 64);
      times.push_back(now - t0);
      colours.push_back(palette_index(f, kPalette));
    }
  }
  ASSERT_EQ(times.size(), 20u);  // 2 s at 10 fps
  for (size_t k = 0; k < times.size(); ++k) {
    // Frame k is shown at the first 30 Hz call at or after k / 10 s.
    EXPECT_GE(times[k] + 1000, static_cast<int64_t>(k) * sa::kNsPerSec / 10);
    EXPECT_LT(times[k], static_cast<int64_t>(k) * sa::kNsPerSec / 10 + sa::kNsPerSec / 30 + 1);
    EXPECT_EQ(colours[k], static_cast<int>(k % 5)) << "frame " << k;  // the 5 good files, in order, looping
  }
  EXPECT_EQ(src.skipped_files(), 2u);
  EXPECT_EQ(src.errors(), 2u);
  EXPECT_EQ(src.playable_count(), 5u);
  EXPECT_EQ(src.dropped(), 0u);
  const std::string w = src.take_warning();
  EXPECT_NE(w.find("frame_00"), std::string::npos) << w;  // names the skipped file
}

TEST(FilesSource, WithoutLoopStopsAfterTheLastFile) {
  const std::string dir = fresh_dir("noloop");
  for (int i = 0; i < 3; ++i) write_jpeg(dir + "/" + std::to_string(i) + ".jpg", solid(32, 32, kPalette[i]));
  FilesSource src({dir, 20.0, false});
  Frame f;
  std::vector<int> shown;
  for (int i = 0; i < 40; ++i) {  // 1 s at 40 Hz
    if (src.capture(i * sa::kNsPerSec / 40, 0, f) == CaptureStatus::frame) shown.push_back(palette_index(f, kPalette));
  }
  EXPECT_EQ(shown, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(src.finished());
}

TEST(FilesSource, FramesDueBetweenRareCallsAreCountedAsDropped) {
  const std::string dir = fresh_dir("dropped");
  for (int i = 0; i < 4; ++i) write_jpeg(dir + "/" + std::to_string(i) + ".jpg", solid(32, 32, kPalette[i]));
  FilesSource src({dir, 20.0, true});
  Frame f;
  std::vector<int> shown;
  // Called at 5 Hz while frames are due at 20 Hz: frames 0, 4, 8 ... are shown (file k mod 4),
  // the three in between each time are dropped.
  for (int i = 0; i < 5; ++i) {
    if (src.capture(i * sa::kNsPerSec / 5, 0, f) == CaptureStatus::frame) shown.push_back(palette_index(f, kPalette));
  }
  EXPECT_EQ(shown, (std::vector<int>{0, 0, 0, 0, 0}));
  EXPECT_EQ(src.dropped(), 12u);
}

TEST(FilesSource, SingleImageRepeatsAtTheRate) {
  const std::string dir = fresh_dir("single");
  write_png(dir + "/still.png", solid(40, 30, kPalette[1]));
  FilesSource src({dir + "/still.png", 5.0, true});
  int frames = 0;
  Frame f;
  for (int i = 0; i < 30; ++i) frames += src.capture(i * sa::kNsPerSec / 30, 0, f) == CaptureStatus::frame;
  EXPECT_EQ(frames, 5);  // 1 s at 5 fps
  EXPECT_EQ(palette_index(f, kPalette), 1);
}

TEST(FilesSource, AllFilesBadIsAnErrorNotACrash) {
  const std::string dir = fresh_dir("allbad");
  write_text(dir + "/a.jpg", "x");
  write_text(dir + "/b.png", "y");
  FilesSource src({dir, 30.0, true});
  Frame f;
  EXPECT_EQ(src.capture(0, 0, f), CaptureStatus::error);
  EXPECT_EQ(src.skipped_files(), 2u);
  EXPECT_EQ(src.capture(sa::kNsPerSec, 0, f), CaptureStatus::none);  // nothing left to play
}

TEST(FilesSource, MissingOrEmptyPathIsAConfigurationError) {
  EXPECT_THROW(FilesSource({"/nonexistent/sa_frames", 30.0, true}), sa::ConfigError);
  const std::string dir = fresh_dir("empty");
  write_text(dir + "/readme.txt", "no images here");
  try {
    FilesSource src({dir, 30.0, true});
    FAIL();
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
  }
  EXPECT_THROW(FilesSource({dir, 0.0, true}), sa::ConfigError);
}

}  // namespace
