// V4L2 without a device: mode negotiation as pure code, clear errors for missing or wrong
// device nodes.
#include <gtest/gtest.h>

#include "sa/camera_relay/v4l2.hpp"
#include "sa/common/error.hpp"

namespace {

using namespace sa::camera_relay;

// What a typical 1080p UVC webcam offers (MJPEG at every size; YUYV slow at large sizes).
std::vector<V4l2Mode> webcam() {
  return {
      {kFourccYuyv, 640, 480, {30, 15}},    {kFourccYuyv, 1280, 720, {10, 5}},   {kFourccYuyv, 1920, 1080, {5}},
      {kFourccMjpg, 640, 480, {30, 15}},    {kFourccMjpg, 1280, 720, {60, 30}},  {kFourccMjpg, 1920, 1080, {30}},
      {kFourccMjpg, 320, 240, {30}},
  };
}

TEST(V4l2Negotiation, AutoPrefersMjpegAtTheExactSizeAndRate) {
  const V4l2Choice c = choose_mode(webcam(), {640, 480, 30.0, "auto"}, "t");
  EXPECT_EQ(c.fourcc, kFourccMjpg);
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  EXPECT_DOUBLE_EQ(c.fps, 30.0);
  EXPECT_TRUE(c.exact);
}

TEST(V4l2Negotiation, NamedFormatIsHonouredWithTheBestRateItHas) {
  const V4l2Choice c = choose_mode(webcam(), {1280, 720, 30.0, "yuyv"}, "t");
  EXPECT_EQ(c.fourcc, kFourccYuyv);
  EXPECT_EQ(c.width, 1280u);
  EXPECT_DOUBLE_EQ(c.fps, 10.0);  // nothing >= 30: the highest offered
  EXPECT_FALSE(c.exact);
}

TEST(V4l2Negotiation, RateIsTheSmallestOfferedAtOrAboveTheRequest) {
  const V4l2Choice c = choose_mode(webcam(), {1280, 720, 25.0, "mjpeg"}, "t");
  EXPECT_DOUBLE_EQ(c.fps, 30.0);  // 30 and 60 are >= 25: the smaller
}

TEST(V4l2Negotiation, SizeFallsBackToTheSmallestCoveringThenTheLargest) {
  const V4l2Choice cover = choose_mode(webcam(), {800, 600, 30.0, "auto"}, "t");
  EXPECT_EQ(cover.width, 1280u);
  EXPECT_EQ(cover.height, 720u);
  EXPECT_EQ(cover.fourcc, kFourccMjpg);
  const V4l2Choice largest = choose_mode(webcam(), {4000, 3000, 30.0, "auto"}, "t");
  EXPECT_EQ(largest.width, 1920u);
  EXPECT_EQ(largest.height, 1080u);
  // An exact YUYV size beats a covering MJPEG size: size first, format second.
  const std::vector<V4l2Mode> odd = {{kFourccYuyv, 424, 240, {30}}, {kFourccMjpg, 640, 480, {30}}};
  EXPECT_EQ(choose_mode(odd, {424, 240, 30.0, "auto"}, "t").fourcc, kFourccYuyv);
}

TEST(V4l2Negotiation, DevicesThatDoNotListRatesGetTheRequest) {
  const std::vector<V4l2Mode> modes = {{kFourccJpeg, 640, 480, {}}};
  const V4l2Choice c = choose_mode(modes, {640, 480, 30.0, "mjpeg"}, "t");
  EXPECT_EQ(c.fourcc, kFourccJpeg);  // the 'JPEG' fourcc counts as MJPEG
  EXPECT_DOUBLE_EQ(c.fps, 30.0);
}

TEST(V4l2Negotiation, NoSupportedFormatNamesWhatTheDeviceOffers) {
  // A RealSense depth node: Z16 and GREY only.
  const std::vector<V4l2Mode> depth = {{make_fourcc('Z', '1', '6', ' '), 640, 480, {30}},
                                       {make_fourcc('G', 'R', 'E', 'Y'), 640, 480, {30}}};
  try {
    choose_mode(depth, {640, 480, 30.0, "auto"}, "camera 'left'");
    FAIL();
  } catch (const sa::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera 'left'"), std::string::npos) << m;
    EXPECT_NE(m.find("GREY"), std::string::npos) << m;
    EXPECT_NE(m.find("Z16"), std::string::npos) << m;
  }
  EXPECT_THROW(choose_mode(webcam(), {640, 480, 30.0, "h264"}, "t"), sa::ConfigError);
  // Only YUYV offered but MJPEG demanded.
  EXPECT_THROW(choose_mode({{kFourccYuyv, 640, 480, {30}}}, {640, 480, 30.0, "mjpeg"}, "t"), sa::ConfigError);
}

TEST(V4l2Source, MissingDeviceIsAClearConfigurationError) {
  sa::WallClock clock;
  V4l2Config c;
  c.device = "/dev/video_sa_does_not_exist";
  V4l2Source src(c, clock, "camera 'left'");
  try {
    src.start();
    FAIL();
  } catch (const sa::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/dev/video_sa_does_not_exist"), std::string::npos) << m;
    EXPECT_NE(m.find("No such file"), std::string::npos) << m;
    EXPECT_NE(m.find("ls /dev/video"), std::string::npos) << m;
  }
  // Capturing from a source that never started is an error, not a crash.
  Frame f;
  EXPECT_EQ(src.capture(0, 0, f), CaptureStatus::error);
}

TEST(V4l2Source, ANonVideoNodeIsRejected) {
  sa::WallClock clock;
  V4l2Config c;
  c.device = "/dev/null";
  V4l2Source src(c, clock, "camera 'left'");
  try {
    src.start();
    FAIL();
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not a V4L2 device"), std::string::npos) << e.what();
  }
  c.buffers = 1;
  EXPECT_THROW(V4l2Source(c, clock, "t"), sa::ConfigError);
}

TEST(V4l2Fourcc, RoundTripsThroughItsString) {
  EXPECT_EQ(fourcc_string(kFourccMjpg), "MJPG");
  EXPECT_EQ(fourcc_string(kFourccYuyv), "YUYV");
}

}  // namespace
